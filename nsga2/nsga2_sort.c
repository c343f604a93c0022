/*
 * nsga2_sort.c -- non-dominated sorting by constrained domination, and the
 * crowding distance.
 *
 * Constrained domination (Deb 2000): with cv = total violation (0 feasible),
 * a feasible point beats an infeasible one, of two infeasible ones the smaller
 * cv wins (equal cv: neither), of two feasible ones a dominates b when
 * a_m <= b_m for all m and a_m < b_m for some m.  Hence the fronts are: the
 * Pareto fronts of the feasible points, then one front per distinct cv value
 * of the infeasible points in increasing order.
 *
 * Feasible points: efficient non-dominated sort with binary search (Zhang,
 * Tian, Cheng, Jin, IEEE TEC 19(2), 2015).  Points are taken in
 * lexicographic order, so a point can only be dominated by earlier ones, and
 * whenever front k dominates p so do all fronts j < k; p goes to the first
 * front that does not dominate it (binary search over fronts).  For two
 * objectives it suffices to test the last member L of a front (the one with
 * the smallest f2): L dominates p iff f2(L) < f2(p), or f2(L) == f2(p) and
 * f1(L) < f1(p) -- O(N log N) in all.  For more objectives every member of
 * the probed front is tested: O(M N^2) in the worst case, usually far less.
 *
 * Crowding distance (Deb et al. 2002): per objective, points sorted by that
 * objective; both extremes get +inf, interior points add
 * (f[next] - f[prev]) / (f_max - f_min).  NaN objectives (failed
 * evaluations) sort last and add nothing.
 *
 * Exact '==' / '<' comparisons of objective values are intended here:
 * dominance is defined on the exact values.
 */
#include <math.h>

#include "nsga2_internal.h"

int nsga2_cdominates(const double *fa, double cva, const double *fb, double cvb, size_t n_obj)
{
    const bool feas_a = !(cva > 0.0);
    const bool feas_b = !(cvb > 0.0);
    if (feas_a != feas_b) {
        return feas_a ? 1 : -1;
    }
    if (!feas_a) {
        return cva < cvb ? 1 : (cvb < cva ? -1 : 0);
    }
    bool a_better = false;
    bool b_better = false;
    for (size_t m = 0; m < n_obj; ++m) {
        if (fa[m] < fb[m]) {
            a_better = true;
        } else if (fb[m] < fa[m]) {
            b_better = true;
        }
    }
    if (a_better == b_better) {
        return 0;
    }
    return a_better ? 1 : -1;
}

typedef struct obj_ctx {
    const double *f;
    const double *cv;
    size_t n_obj;
    size_t m;
} obj_ctx;

static int less_lex(const void *ctx, size_t a, size_t b)
{
    const obj_ctx *c = ctx;
    const double *fa = c->f + a * c->n_obj;
    const double *fb = c->f + b * c->n_obj;
    for (size_t m = 0; m < c->n_obj; ++m) {
        if (fa[m] < fb[m]) {
            return 1;
        }
        if (fb[m] < fa[m]) {
            return 0;
        }
    }
    return 0;
}

static int less_cv(const void *ctx, size_t a, size_t b)
{
    const obj_ctx *c = ctx;
    return c->cv[a] < c->cv[b];
}

static int less_obj_m(const void *ctx, size_t a, size_t b)
{
    const obj_ctx *c = ctx;
    const double fa = c->f[a * c->n_obj + c->m];
    const double fb = c->f[b * c->n_obj + c->m];
    return fa < fb || (isnan(fb) && !isnan(fa));
}

size_t nsga2_sort_work_size(size_t n)
{
    return 5 * n;
}

/* True when some member of the front starting at 'head' dominates p, for
 * feasible points where every member precedes p lexicographically. */
static bool front_dominates(const double *f, size_t n_obj, size_t head, const size_t *next,
                            size_t p, size_t none)
{
    const double *fp = f + p * n_obj;
    for (size_t q = head; q != none; q = next[q]) {
        const double *fq = f + q * n_obj;
        bool le = true;
        bool lt = false;
        for (size_t m = 0; m < n_obj; ++m) {
            if (fq[m] > fp[m]) {
                le = false;
                break;
            }
            if (fq[m] < fp[m]) {
                lt = true;
            }
        }
        if (le && lt) {
            return true;
        }
    }
    return false;
}

size_t nsga2_nondominated_sort(const double *f, const double *cv, size_t n, size_t n_obj,
                               size_t *rank, size_t *work)
{
    size_t *idx = work;
    size_t *tmp = work + n;
    size_t *next = work + 2 * n;
    size_t *head = work + 3 * n;
    size_t *tail = work + 4 * n;
    const size_t none = n;
    size_t nf = 0;
    for (size_t i = 0; i < n; ++i) {
        if (!(cv[i] > 0.0)) {
            idx[nf++] = i;
        }
    }
    size_t ni = nf;
    for (size_t i = 0; i < n; ++i) {
        if (cv[i] > 0.0) {
            idx[ni++] = i;
        }
    }
    obj_ctx ctx = {f, cv, n_obj, 0};
    nsga2_sort_idx(idx, nf, tmp, less_lex, &ctx);

    size_t n_fronts = 0;
    for (size_t s = 0; s < nf; ++s) {
        const size_t p = idx[s];
        const double *fp = f + p * n_obj;
        size_t lo = 0;
        size_t hi = n_fronts;
        while (lo < hi) {
            const size_t k = lo + (hi - lo) / 2;
            bool dom;
            if (n_obj == 2) {
                const double *fl = f + tail[k] * 2;
                dom = fl[1] < fp[1] || (fl[1] == fp[1] && fl[0] < fp[0]);
            } else {
                dom = front_dominates(f, n_obj, head[k], next, p, none);
            }
            if (dom) {
                lo = k + 1;
            } else {
                hi = k;
            }
        }
        next[p] = none;
        if (lo == n_fronts) {
            head[lo] = p;
            ++n_fronts;
        } else {
            next[tail[lo]] = p;
        }
        tail[lo] = p;
        rank[p] = lo;
    }

    size_t *inf = idx + nf;
    const size_t n_inf = n - nf;
    nsga2_sort_idx(inf, n_inf, tmp, less_cv, &ctx);
    for (size_t s = 0; s < n_inf; ++s) {
        if (s == 0 || cv[inf[s - 1]] < cv[inf[s]]) {
            ++n_fronts;
        }
        rank[inf[s]] = n_fronts - 1;
    }
    return n_fronts;
}

void nsga2_crowding(const double *f, size_t n_obj, const size_t *idx, size_t m, double *crowd,
                    size_t *work)
{
    for (size_t i = 0; i < m; ++i) {
        crowd[idx[i]] = m <= 2 ? INFINITY : 0.0;
    }
    if (m <= 2) {
        return;
    }
    size_t *s = work;
    size_t *tmp = work + m;
    for (size_t obj = 0; obj < n_obj; ++obj) {
        for (size_t i = 0; i < m; ++i) {
            s[i] = idx[i];
        }
        obj_ctx ctx = {f, NULL, n_obj, obj};
        nsga2_sort_idx(s, m, tmp, less_obj_m, &ctx);
        crowd[s[0]] = INFINITY;
        crowd[s[m - 1]] = INFINITY;
        const double span = f[s[m - 1] * n_obj + obj] - f[s[0] * n_obj + obj];
        if (!(span > 0.0) || !isfinite(span)) {
            continue;
        }
        for (size_t i = 1; i + 1 < m; ++i) {
            const double d = (f[s[i + 1] * n_obj + obj] - f[s[i - 1] * n_obj + obj]) / span;
            if (isfinite(d)) {
                crowd[s[i]] += d;
            }
        }
    }
}
