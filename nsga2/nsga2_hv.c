/*
 * nsga2_hv.c -- quality indicators of a set of objective vectors
 * (minimisation).
 *
 * Hypervolume HV(S, r) = Lebesgue measure of { y : y <= r, some s in S with
 * s <= y } (Zitzler & Thiele 1998).  Only points with s_m < r_m in every
 * objective contribute.
 *   2 objectives: sort by f1 ascending; sweep keeping the best f2 so far,
 *     HV = sum over improving points of (r1 - f1_i) (f2_prev - f2_i),
 *     O(n log n).
 *   d >= 3 objectives: slicing along the last objective (While, Hingston,
 *     Barone, Huband, "A faster algorithm for calculating hypervolume",
 *     IEEE TEC 10(1), 2006, HSO idea): sort by f_d, and
 *     HV_d = sum_i (f_d[i+1] - f_d[i]) HV_{d-1}(first i+1 points), with
 *     f_d[n] = r_d.  Exact; O(n^(d-1) log n).
 * IGD(S, P*) = (1/|P*|) sum_{p in P*} min_{s in S} ||p - s||_2
 * (Coello & Reyes Sierra 2004), P* a sample of the true front.
 */
#include <math.h>
#include <stdlib.h>

#include "nsga2_internal.h"

typedef struct hv_ctx {
    const double *f;
    size_t n_obj;
    size_t m;
} hv_ctx;

static int less_coord(const void *ctx, size_t a, size_t b)
{
    const hv_ctx *c = ctx;
    return c->f[a * c->n_obj + c->m] < c->f[b * c->n_obj + c->m];
}

/* HV in the first d objectives of the points idx[0..n) (already filtered),
 * using level scratch scratch[(d-2)*cap ...] and the shared tmp. */
static double hv_rec(const double *f, size_t n_obj, const double *ref, const size_t *idx, size_t n,
                     size_t d, size_t *scratch, size_t cap, size_t *tmp)
{
    if (n == 0) {
        return 0.0;
    }
    size_t *s = scratch + (d - 2) * cap;
    for (size_t i = 0; i < n; ++i) {
        s[i] = idx[i];
    }
    hv_ctx ctx = {f, n_obj, d - 1};
    if (d == 2) {
        /* sort by f1 (ties: any order, the sweep keeps the best f2) */
        ctx.m = 0;
        nsga2_sort_idx(s, n, tmp, less_coord, &ctx);
        double hv = 0.0;
        double f2_prev = ref[1];
        for (size_t i = 0; i < n; ++i) {
            const double f1 = f[s[i] * n_obj];
            const double f2 = f[s[i] * n_obj + 1];
            if (f2 < f2_prev) {
                hv += (ref[0] - f1) * (f2_prev - f2);
                f2_prev = f2;
            }
        }
        return hv;
    }
    nsga2_sort_idx(s, n, tmp, less_coord, &ctx);
    double hv = 0.0;
    for (size_t i = 0; i < n; ++i) {
        const double here = f[s[i] * n_obj + d - 1];
        const double next = i + 1 < n ? f[s[i + 1] * n_obj + d - 1] : ref[d - 1];
        const double depth = next - here;
        if (depth > 0.0) {
            hv += depth * hv_rec(f, n_obj, ref, s, i + 1, d - 1, scratch, cap, tmp);
        }
    }
    return hv;
}

pmo_status nsga2_hypervolume(const double *f, size_t n, size_t n_obj, const double *ref,
                             double *hv, pmo_err *err)
{
    if (hv == NULL || ref == NULL || (n > 0 && f == NULL)) {
        return pmo_fail(err, PMO_ERR_ARG, "nsga2_hypervolume: NULL argument");
    }
    *hv = NAN;
    if (n_obj < 2) {
        return pmo_fail(err, PMO_ERR_ARG, "nsga2_hypervolume: n_obj=%zu < 2", n_obj);
    }
    for (size_t m = 0; m < n_obj; ++m) {
        if (isnan(ref[m])) {
            return pmo_fail(err, PMO_ERR_NONFINITE, "nsga2_hypervolume: ref[%zu] is NaN", m);
        }
    }
    for (size_t i = 0; i < n * n_obj; ++i) {
        if (isnan(f[i])) {
            return pmo_fail(err, PMO_ERR_NONFINITE, "nsga2_hypervolume: point %zu has NaN",
                            i / n_obj);
        }
    }
    if (n == 0) {
        *hv = 0.0;
        return PMO_OK;
    }
    /* idx (n) + tmp (n) + one level of scratch per objective beyond the first */
    size_t *mem = malloc((2 + n_obj) * n * sizeof *mem);
    if (mem == NULL) {
        return pmo_fail(err, PMO_ERR_NOMEM, "nsga2_hypervolume: out of memory (n=%zu)", n);
    }
    size_t *idx = mem;
    size_t *tmp = mem + n;
    size_t *scratch = mem + 2 * n;
    size_t k = 0;
    for (size_t i = 0; i < n; ++i) {
        bool inside = true;
        for (size_t m = 0; m < n_obj; ++m) {
            inside = inside && f[i * n_obj + m] < ref[m];
        }
        if (inside) {
            idx[k++] = i;
        }
    }
    *hv = hv_rec(f, n_obj, ref, idx, k, n_obj, scratch, n, tmp);
    free(mem);
    return PMO_OK;
}

pmo_status nsga2_igd(const double *f, size_t n, const double *ref_front, size_t n_ref,
                     size_t n_obj, double *igd, pmo_err *err)
{
    if (igd == NULL || f == NULL || ref_front == NULL) {
        return pmo_fail(err, PMO_ERR_ARG, "nsga2_igd: NULL argument");
    }
    *igd = NAN;
    if (n == 0 || n_ref == 0 || n_obj == 0) {
        return pmo_fail(err, PMO_ERR_ARG, "nsga2_igd: empty set (n=%zu, n_ref=%zu, n_obj=%zu)", n,
                        n_ref, n_obj);
    }
    double sum = 0.0;
    for (size_t p = 0; p < n_ref; ++p) {
        double best = INFINITY;
        for (size_t i = 0; i < n; ++i) {
            double d2 = 0.0;
            for (size_t m = 0; m < n_obj; ++m) {
                const double d = ref_front[p * n_obj + m] - f[i * n_obj + m];
                d2 += d * d;
            }
            best = d2 < best ? d2 : best;
        }
        sum += sqrt(best);
    }
    *igd = sum / (double)n_ref;
    if (!isfinite(*igd)) {
        return pmo_fail(err, PMO_ERR_NONFINITE, "nsga2_igd: result %g", *igd);
    }
    return PMO_OK;
}
