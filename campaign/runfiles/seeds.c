/*
 * seeds.c -- RUN/seeds.csv (seeds.h), in front_io's format.
 */
#include "seeds.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "front_io.h"

pmo_status seeds_write(const char *path, const design *seeds, size_t n, pmo_err *err)
{
    pmopt_front t;
    memset(&t, 0, sizeof t);
    t.n_cols = 1 + DESIGN_N_VEC;
    t.n_rows = n;
    snprintf(t.names[0], PMOPT_FRONT_NAME_LEN, "row");
    for (size_t k = 0; k < DESIGN_N_VEC; ++k) {
        snprintf(t.names[1 + k], PMOPT_FRONT_NAME_LEN, "%s", design_field_name(k));
    }
    t.values = malloc((n > 0 ? n : 1) * t.n_cols * sizeof *t.values);
    if (t.values == NULL) {
        return pmo_fail(err, PMO_ERR_NOMEM, "seeds: out of memory");
    }
    for (size_t r = 0; r < n; ++r) {
        t.values[r * t.n_cols] = (double)r;
        design_to_vector(&seeds[r], t.values + r * t.n_cols + 1);
    }
    pmo_status st = pmopt_front_write(path, &t, err);
    free(t.values);
    return st;
}

pmo_status seeds_read(const char *path, const design *base, design **out, size_t *n,
                      pmo_err *err)
{
    *out = NULL;
    *n = 0;
    struct stat sb;
    if (stat(path, &sb) != 0) {
        return PMO_OK;
    }
    pmopt_front t;
    pmo_status st = pmopt_front_read(path, &t, err);
    if (st != PMO_OK) {
        return pmo_as_input_error(st, err);
    }
    size_t col[DESIGN_N_VEC];
    for (size_t k = 0; k < DESIGN_N_VEC && st == PMO_OK; ++k) {
        long c = pmopt_front_col(&t, design_field_name(k));
        if (c < 0) {
            st = pmo_fail(err, PMO_ERR_PARSE, "%s:1: no column '%s' (expected the %d design "
                                              "columns pmopt wrote)",
                          path, design_field_name(k), DESIGN_N_VEC);
        } else {
            col[k] = (size_t)c;
        }
    }
    design *d = st == PMO_OK ? calloc(t.n_rows > 0 ? t.n_rows : 1, sizeof *d) : NULL;
    if (st == PMO_OK && d == NULL) {
        st = pmo_fail(err, PMO_ERR_NOMEM, "seeds: out of memory");
    }
    for (size_t r = 0; st == PMO_OK && r < t.n_rows; ++r) {
        double x[DESIGN_N_VEC];
        for (size_t k = 0; k < DESIGN_N_VEC; ++k) {
            x[k] = pmopt_front_at(&t, r, col[k]);
        }
        d[r] = *base;
        design_from_vector(&d[r], x);
    }
    size_t rows = t.n_rows;
    pmopt_front_free(&t);
    if (st != PMO_OK) {
        free(d);
        return st;
    }
    *out = d;
    *n = rows;
    return PMO_OK;
}
