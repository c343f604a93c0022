/*
 * front_io.h -- the campaign's front.csv: one header line of column names,
 * then one row per non-dominated feasible solution, every value written with
 * %.17g (reads back to the same bits).  Column order (documented in README):
 *
 *   row                      0-based row number
 *   <pm_field(i)->name>      the PM_N_VEC controller decision variables in
 *                            pm.h vector order ("drive_normal.i_fcin_A", ...,
 *                            "b_min", ..., "soc_sc_init"), fixed ones included
 *   f1_<what>, f2_penalty    the objectives of the search (fast fidelity):
 *                            f1_j_fc_kJ or f1_h2_g; [f3_<what>] when configured
 *   g_<name>...              constraint values (<= 0 feasible)
 *   dyn_f1_<what>, dyn_f2_penalty [, dyn_f3_...]
 *                            the same objectives re-simulated with the dynamic
 *                            fidelity ("nan" where not re-simulated)
 *
 * One reader and one writer.  The reader accepts any such table: it checks the header, that every row
 * has as many fields as the header and that every field is a number ("nan"
 * allowed), and reports "FILE:LINE: ..." otherwise.
 */
#ifndef PMOPT_FRONT_IO_H
#define PMOPT_FRONT_IO_H

#include <stddef.h>

#include "pmo_status.h"

#define PMOPT_FRONT_MAX_COLS 256
#define PMOPT_FRONT_NAME_LEN 64

typedef struct pmopt_front {
    size_t n_rows;
    size_t n_cols;
    char names[PMOPT_FRONT_MAX_COLS][PMOPT_FRONT_NAME_LEN];
    double *values; /* [n_rows * n_cols], row-major; owned */
} pmopt_front;

/* Reads 'path'.  PMO_ERR_IO (missing/unreadable) or PMO_ERR_PARSE with
 * "FILE:LINE: what (expected ...)"; '*fr' is empty on error. */
pmo_status pmopt_front_read(const char *path, pmopt_front *fr, pmo_err *err);

/* Parses a front from memory; 'name' stands for the file in messages. */
pmo_status pmopt_front_parse(const char *text, size_t len, const char *name, pmopt_front *fr,
                             pmo_err *err);

/* Writes 'fr' to 'path' atomically: the header, then each row with the
 * 'row' column as an integer and every other value as %.17g ("nan" for
 * NaN).  PMO_ERR_IO when it cannot be written. */
pmo_status pmopt_front_write(const char *path, const pmopt_front *fr, pmo_err *err);

/* Index of column 'name', or -1. */
long pmopt_front_col(const pmopt_front *fr, const char *name);

/* Value at (row, col); no bounds check beyond the caller's. */
double pmopt_front_at(const pmopt_front *fr, size_t row, size_t col);

/* Frees the values; accepts an empty front. */
void pmopt_front_free(pmopt_front *fr);

#endif /* PMOPT_FRONT_IO_H */
