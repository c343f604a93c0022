/*
 * patterns.c -- drive-pattern classes from training cycles (patterns.h):
 * the controller's recognizer as the feature extractor, normalisation,
 * seeded k-means++ with restarts, the silhouette for k, the per-class
 * training segments and the files of the output directory.
 */
#include "patterns.h"

#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config.h"
#include "cycle.h"
#include "plot.h"
#include "pmo_io.h"
#include "vehicle.h"

#define NF PM_REC_N_FEATURES

void patterns_request_defaults(patterns_request *rq)
{
    memset(rq, 0, sizeof *rq);
    rq->window_s = PATTERNS_WINDOW_S;
    rq->block_s = PATTERNS_BLOCK_S;
    rq->ts_s = PATTERNS_TS_S;
    rq->v_stop_mps = PATTERNS_V_STOP_MPS;
    rq->dwell_s = PATTERNS_DWELL_S;
    rq->margin = PATTERNS_MARGIN;
    rq->k = 0;
    rq->seed = 1;
}

void patterns_result_free(patterns_result *r)
{
    if (r != NULL) {
        free(r->windows);
        r->windows = NULL;
        r->n_windows = 0;
    }
}

/* ---- seeded random numbers: splitmix64 (Steele, Lea, Flood, OOPSLA 2014) ---- */

typedef struct pt_rng {
    uint64_t s;
} pt_rng;

static uint64_t pt_next(pt_rng *r)
{
    uint64_t z = (r->s += UINT64_C(0x9e3779b97f4a7c15));
    z = (z ^ (z >> 30)) * UINT64_C(0xbf58476d1ce4e5b9);
    z = (z ^ (z >> 27)) * UINT64_C(0x94d049bb133111eb);
    return z ^ (z >> 31);
}

/* Uniform in [0, 1). */
static double pt_uniform(pt_rng *r)
{
    return (double)(pt_next(r) >> 11) * (1.0 / 9007199254740992.0);
}

static double pt_d2(const double *a, const double *b)
{
    double d = 0.0;
    for (size_t f = 0; f < NF; ++f) {
        double e = a[f] - b[f];
        d += e * e;
    }
    return d;
}

/* The nearest centroid (lower index on a tie) and its squared distance. */
static size_t pt_nearest(const double *p, const double *cent, size_t k, double *d2)
{
    size_t best = 0;
    double bd = INFINITY;
    for (size_t c = 0; c < k; ++c) {
        double d = pt_d2(p, cent + c * NF);
        if (d < bd) {
            bd = d;
            best = c;
        }
    }
    *d2 = bd;
    return best;
}

/* k-means++ seeding: the first centroid uniform, each next one with
 * probability proportional to the squared distance to the nearest chosen. */
static void pt_seed(const double *z, size_t n, size_t k, pt_rng *rng, double *cent, double *w)
{
    size_t first = (size_t)(pt_uniform(rng) * (double)n);
    memcpy(cent, z + (first < n ? first : n - 1) * NF, NF * sizeof *cent);
    for (size_t c = 1; c < k; ++c) {
        double total = 0.0;
        for (size_t i = 0; i < n; ++i) {
            pt_nearest(z + i * NF, cent, c, &w[i]);
            total += w[i];
        }
        size_t pick = n - 1;
        if (total > 0.0) {
            double u = pt_uniform(rng) * total, acc = 0.0;
            for (size_t i = 0; i < n; ++i) {
                acc += w[i];
                if (u < acc) {
                    pick = i;
                    break;
                }
            }
        } else {
            pick = (size_t)(pt_uniform(rng) * (double)n);
            pick = pick < n ? pick : n - 1;
        }
        memcpy(cent + c * NF, z + pick * NF, NF * sizeof *cent);
    }
}

/* Lloyd's iterations from the seeded centroids; returns the sum of squares. */
static double pt_lloyd(const double *z, size_t n, size_t k, double *cent, size_t *cls, double *w)
{
    for (size_t i = 0; i < n; ++i) {
        cls[i] = SIZE_MAX;
    }
    size_t count[PM_MULTI_MAX_SETS];
    double sse = 0.0;
    for (size_t it = 0; it < PATTERNS_MAX_ITER; ++it) {
        bool changed = false;
        sse = 0.0;
        for (size_t i = 0; i < n; ++i) {
            size_t c = pt_nearest(z + i * NF, cent, k, &w[i]);
            changed = changed || c != cls[i];
            cls[i] = c;
            sse += w[i];
        }
        if (!changed) {
            break;
        }
        memset(cent, 0, k * NF * sizeof *cent);
        memset(count, 0, sizeof count);
        for (size_t i = 0; i < n; ++i) {
            count[cls[i]] += 1;
            for (size_t f = 0; f < NF; ++f) {
                cent[cls[i] * NF + f] += z[i * NF + f];
            }
        }
        for (size_t c = 0; c < k; ++c) {
            if (count[c] > 0) {
                for (size_t f = 0; f < NF; ++f) {
                    cent[c * NF + f] /= (double)count[c];
                }
                continue;
            }
            /* an empty class takes the point farthest from its centroid that
             * is not alone in its class */
            size_t far = SIZE_MAX;
            for (size_t i = 0; i < n; ++i) {
                if (count[cls[i]] > 1 && (far == SIZE_MAX || w[i] > w[far])) {
                    far = i;
                }
            }
            if (far != SIZE_MAX) {
                count[cls[far]] -= 1;
                cls[far] = c;
                count[c] = 1;
                w[far] = 0.0;
                memcpy(cent + c * NF, z + far * NF, NF * sizeof *cent);
            }
        }
    }
    return sse;
}

double patterns_kmeans(const double *z, size_t n, size_t k, uint64_t seed, size_t *cls,
                       double *centroid)
{
    if (k == 0 || k > n || k > PM_MULTI_MAX_SETS) {
        return NAN;
    }
    double *w = malloc(n * sizeof *w);
    size_t *c_try = malloc(n * sizeof *c_try);
    double cent[PM_MULTI_MAX_SETS * NF];
    double best = INFINITY;
    if (w == NULL || c_try == NULL) {
        free(w);
        free(c_try);
        return NAN;
    }
    pt_rng rng = {seed};
    for (size_t r = 0; r < PATTERNS_RESTARTS; ++r) {
        pt_seed(z, n, k, &rng, cent, w);
        double sse = pt_lloyd(z, n, k, cent, c_try, w);
        if (sse < best) {
            best = sse;
            memcpy(cls, c_try, n * sizeof *cls);
            memcpy(centroid, cent, k * NF * sizeof *cent);
        }
    }
    free(w);
    free(c_try);
    return best;
}

double patterns_silhouette(const double *z, size_t n, const size_t *cls, size_t k)
{
    size_t count[PM_MULTI_MAX_SETS] = {0};
    size_t used = 0;
    for (size_t i = 0; i < n; ++i) {
        used += count[cls[i]]++ == 0;
    }
    if (used < 2) {
        return NAN;
    }
    double total = 0.0;
    for (size_t i = 0; i < n; ++i) {
        double sum[PM_MULTI_MAX_SETS] = {0};
        for (size_t j = 0; j < n; ++j) {
            if (j != i) {
                sum[cls[j]] += sqrt(pt_d2(z + i * NF, z + j * NF));
            }
        }
        if (count[cls[i]] < 2) {
            continue; /* s(i) = 0 for a point alone in its class */
        }
        double a = sum[cls[i]] / (double)(count[cls[i]] - 1);
        double b = INFINITY;
        for (size_t c = 0; c < k; ++c) {
            if (c != cls[i] && count[c] > 0) {
                double m = sum[c] / (double)count[c];
                b = m < b ? m : b;
            }
        }
        double mx = a > b ? a : b;
        total += mx > 0.0 ? (b - a) / mx : 0.0;
    }
    return total / (double)n;
}

/* ---- windows ---- */

typedef struct pt_input {
    cycle cyc[PATTERNS_MAX_CYCLES];
    size_t n;
    char name[PATTERNS_MAX_CYCLES][MULTISET_NAME_LEN];
    uint64_t hash[PATTERNS_MAX_CYCLES];
} pt_input;

static void pt_input_free(pt_input *in)
{
    for (size_t i = 0; i < in->n; ++i) {
        cycle_free(&in->cyc[i]);
    }
    in->n = 0;
}

/* The file's base name with blanks replaced (the [training] lines are
 * "NAME HASH"). */
static void pt_base_name(const char *path, char *out, size_t n)
{
    const char *b = strrchr(path, '/');
    snprintf(out, n, "%s", b != NULL ? b + 1 : path);
    for (char *p = out; *p != '\0'; ++p) {
        if (*p == ' ' || *p == '\t' || *p == ';' || *p == '#') {
            *p = '_';
        }
    }
}

/* The windows of one cycle through the recognizer; appended to 'out'. */
static pmo_status pt_cycle_windows(const cycle *cyc, size_t ci, const pm_rec_params *rp,
                                   patterns_window **out, size_t *n, size_t *cap, pmo_err *err)
{
    pm_rec_state *st = malloc(sizeof *st);
    if (st == NULL || pm_rec_init(st, rp, NULL) != PM_OK) {
        free(st);
        return pmo_fail(err, PMO_ERR_NOMEM, "patterns: out of memory");
    }
    const size_t samples = veh_demand_n_samples(cycle_duration_s(cyc), rp->ts_s);
    const double block_s = (double)rp->block_samples * rp->ts_s;
    for (size_t k = 0; k < samples; ++k) {
        double v = cycle_speed_mps(cyc, (double)k * rp->ts_s);
        if (!pm_rec_push(st, rp, v) || st->n_blocks % rp->window_blocks != 0) {
            continue;
        }
        if (*n == *cap) {
            size_t nc = *cap > 0 ? 2 * *cap : 64;
            patterns_window *bigger = realloc(*out, nc * sizeof *bigger);
            if (bigger == NULL) {
                free(st);
                return pmo_fail(err, PMO_ERR_NOMEM, "patterns: out of memory");
            }
            *out = bigger;
            *cap = nc;
        }
        patterns_window *w = &(*out)[(*n)++];
        memset(w, 0, sizeof *w);
        w->cycle = ci;
        w->t1_s = (double)st->n_blocks * block_s;
        w->t0_s = w->t1_s - (double)rp->window_blocks * block_s;
        for (size_t f = 0; f < NF; ++f) {
            w->feat[f] = st->feat[f];
        }
    }
    free(st);
    return PMO_OK;
}

/* ---- per-class segments ---- */

typedef struct pt_trace {
    double *t_s, *v_mps;
    size_t n, cap;
} pt_trace;

static bool pt_push(pt_trace *tr, double t_s, double v_mps)
{
    if (tr->n == tr->cap) {
        size_t nc = tr->cap > 0 ? 2 * tr->cap : 1024;
        double *t = realloc(tr->t_s, nc * sizeof *t);
        if (t == NULL) {
            return false;
        }
        tr->t_s = t;
        double *v = realloc(tr->v_mps, nc * sizeof *v);
        if (v == NULL) {
            return false;
        }
        tr->v_mps = v;
        tr->cap = nc;
    }
    tr->t_s[tr->n] = t_s;
    tr->v_mps[tr->n] = v_mps;
    tr->n++;
    return true;
}

/* One piece of the segments file. */
typedef struct pt_piece {
    size_t cls, cycle;
    double t0_s, t1_s, start_s, join_s;
} pt_piece;

/* Appends window [t0, t1] of 'cyc' at 'start_s'; 'skip_first' leaves out
 * its first point (the trace already ends there at the same speed). */
static bool pt_append(pt_trace *tr, const cycle *cyc, double t0, double t1, double start_s,
                      bool skip_first)
{
    bool ok = skip_first || pt_push(tr, start_s, cycle_speed_mps(cyc, t0));
    for (size_t i = 0; ok && i < cyc->n; ++i) {
        if (cyc->t_s[i] > t0 + 1e-9 && cyc->t_s[i] < t1 - 1e-9) {
            ok = pt_push(tr, start_s + (cyc->t_s[i] - t0), cyc->v_mps[i]);
        }
    }
    return ok && pt_push(tr, start_s + (t1 - t0), cycle_speed_mps(cyc, t1));
}

/* The class's trace and pieces. */
static bool pt_class_trace(const pt_input *in, const patterns_window *w, size_t nw, size_t c,
                           pt_trace *tr, pt_piece *pieces, size_t *np)
{
    bool have = false;
    size_t last_cycle = 0;
    double last_t1 = 0.0, end_s = 0.0;
    for (size_t i = 0; i < nw; ++i) {
        if (w[i].cls != c) {
            continue;
        }
        const cycle *cyc = &in->cyc[w[i].cycle];
        double v0 = cycle_speed_mps(cyc, w[i].t0_s);
        double start = 0.0, join = 0.0;
        bool skip_first = false;
        if (have && w[i].cycle == last_cycle && fabs(w[i].t0_s - last_t1) < 1e-9) {
            start = end_s; /* the next window of the same cycle */
            skip_first = true;
        } else if (have) {
            double dv = fabs(v0 - tr->v_mps[tr->n - 1]);
            if (dv > 1e-9) {
                join = ceil(dv / PATTERNS_JOIN_MPS2 - 1e-9);
                join = join < 1.0 ? 1.0 : join;
            }
            start = end_s + join;
            skip_first = join == 0.0;
        }
        if (!pt_append(tr, cyc, w[i].t0_s, w[i].t1_s, start, skip_first)) {
            return false;
        }
        pieces[(*np)++] = (pt_piece){c, w[i].cycle, w[i].t0_s, w[i].t1_s, start, join};
        end_s = start + (w[i].t1_s - w[i].t0_s);
        last_cycle = w[i].cycle;
        last_t1 = w[i].t1_s;
        have = true;
    }
    return true;
}

/* ---- files ---- */

static pmo_status pt_open(pmo_atomic_file *f, const char *dir, const char *name, pmo_err *err)
{
    char path[1200];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    return pmo_atomic_open(f, path, err);
}

static pmo_status pt_close(pmo_atomic_file *f, pmo_err *err)
{
    if (ferror(f->fp)) {
        pmo_atomic_abort(f);
        return pmo_fail(err, PMO_ERR_IO, "patterns: write failed");
    }
    return pmo_atomic_commit(f, err);
}

static pmo_status pt_write_windows(const char *dir, const pt_input *in, const patterns_result *r,
                                   pmo_err *err)
{
    pmo_atomic_file f;
    pmo_status st = pt_open(&f, dir, "windows.csv", err);
    if (st != PMO_OK) {
        return st;
    }
    fprintf(f.fp, "cycle,t0_s,t1_s,v_mean_mps,v_max_mps,a_pos_mps2,stop_frac,class,distance\n");
    for (size_t i = 0; i < r->n_windows; ++i) {
        const patterns_window *w = &r->windows[i];
        fprintf(f.fp, "%s,%.10g,%.10g,%.17g,%.17g,%.17g,%.17g,%zu,%.6g\n", in->name[w->cycle],
                w->t0_s, w->t1_s, w->feat[0], w->feat[1], w->feat[2], w->feat[3], w->cls + 1,
                w->dist);
    }
    return pt_close(&f, err);
}

static pmo_status pt_write_centroids(const char *dir, const patterns_result *r, pmo_err *err)
{
    pmo_atomic_file f;
    pmo_status st = pt_open(&f, dir, "centroids.csv", err);
    if (st != PMO_OK) {
        return st;
    }
    fprintf(f.fp, "class,windows,seconds");
    for (size_t p = 0; p < 2; ++p) {
        for (size_t ft = 0; ft < NF; ++ft) {
            fprintf(f.fp, ",%s%s", p == 0 ? "" : "z_", multiset_feature_name(ft));
        }
    }
    fputc('\n', f.fp);
    for (size_t c = 0; c < r->k; ++c) {
        fprintf(f.fp, "%zu,%zu,%.10g", c + 1, r->ms.windows[c], r->ms.seconds[c]);
        for (size_t ft = 0; ft < NF; ++ft) {
            fprintf(f.fp, ",%.17g", r->centroid_raw[c][ft]);
        }
        for (size_t ft = 0; ft < NF; ++ft) {
            fprintf(f.fp, ",%.17g", r->ms.centroid[c][ft]);
        }
        fputc('\n', f.fp);
    }
    return pt_close(&f, err);
}

static pmo_status pt_write_trace(const char *dir, size_t c, const pt_trace *tr, pmo_err *err)
{
    char name[64];
    snprintf(name, sizeof name, "class_%zu.csv", c + 1);
    pmo_atomic_file f;
    pmo_status st = pt_open(&f, dir, name, err);
    if (st != PMO_OK) {
        return st;
    }
    fprintf(f.fp, "time_s,speed_mps\n");
    for (size_t i = 0; i < tr->n; ++i) {
        fprintf(f.fp, "%.10g,%.10g\n", tr->t_s[i], tr->v_mps[i]);
    }
    return pt_close(&f, err);
}

static pmo_status pt_write_pieces(const char *dir, const pt_input *in, const pt_piece *p,
                                  size_t np, pmo_err *err)
{
    pmo_atomic_file f;
    pmo_status st = pt_open(&f, dir, "segments.csv", err);
    if (st != PMO_OK) {
        return st;
    }
    fprintf(f.fp, "class,piece,cycle,t0_s,t1_s,start_s,join_s\n");
    size_t piece = 0, cls = SIZE_MAX;
    for (size_t i = 0; i < np; ++i) {
        piece = p[i].cls == cls ? piece + 1 : 1;
        cls = p[i].cls;
        fprintf(f.fp, "%zu,%zu,%s,%.10g,%.10g,%.10g,%.10g\n", p[i].cls + 1, piece,
                in->name[p[i].cycle], p[i].t0_s, p[i].t1_s, p[i].start_s, p[i].join_s);
    }
    return pt_close(&f, err);
}

static const char *const pt_plot =
    "set datafile separator ','\nset grid\nset key off\n"
    "set multiplot layout 1,2 title 'training windows by class (colour), centroids (crosses)'\n"
    "set xlabel 'mean speed [m/s]'\nset ylabel 'standstill share [-]'\n"
    "plot 'windows.csv' every ::1 using 4:7:8 with points pt 7 ps 0.8 lc variable, "
    "'centroids.csv' every ::1 using 4:7:1 with points pt 2 ps 3 lw 3 lc variable\n"
    "set xlabel 'highest block-mean speed [m/s]'\nset ylabel 'mean positive acceleration "
    "[m/s^2]'\n"
    "plot 'windows.csv' every ::1 using 5:6:8 with points pt 7 ps 0.8 lc variable, "
    "'centroids.csv' every ::1 using 5:6:1 with points pt 2 ps 3 lw 3 lc variable\n"
    "unset multiplot\n";

static void pt_make_plot(const char *dir, patterns_result *r)
{
    char script[4096];
    snprintf(script, sizeof script,
             "# features: written by pmopt patterns; re-run with 'gnuplot features.gp' here\n"
             "set terminal pngcairo size 1200,550\nset output 'features.png'\n%s"
             "set terminal svg size 1200,550\nset output 'features.svg'\n%s",
             pt_plot, pt_plot);
    pmo_err note;
    pmo_err_clear(&note);
    r->plot_made = pmopt_gnuplot(dir, "features", script, &note);
    snprintf(r->plot_note, sizeof r->plot_note, "%s", note.msg);
}

/* ---- the whole ---- */

static pmo_status pt_check_request(const patterns_request *rq, pm_rec_params *rp, pmo_err *err)
{
    if (rq->n_cycles == 0) {
        return pmo_fail(err, PMO_ERR_ARG,
                        "no training cycle given (expected one or more CYCLE.csv)");
    }
    if (rq->n_cycles > PATTERNS_MAX_CYCLES) {
        return pmo_fail(err, PMO_ERR_ARG, "%zu cycles (expected at most %d)",
                        rq->n_cycles, PATTERNS_MAX_CYCLES);
    }
    if (rq->k > PM_MULTI_MAX_SETS) {
        return pmo_fail(err, PMO_ERR_ARG,
                        "k = %zu (expected 1 .. %d, the parameter sets the controller "
                        "holds)",
                        rq->k, PM_MULTI_MAX_SETS);
    }
    if (!(rq->ts_s > 0.0) || !(rq->v_stop_mps >= 0.0) || !(rq->margin >= 0.0) ||
        !isfinite(rq->margin) || !(rq->dwell_s >= 0.0)) {
        return pmo_fail(err, PMO_ERR_ARG,
                        "ts_s %g, v_stop_mps %g, margin %g, dwell_s %g (expected ts_s "
                        "> 0, the others >= 0)",
                        rq->ts_s, rq->v_stop_mps, rq->margin, rq->dwell_s);
    }
    pmopt_multiset tmp;
    memset(&tmp, 0, sizeof tmp);
    tmp.ts_s = rq->ts_s;
    tmp.block_s = rq->block_s;
    tmp.window_s = rq->window_s;
    tmp.dwell_s = rq->dwell_s;
    tmp.v_stop_mps = rq->v_stop_mps;
    tmp.n_classes = 1;
    tmp.initial_class = 1;
    for (size_t f = 0; f < NF; ++f) {
        tmp.scale[f] = 1.0;
    }
    pmo_err e;
    pmo_err_clear(&e);
    if (multiset_rec_params(&tmp, rp, &e) != PMO_OK) {
        return pmo_fail(err, PMO_ERR_ARG, "%s", e.msg);
    }
    return PMO_OK;
}

/* Normalisation, clustering, class order; fills r->ms's recognizer part. */
static pmo_status pt_cluster(const patterns_request *rq, patterns_result *r, pmo_err *err)
{
    const size_t n = r->n_windows;
    double *z = malloc(n * NF * sizeof *z);
    size_t *cls = malloc(n * sizeof *cls);
    size_t *best_cls = malloc(n * sizeof *best_cls);
    if (z == NULL || cls == NULL || best_cls == NULL) {
        free(z);
        free(cls);
        free(best_cls);
        return pmo_fail(err, PMO_ERR_NOMEM, "patterns: out of memory");
    }
    pmopt_multiset *ms = &r->ms;
    for (size_t f = 0; f < NF; ++f) {
        double m = 0.0, v = 0.0;
        for (size_t i = 0; i < n; ++i) {
            m += r->windows[i].feat[f];
        }
        m /= (double)n;
        for (size_t i = 0; i < n; ++i) {
            double e = r->windows[i].feat[f] - m;
            v += e * e;
        }
        double sd = sqrt(v / (double)n);
        ms->mean[f] = m;
        ms->scale[f] = sd > 1e-12 * (fabs(m) > 1.0 ? fabs(m) : 1.0) ? 1.0 / sd : 1.0;
        for (size_t i = 0; i < n; ++i) {
            z[i * NF + f] = (r->windows[i].feat[f] - m) * ms->scale[f];
        }
    }
    for (size_t k = 0; k <= PATTERNS_K_AUTO_MAX; ++k) {
        r->silhouette[k] = NAN;
    }
    double cent[PM_MULTI_MAX_SETS * NF], best_cent[PM_MULTI_MAX_SETS * NF];
    size_t k = rq->k;
    r->k_auto = k == 0;
    if (r->k_auto) {
        double best_s = -INFINITY;
        for (size_t kk = 2; kk <= PATTERNS_K_AUTO_MAX && kk < n; ++kk) {
            patterns_kmeans(z, n, kk, rq->seed, cls, cent);
            double s = patterns_silhouette(z, n, cls, kk);
            r->silhouette[kk] = s;
            if (s > best_s) {
                best_s = s;
                k = kk;
            }
        }
        if (k == 0) {
            k = 1; /* two windows or fewer: one class */
        }
    }
    r->sse = patterns_kmeans(z, n, k, rq->seed, best_cls, best_cent);
    if (!r->k_auto && k >= 2 && k <= PATTERNS_K_AUTO_MAX && k < n) {
        r->silhouette[k] = patterns_silhouette(z, n, best_cls, k);
    }
    /* classes by their mean speed, slowest first */
    double raw[PM_MULTI_MAX_SETS][NF];
    size_t count[PM_MULTI_MAX_SETS] = {0};
    memset(raw, 0, sizeof raw);
    for (size_t i = 0; i < n; ++i) {
        count[best_cls[i]] += 1;
        for (size_t f = 0; f < NF; ++f) {
            raw[best_cls[i]][f] += r->windows[i].feat[f];
        }
    }
    size_t order[PM_MULTI_MAX_SETS], rank[PM_MULTI_MAX_SETS];
    for (size_t c = 0; c < k; ++c) {
        for (size_t f = 0; f < NF; ++f) {
            raw[c][f] = count[c] > 0 ? raw[c][f] / (double)count[c] : NAN;
        }
        order[c] = c;
    }
    for (size_t a = 1; a < k; ++a) { /* insertion sort: stable, k <= 8 */
        size_t x = order[a], b = a;
        while (b > 0 && raw[order[b - 1]][0] > raw[x][0]) {
            order[b] = order[b - 1];
            --b;
        }
        order[b] = x;
    }
    for (size_t c = 0; c < k; ++c) {
        rank[order[c]] = c;
    }
    r->k = k;
    ms->n_classes = k;
    size_t most = 0;
    for (size_t c = 0; c < k; ++c) {
        size_t src = order[c];
        for (size_t f = 0; f < NF; ++f) {
            r->centroid_raw[c][f] = raw[src][f];
            ms->centroid[c][f] = best_cent[src * NF + f];
        }
        ms->windows[c] = count[src];
        ms->seconds[c] = (double)count[src] * rq->window_s;
        most = count[src] > ms->windows[most] ? c : most;
    }
    for (size_t i = 0; i < n; ++i) {
        patterns_window *w = &r->windows[i];
        w->cls = rank[best_cls[i]];
        w->dist = sqrt(pt_d2(z + i * NF, ms->centroid[w->cls]));
    }
    ms->initial_class = most + 1;
    free(z);
    free(cls);
    free(best_cls);
    return PMO_OK;
}

pmo_status campaign_patterns(const patterns_request *rq, patterns_result *out, pmo_err *err)
{
    memset(out, 0, sizeof *out);
    pm_rec_params rp;
    pmo_status st = pt_check_request(rq, &rp, err);
    if (st != PMO_OK) {
        return st;
    }
    pt_input *in = calloc(1, sizeof *in);
    if (in == NULL) {
        return pmo_fail(err, PMO_ERR_NOMEM, "patterns: out of memory");
    }
    for (size_t i = 0; i < rq->n_cycles && st == PMO_OK; ++i) {
        st = cycle_load_csv(rq->cycles[i], &in->cyc[i], err);
        if (st == PMO_OK) {
            in->n = i + 1;
            st = pmopt_config_file_hash(rq->cycles[i], &in->hash[i], err);
        }
        pt_base_name(rq->cycles[i], in->name[i], sizeof in->name[i]);
    }
    size_t cap = 0;
    for (size_t i = 0; i < in->n && st == PMO_OK; ++i) {
        st = pt_cycle_windows(&in->cyc[i], i, &rp, &out->windows, &out->n_windows, &cap, err);
    }
    if (st == PMO_OK && out->n_windows == 0) {
        st = pmo_fail(err, PMO_ERR_ARG,
                      "no window: every cycle is shorter than window_s = %g s "
                      "(expected at least one cycle of that length)",
                      rq->window_s);
    }
    if (st == PMO_OK && rq->k > out->n_windows) {
        st = pmo_fail(err, PMO_ERR_ARG,
                      "k = %zu is larger than the %zu windows of %g s (expected k "
                      "<= the number of windows)",
                      rq->k, out->n_windows, rq->window_s);
    }
    if (st == PMO_OK) {
        st = pt_cluster(rq, out, err);
    }
    pt_trace tr[PM_MULTI_MAX_SETS];
    memset(tr, 0, sizeof tr);
    pt_piece *pieces = NULL;
    size_t np = 0;
    if (st == PMO_OK) {
        pieces = malloc(out->n_windows * sizeof *pieces);
        if (pieces == NULL) {
            st = pmo_fail(err, PMO_ERR_NOMEM, "patterns: out of memory");
        }
    }
    for (size_t c = 0; st == PMO_OK && c < out->k; ++c) {
        size_t first = np;
        if (!pt_class_trace(in, out->windows, out->n_windows, c, &tr[c], pieces, &np)) {
            st = pmo_fail(err, PMO_ERR_NOMEM, "patterns: out of memory");
        }
        out->pieces[c] = np - first;
        out->segment_s[c] = tr[c].n > 0 ? tr[c].t_s[tr[c].n - 1] : 0.0;
    }
    if (st == PMO_OK) {
        pmopt_multiset *ms = &out->ms;
        snprintf(ms->source, sizeof ms->source,
                 "%s patterns: %zu cycles, %zu windows of %g s, k = %zu (%s), seed %" PRIu64,
                 rq->generator != NULL ? rq->generator : "pmopt", in->n, out->n_windows,
                 rq->window_s, out->k, out->k_auto ? "silhouette" : "given", rq->seed);
        ms->ts_s = rq->ts_s;
        ms->block_s = rq->block_s;
        ms->window_s = rq->window_s;
        ms->dwell_s = rq->dwell_s;
        ms->margin = rq->margin;
        ms->v_stop_mps = rq->v_stop_mps;
        for (size_t c = 0; c < out->k; ++c) {
            snprintf(ms->params[c], sizeof ms->params[c], "class_%zu/picked.ini", c + 1);
            snprintf(ms->segment[c], sizeof ms->segment[c], "class_%zu.csv", c + 1);
        }
        ms->n_training = in->n;
        for (size_t i = 0; i < in->n; ++i) {
            snprintf(ms->training_name[i], sizeof ms->training_name[i], "%s", in->name[i]);
            ms->training_hash[i] = in->hash[i];
        }
        /* everything is computed: now the files */
        char path[1200];
        snprintf(path, sizeof path, "%s/multiset.ini", rq->out_dir);
        st = pmo_mkdir(rq->out_dir, err);
        if (st == PMO_OK) {
            st = pt_write_windows(rq->out_dir, in, out, err);
        }
        if (st == PMO_OK) {
            st = pt_write_centroids(rq->out_dir, out, err);
        }
        for (size_t c = 0; st == PMO_OK && c < out->k; ++c) {
            st = pt_write_trace(rq->out_dir, c, &tr[c], err);
        }
        if (st == PMO_OK) {
            st = pt_write_pieces(rq->out_dir, in, pieces, np, err);
        }
        if (st == PMO_OK) {
            st = multiset_write(path, ms, err);
        }
        if (st == PMO_OK) {
            pt_make_plot(rq->out_dir, out);
        }
    }
    for (size_t c = 0; c < PM_MULTI_MAX_SETS; ++c) {
        free(tr[c].t_s);
        free(tr[c].v_mps);
    }
    free(pieces);
    pt_input_free(in);
    free(in);
    return pmo_as_input_error(st, err);
}
