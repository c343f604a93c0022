/*
 * nsga2_ops.c -- variation operators for real variables within bounds
 * [yl, yu], written from the published algorithms:
 *
 * Bounded simulated binary crossover (Deb & Agrawal, Complex Systems 9, 1995;
 * bounded form as in Deb's NSGA-II code description).  For a pair crossed
 * (probability p_cross), each variable is crossed with probability 1/2 when
 * |y2 - y1| > 1e-14 (y1 < y2):
 *   beta   = 1 + 2 (y1 - yl) / (y2 - y1)       (lower child, distance to yl)
 *   alpha  = 2 - beta^-(eta_c + 1)
 *   betaq  = (u alpha)^(1/(eta_c+1))               if u <= 1/alpha
 *          = (1 / (2 - u alpha))^(1/(eta_c+1))     otherwise
 *   c1     = 0.5 ((y1 + y2) - betaq (y2 - y1))
 * and the same with beta = 1 + 2 (yu - y2)/(y2 - y1) for c2 =
 * 0.5 ((y1 + y2) + betaq (y2 - y1)), one u for both; children are clamped to
 * the bounds and swapped with probability 1/2.
 *
 * Bounded polynomial mutation (Deb & Goyal 1996, the "highly disruptive"
 * bounded variant): with d1 = (y - yl)/(yu - yl), d2 = (yu - y)/(yu - yl),
 * p = 1/(eta_m + 1) and u uniform:
 *   u <= 1/2: dq = (2u + (1 - 2u)(1 - d1)^(eta_m+1))^p - 1
 *   u >  1/2: dq = 1 - (2(1 - u) + 2(u - 1/2)(1 - d2)^(eta_m+1))^p
 *   y += dq (yu - yl), clamped to the bounds.
 * Both keep every child inside [yl, yu].
 */
#include <math.h>

#include "nsga2_internal.h"

#define SBX_EPS 1.0e-14

static double sbx_betaq(double u, double beta, double eta_c)
{
    const double alpha = 2.0 - pow(beta, -(eta_c + 1.0));
    if (u <= 1.0 / alpha) {
        return pow(u * alpha, 1.0 / (eta_c + 1.0));
    }
    return pow(1.0 / (2.0 - u * alpha), 1.0 / (eta_c + 1.0));
}

static double clamp(double v, double lo, double hi)
{
    return v < lo ? lo : (v > hi ? hi : v);
}

void nsga2_sbx(nsga2_rng *r, const double *p1, const double *p2, double *c1, double *c2,
               const double *lower, const double *upper, size_t n_var, double p_cross,
               double eta_c)
{
    if (!(nsga2_rng_uniform(r) < p_cross)) {
        for (size_t k = 0; k < n_var; ++k) {
            c1[k] = p1[k];
            c2[k] = p2[k];
        }
        return;
    }
    for (size_t k = 0; k < n_var; ++k) {
        if (nsga2_rng_uniform(r) >= 0.5 || fabs(p1[k] - p2[k]) <= SBX_EPS) {
            c1[k] = p1[k];
            c2[k] = p2[k];
            continue;
        }
        const double y1 = fmin(p1[k], p2[k]);
        const double y2 = fmax(p1[k], p2[k]);
        const double yl = lower[k];
        const double yu = upper[k];
        const double u = nsga2_rng_uniform(r);
        const double d = y2 - y1;
        const double bq1 = sbx_betaq(u, 1.0 + 2.0 * (y1 - yl) / d, eta_c);
        const double bq2 = sbx_betaq(u, 1.0 + 2.0 * (yu - y2) / d, eta_c);
        const double a = clamp(0.5 * ((y1 + y2) - bq1 * d), yl, yu);
        const double b = clamp(0.5 * ((y1 + y2) + bq2 * d), yl, yu);
        if (nsga2_rng_uniform(r) < 0.5) {
            c1[k] = b;
            c2[k] = a;
        } else {
            c1[k] = a;
            c2[k] = b;
        }
    }
}

void nsga2_mutate(nsga2_rng *r, double *x, const double *lower, const double *upper,
                  size_t n_var, double p_mut, double eta_m)
{
    const double mut_pow = 1.0 / (eta_m + 1.0);
    for (size_t k = 0; k < n_var; ++k) {
        if (!(nsga2_rng_uniform(r) < p_mut)) {
            continue;
        }
        const double yl = lower[k];
        const double yu = upper[k];
        const double y = x[k];
        const double span = yu - yl;
        const double u = nsga2_rng_uniform(r);
        double dq;
        if (u <= 0.5) {
            const double xy = 1.0 - (y - yl) / span;
            const double val = 2.0 * u + (1.0 - 2.0 * u) * pow(xy, eta_m + 1.0);
            dq = pow(val, mut_pow) - 1.0;
        } else {
            const double xy = 1.0 - (yu - y) / span;
            const double val = 2.0 * (1.0 - u) + 2.0 * (u - 0.5) * pow(xy, eta_m + 1.0);
            dq = 1.0 - pow(val, mut_pow);
        }
        x[k] = clamp(y + dq * span, yl, yu);
    }
}

void nsga2_sort_idx(size_t *idx, size_t n, size_t *tmp, nsga2_less_fn less, const void *ctx)
{
    /* Insertion sort on runs of 16, then bottom-up merging (stable). */
    const size_t run = 16;
    for (size_t lo = 0; lo < n; lo += run) {
        const size_t hi = lo + run < n ? lo + run : n;
        for (size_t i = lo + 1; i < hi; ++i) {
            const size_t v = idx[i];
            size_t j = i;
            while (j > lo && less(ctx, v, idx[j - 1])) {
                idx[j] = idx[j - 1];
                --j;
            }
            idx[j] = v;
        }
    }
    size_t *src = idx;
    size_t *dst = tmp;
    for (size_t width = run; width < n; width *= 2) {
        for (size_t lo = 0; lo < n; lo += 2 * width) {
            const size_t mid = lo + width < n ? lo + width : n;
            const size_t hi = lo + 2 * width < n ? lo + 2 * width : n;
            size_t i = lo, j = mid, o = lo;
            while (i < mid && j < hi) {
                dst[o++] = less(ctx, src[j], src[i]) ? src[j++] : src[i++];
            }
            while (i < mid) {
                dst[o++] = src[i++];
            }
            while (j < hi) {
                dst[o++] = src[j++];
            }
        }
        size_t *t = src;
        src = dst;
        dst = t;
    }
    if (src != idx) {
        for (size_t i = 0; i < n; ++i) {
            idx[i] = src[i];
        }
    }
}
