/*
 * fuzz_cycle.c -- libFuzzer target for the drive-cycle CSV reader
 * (plant/cycle.h, cycle_parse_csv; the input is the file's bytes, length
 * given, NULs included).
 *
 * Properties:
 *   - an error is PMO_ERR_PARSE (or PMO_ERR_NOMEM) with a one-line
 *     "fuzz.csv:LINE: ..." message, and the output cycle is empty;
 *   - on success the invariants of cycle.h hold: n >= 2, t_s[0] == 0,
 *     strictly increasing finite times, finite speeds >= 0; the speed
 *     interpolation at breakpoints, midpoints and outside the cycle stays
 *     between the neighbouring breakpoint speeds; the distance is finite and
 *     >= 0; the name is the base name "fuzz".
 */
#define _POSIX_C_SOURCE 200809L /* getpid, stat: the scratch file of fuzz_util.h */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "cycle.h"
#include "fuzz_util.h"

static void fz_check_cycle(const cycle *c)
{
    if (c->n < 2 || c->t_s == NULL || c->v_mps == NULL) {
        fuzz_fail("cycle has fewer than 2 points", NULL);
    }
    if (c->t_s[0] != 0.0) {
        fuzz_fail("first time is not 0", NULL);
    }
    double vmax = 0.0;
    for (size_t i = 0; i < c->n; ++i) {
        if (!isfinite(c->t_s[i]) || !isfinite(c->v_mps[i]) || c->v_mps[i] < 0.0) {
            fuzz_fail("non-finite or negative point", NULL);
        }
        if (i > 0 && !(c->t_s[i] > c->t_s[i - 1])) {
            fuzz_fail("time not strictly increasing", NULL);
        }
        vmax = fmax(vmax, c->v_mps[i]);
    }
    /* the first 64 and the last 64 segments: enough for the property, cheap */
    for (size_t i = 0; i + 1 < c->n; ++i) {
        if (i == 64 && c->n > 130) {
            i = c->n - 66;
            continue;
        }
        double lo = fmin(c->v_mps[i], c->v_mps[i + 1]);
        double hi = fmax(c->v_mps[i], c->v_mps[i + 1]);
        double mid = c->t_s[i] + 0.5 * (c->t_s[i + 1] - c->t_s[i]);
        double v = cycle_speed_mps(c, mid);
        if (!(v >= lo - 1e-9 * (1.0 + hi) && v <= hi + 1e-9 * (1.0 + hi))) {
            fuzz_fail("interpolated speed outside its segment", NULL);
        }
        if (cycle_speed_mps(c, c->t_s[i]) != c->v_mps[i]) {
            fuzz_fail("speed at a breakpoint differs from the breakpoint", NULL);
        }
    }
    if (cycle_speed_mps(c, -1.0) != c->v_mps[0] ||
        cycle_speed_mps(c, c->t_s[c->n - 1] + 1.0) != c->v_mps[c->n - 1]) {
        fuzz_fail("speed outside the cycle is not clamped", NULL);
    }
    double d_m = cycle_distance_m(c);
    if (!(d_m >= 0.0) || isnan(d_m)) {
        fuzz_fail("distance negative or NaN", NULL);
    }
    if (cycle_max_speed_mps(c) != vmax) {
        fuzz_fail("max speed differs from the largest breakpoint", NULL);
    }
    if (cycle_duration_s(c) != c->t_s[c->n - 1]) {
        fuzz_fail("duration differs from the last time", NULL);
    }
    if (strcmp(c->name, "fuzz") != 0) {
        fuzz_fail("name is not the base name", c->name);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    cycle c;
    memset(&c, 0xA5, sizeof c); /* the reader must not rely on a cleared output */
    pmo_err err;
    pmo_err_clear(&err);
    /* libFuzzer's buffer is exactly 'size' bytes: ASan catches a read past it */
    pmo_status st = cycle_parse_csv((const char *)data, size, "fuzz.csv", &c, &err);
    if (st == PMO_OK) {
        fz_check_cycle(&c);
    } else if (st == PMO_ERR_PARSE) {
        fuzz_check_message(err.msg, "fuzz.csv");
        if (c.n != 0 || c.t_s != NULL || c.v_mps != NULL) {
            fuzz_fail("failed parse left a non-empty cycle", err.msg);
        }
    } else if (st != PMO_ERR_NOMEM) {
        fuzz_fail("unexpected status", err.msg);
    }
    cycle_free(&c);
    return 0;
}
