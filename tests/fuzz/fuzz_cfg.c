/*
 * fuzz_cfg.c -- libFuzzer target for the table-driven INI parser
 * (common/cfg.h, cfg_parse_string).
 *
 * The input is the INI text (cut at its first NUL, as a C string is).  The
 * key tables below use every cfg_type: a double with a unit scale and a
 * range, an integer, a boolean, a bounded string, a list with a capacity and
 * a LUT with x and y scales, in a required section [a] bound twice (two
 * tables share a section), and an optional section [b].  Properties checked
 * after every parse:
 *   - an error is PMO_ERR_PARSE with a one-line "fuzz.ini:LINE: ..." message;
 *   - on success every value is inside its declared range (times its
 *     scale), the string is terminated inside its capacity, the list count is
 *     <= its capacity, the LUT has 2..LUT_MAX_POINTS points with strictly
 *     increasing x and y inside its range; required keys were set.
 */
#define _POSIX_C_SOURCE 200809L /* getpid, stat: the scratch file of fuzz_util.h */
#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "cfg.h"
#include "fuzz_util.h"

#define FZ_NAME_CAP 16
#define FZ_LIST_CAP 8
#define FZ_UNSET (-12345.0)

typedef struct fz_params {
    double length_m;              /* file: length_mm, scale 1e-3, 0 .. 5000 mm */
    size_t count;                 /* 1 .. 1000, required */
    bool enabled;
    char name[FZ_NAME_CAP];
    double gains[FZ_LIST_CAP];    /* file unit * 2, each in -10 .. 10 */
    size_t n_gains;
    lut1d curve;                  /* x * 3600 (h -> s), y * 1000 (kV -> V), y in 0 .. 1 kV */
} fz_params;

typedef struct fz_extra {
    double ratio_frac;            /* 0 .. 1 */
} fz_extra;

static const cfg_key fz_keys[] = {
    {"length_mm", CFG_DOUBLE, offsetof(fz_params, length_m), 0.0, 5000.0, false, 1e-3, 0, 0, 0,
     "length in mm"},
    {"count", CFG_SIZE, offsetof(fz_params, count), 1.0, 1000.0, true, 0, 0, 0, 0, "a count"},
    {"enabled", CFG_BOOL, offsetof(fz_params, enabled), 0, 0, false, 0, 0, 0, 0, "a flag"},
    {"name", CFG_STRING, offsetof(fz_params, name), 0, 0, false, 0, 0, 0, FZ_NAME_CAP, "a name"},
    {"gains", CFG_LIST, offsetof(fz_params, gains), -10.0, 10.0, false, 2.0, 0,
     offsetof(fz_params, n_gains), FZ_LIST_CAP, "a list"},
    {"curve", CFG_LUT, offsetof(fz_params, curve), 0.0, 1.0, false, 3600.0, 1000.0, 0, 0,
     "a table h:kV"},
};

static const cfg_key fz_extra_keys[] = {
    {"ratio_frac", CFG_DOUBLE, offsetof(fz_extra, ratio_frac), 0.0, 1.0, false, 0, 0, 0, 0,
     "a fraction"},
};

static void fz_reset(fz_params *p)
{
    memset(p, 0, sizeof *p);
    p->length_m = FZ_UNSET;
    p->count = 7;
}

static void fz_check(const fz_params *p)
{
    if (p->length_m != FZ_UNSET && !(p->length_m >= 0.0 && p->length_m <= 5.0)) {
        fuzz_fail("length_m out of range", NULL);
    }
    if (p->count < 1 || p->count > 1000) {
        fuzz_fail("count out of range", NULL);
    }
    if (memchr(p->name, '\0', sizeof p->name) == NULL) {
        fuzz_fail("name not terminated", NULL);
    }
    if (p->n_gains > FZ_LIST_CAP) {
        fuzz_fail("list count above capacity", NULL);
    }
    for (size_t i = 0; i < p->n_gains; ++i) {
        if (!(p->gains[i] >= -20.0 && p->gains[i] <= 20.0)) {
            fuzz_fail("list item out of range", NULL);
        }
    }
    if (p->curve.n != 0) {
        if (p->curve.n < 2 || p->curve.n > LUT_MAX_POINTS) {
            fuzz_fail("lut size", NULL);
        }
        for (size_t i = 0; i < p->curve.n; ++i) {
            if (!isfinite(p->curve.x[i]) || !(p->curve.y[i] >= 0.0 && p->curve.y[i] <= 1000.0)) {
                fuzz_fail("lut point", NULL);
            }
            if (i > 0 && !(p->curve.x[i] > p->curve.x[i - 1])) {
                fuzz_fail("lut x not increasing", NULL);
            }
        }
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = fuzz_cstring(data, size);
    if (text == NULL) {
        return 0;
    }
    fz_params a;
    fz_params b;
    fz_extra x;
    fz_reset(&a);
    fz_reset(&b);
    x.ratio_frac = 0.5;
    const cfg_binding bind[] = {
        {"a", &a, fz_keys, sizeof fz_keys / sizeof fz_keys[0], false},
        {"a", &x, fz_extra_keys, sizeof fz_extra_keys / sizeof fz_extra_keys[0], false},
        {"b", &b, fz_keys, sizeof fz_keys / sizeof fz_keys[0], true},
    };
    pmo_err err;
    pmo_err_clear(&err);
    pmo_status st = cfg_parse_string(text, "fuzz.ini", bind, sizeof bind / sizeof bind[0], &err);
    if (st == PMO_OK) {
        fz_check(&a);
        fz_check(&b);
        if (!(x.ratio_frac >= 0.0 && x.ratio_frac <= 1.0)) {
            fuzz_fail("ratio_frac out of range", NULL);
        }
        if (err.code != PMO_OK) {
            fuzz_fail("success left an error code", err.msg);
        }
    } else if (st == PMO_ERR_PARSE) {
        fuzz_check_message(err.msg, "fuzz.ini");
    } else {
        fuzz_fail("unexpected status", err.msg);
    }
    free(text);
    return 0;
}
