/*
 * convergence.h -- RUN/convergence.csv, one row per generation of a
 * campaign, computed from the population after survival:
 *   generation, evaluations, feasible (members with no constraint
 *   violated), front_size (feasible members of the first front),
 *   hypervolume (of that front w.r.t. the run's reference point),
 *   best_<objective> (least value over the feasible members; nan when none)
 * Every value is written with %.17g, so a resumed run rewrites the rows it
 * kept with the same bytes.  One reader and one writer.
 *
 * Nothing here prints; reentrant.
 */
#ifndef PMOPT_CONVERGENCE_H
#define PMOPT_CONVERGENCE_H

#include <stddef.h>

#include "nsga2.h"
#include "pmo_status.h"

#define CONV_MAX_OBJ 3

typedef struct conv_row {
    size_t generation, evaluations, feasible, front_size;
    double hv, best_f[CONV_MAX_OBJ];
} conv_row;

typedef struct conv_log {
    conv_row *rows;
    size_t n, cap;
} conv_log;

/* The row of the run's current population; 'hv_ref' has n_obj entries. */
pmo_status conv_compute(const nsga2_run *run, size_t n_obj, const double *hv_ref, conv_row *row,
                        pmo_err *err);

/* Appends a row (PMO_ERR_NOMEM when it cannot grow). */
pmo_status conv_push(conv_log *log, const conv_row *row, pmo_err *err);

/* Writes the log to 'path' atomically; 'obj_names' are the n_obj objective
 * column names (front.csv's), each prefixed with "best_". */
pmo_status conv_write(const char *path, const conv_log *log, size_t n_obj,
                      const char *const *obj_names, pmo_err *err);

/* On resume: appends the rows of an earlier convergence.csv whose
 * generation is below 'g'.  PMO_ERR_PARSE "PATH:LINE: ..." for a file that
 * is not such a log. */
pmo_status conv_load(const char *path, size_t g, size_t n_obj, conv_log *log, pmo_err *err);

/* Frees the rows; the log is empty afterwards. */
void conv_free(conv_log *log);

#endif /* PMOPT_CONVERGENCE_H */
