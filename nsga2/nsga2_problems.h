/*
 * nsga2_problems.h -- standard multi-objective test problems with known
 * Pareto fronts, for testing and benchmarking nsga2 (all minimised):
 *   ZDT1, ZDT2, ZDT3, ZDT4, ZDT6  (Zitzler, Deb, Thiele, Evol. Comp. 8(2), 2000)
 *   DTLZ2 with 3 objectives, k = 10 (Deb, Thiele, Laumanns, Zitzler 2002)
 *   CONSTR (Deb, "Multi-objective optimization using evolutionary
 *           algorithms", 2001, sec. 14.1): 2 variables, 2 constraints
 *   SLOW   ZDT1 plus about 1 ms of deterministic busy work per evaluation,
 *          for measuring parallel speed-up.
 * Dimensionless.  All functions here are thread-safe and allocation-free.
 */
#ifndef NSGA2_PROBLEMS_H
#define NSGA2_PROBLEMS_H

#include <stddef.h>

#include "nsga2.h"

typedef struct nsga2_testproblem {
    const char *name;
    size_t n_var, n_obj, n_con;
    nsga2_eval_fn eval;       /* 'user' is ignored */
    double hv_ref1;           /* HV of the true front for reference point 1.0 in every objective */
} nsga2_testproblem;

/* The problem named 'name' (case-insensitive), or NULL. */
const nsga2_testproblem *nsga2_testproblem_find(const char *name);

/* Number of problems and the i-th one (NULL when i >= count). */
size_t nsga2_testproblem_count(void);
const nsga2_testproblem *nsga2_testproblem_at(size_t i);

/* Writes the variable bounds into lower[n_var], upper[n_var]. */
void nsga2_testproblem_bounds(const nsga2_testproblem *tp, double *lower, double *upper);

/* Fills 'p' for use with nsga2_create; lower/upper must hold n_var values
 * and outlive the call to nsga2_create. */
void nsga2_testproblem_setup(const nsga2_testproblem *tp, nsga2_problem *p, double *lower,
                             double *upper);

/* Samples the true Pareto front with about n points into front[n*n_obj]
 * (n >= 2); returns the number written (<= n; fewer for the disconnected
 * ZDT3 front and the DTLZ2 grid). */
size_t nsga2_testproblem_front(const nsga2_testproblem *tp, size_t n, double *front);

#endif /* NSGA2_PROBLEMS_H */
