/*
 * lut.h -- one-dimensional look-up tables with linear interpolation.
 *
 * A lut1d holds up to LUT_MAX_POINTS breakpoints inline (no allocation), so a
 * params struct that contains one stays a plain copyable value, shared
 * read-only between threads.  Breakpoints are strictly increasing and every
 * value finite; lut1d_init validates that once.  Lookups clamp at the ends and
 * report saturation through an optional flag.
 */
#ifndef PMO_LUT_H
#define PMO_LUT_H

#include <stdbool.h>
#include <stddef.h>

#include "pmo_status.h"

#define LUT_MAX_POINTS 64

typedef struct lut1d {
    size_t n;                 /* number of breakpoints, 2..LUT_MAX_POINTS */
    double x[LUT_MAX_POINTS]; /* strictly increasing */
    double y[LUT_MAX_POINTS];
} lut1d;

/* Copies 'n' points into 'lut' after checking n in [2, LUT_MAX_POINTS],
 * finiteness, and strictly increasing 'x'.  'name' prefixes the message. */
pmo_status lut1d_init(lut1d *lut, const double *x, const double *y, size_t n,
                      const char *name, pmo_err *err);

/* Re-validates an already filled table (e.g. one filled by the config). */
pmo_status lut1d_validate(const lut1d *lut, const char *name, pmo_err *err);

/* Linear interpolation at 'x', clamped to [x[0], x[n-1]].  '*saturated' (may
 * be NULL) is set true when 'x' was outside the table, false otherwise.
 * 'lut' must have been validated.  Thread-safe (read-only). */
double lut1d_eval(const lut1d *lut, double x, bool *saturated);

/* lut1d_eval (same result, bit for bit) that first tries segment '*seg',
 * the one the previous call used: a caller whose input moves slowly (a
 * fixed-step simulation) skips the search.  '*seg' is caller-owned state,
 * 0 initially; it is updated when the search runs. */
double lut1d_eval_hint(const lut1d *lut, double x, size_t *seg);

/* true when y is strictly increasing (needed to invert a table). */
bool lut1d_is_increasing(const lut1d *lut);

/* true when y is strictly decreasing. */
bool lut1d_is_decreasing(const lut1d *lut);

/* Inverse lookup for a strictly monotonic table: the x at which the table
 * takes value 'y', clamped to the table's range. */
double lut1d_eval_inverse(const lut1d *lut, double y, bool *saturated);

#endif /* PMO_LUT_H */
