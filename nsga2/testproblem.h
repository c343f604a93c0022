/*
 * testproblem.h -- NSGA-II (nsga2/nsga2.h) on a standard test problem
 * (nsga2/nsga2_problems.h), for scoring the library against published
 * results: the run, an optional warm start and checkpoint/resume, and the
 * final feasible non-dominated front as CSV -- header "f1,f2[,f3]", one row
 * per solution sorted by f1, every value with %.17g (round-trips), written
 * atomically -- with its hypervolume w.r.t. TESTPROBLEM_HV_REF in every
 * objective and that of the true front for scale.
 *
 * Warm start: the rows of a CSV file (n_var comma-separated values per row,
 * an optional header line, at most pop rows, within the bounds); the rest of
 * the population is random.
 *
 * Errors: PMO_ERR_PARSE / PMO_ERR_ARG for bad input, found before anything
 * is written (the output file is opened before the run); other codes for
 * a failed run or write.  Nothing here prints.
 */
#ifndef PMOPT_TESTPROBLEM_H
#define PMOPT_TESTPROBLEM_H

#include <signal.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "nsga2_problems.h"
#include "pmo_status.h"

#define TESTPROBLEM_HV_REF 1.1

typedef struct testproblem_request {
    const nsga2_testproblem *tp;
    const char *out;         /* FRONT.csv */
    const char *checkpoint;  /* NULL: none (with resume: the resume file) */
    const char *resume;      /* NULL: a new run */
    const char *init;        /* NULL: no warm start */
    size_t pop, generations, threads;
    uint64_t seed;
} testproblem_request;

typedef struct testproblem_result {
    size_t pop, threads, generation, evaluations, failed, front_size;
    double wall_s;
    bool stopped;            /* by 'stop' before the last generation */
    bool have_hv;
    double hv, hv_true;
    char hv_note[PMO_ERR_MSG_LEN]; /* why the hypervolume is missing */
} testproblem_result;

/* Runs the problem of 'rq'; '*stop' (may be NULL) nonzero stops after the
 * current generation, and the front so far is written. */
pmo_status testproblem_run(const testproblem_request *rq, const volatile sig_atomic_t *stop,
                           testproblem_result *res, pmo_err *err);

#endif /* PMOPT_TESTPROBLEM_H */
