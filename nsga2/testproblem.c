/*
 * testproblem.c -- NSGA-II on a test problem with its front file
 * (testproblem.h).
 */
#include "testproblem.h"

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "nsga2.h"
#include "pmo_io.h"

#define TP_MAX_VAR 64

typedef struct tp_row {
    double f[3];
} tp_row;

static int tp_row_cmp(const void *a, const void *b)
{
    const tp_row *ra = a, *rb = b;
    for (size_t m = 0; m < 3; ++m) {
        if (ra->f[m] < rb->f[m]) {
            return -1;
        }
        if (ra->f[m] > rb->f[m]) {
            return 1;
        }
    }
    return 0;
}

static int tp_progress(const nsga2_progress *p, void *user)
{
    (void)p;
    const volatile sig_atomic_t *stop = user;
    return stop != NULL && *stop != 0;
}

/* Reads the warm-start rows of 'path' into rows[max_rows * n_var]; a first
 * line that does not start with a number is a header.  Errors name
 * "PATH:LINE". */
static pmo_status tp_read_init(const char *path, size_t n_var, size_t max_rows, double *rows,
                               size_t *n_rows, pmo_err *err)
{
    FILE *fp = NULL;
    pmo_status ost = pmo_open_input(path, "a CSV of rows", &fp, err);
    if (ost != PMO_OK) {
        return pmo_as_input_error(ost, err);
    }
    char line[8192];
    size_t line_no = 0;
    size_t n = 0;
    pmo_status st = PMO_OK;
    while (st == PMO_OK && fgets(line, sizeof line, fp) != NULL) {
        ++line_no;
        if (strchr(line, '\n') == NULL && !feof(fp)) {
            st = pmo_fail(err, PMO_ERR_PARSE, "%s:%zu: line too long", path, line_no);
            break;
        }
        const char *p = line;
        while (*p == ' ' || *p == '\t') {
            ++p;
        }
        if (*p == '\n' || *p == '\r' || *p == '\0') {
            continue;
        }
        char *end;
        double v = strtod(p, &end);
        if (end == p) {
            if (line_no == 1) {
                continue; /* header */
            }
            st = pmo_fail(err, PMO_ERR_PARSE, "%s:%zu: not a number", path, line_no);
            break;
        }
        if (n >= max_rows) {
            st = pmo_fail(err, PMO_ERR_PARSE, "%s:%zu: more than --pop %zu rows", path, line_no,
                          max_rows);
            break;
        }
        for (size_t k = 0; k < n_var; ++k) {
            if (k > 0) {
                if (*end != ',') {
                    st = pmo_fail(err, PMO_ERR_PARSE, "%s:%zu: %zu values, expected %zu", path,
                                  line_no, k, n_var);
                    break;
                }
                p = end + 1;
                v = strtod(p, &end);
                if (end == p) {
                    st = pmo_fail(err, PMO_ERR_PARSE, "%s:%zu: value %zu is not a number", path,
                                  line_no, k + 1);
                    break;
                }
            }
            if (!isfinite(v)) {
                st = pmo_fail(err, PMO_ERR_PARSE, "%s:%zu: value %zu is not finite", path,
                              line_no, k + 1);
                break;
            }
            rows[n * n_var + k] = v;
        }
        while (st == PMO_OK && (*end == ' ' || *end == '\t' || *end == '\r')) {
            ++end;
        }
        if (st == PMO_OK && *end != '\n' && *end != '\0') {
            st = pmo_fail(err, PMO_ERR_PARSE, "%s:%zu: more than %zu values", path, line_no,
                          n_var);
        }
        ++n;
    }
    fclose(fp);
    *n_rows = n;
    return st;
}

/* Writes the front (sorted rows) into the open atomic file and commits. */
static pmo_status tp_write_front(pmo_atomic_file *af, const tp_row *rows, size_t n, size_t n_obj,
                                 pmo_err *err)
{
    for (size_t m = 0; m < n_obj; ++m) {
        fprintf(af->fp, "%sf%zu", m > 0 ? "," : "", m + 1);
    }
    fputc('\n', af->fp);
    for (size_t i = 0; i < n; ++i) {
        for (size_t m = 0; m < n_obj; ++m) {
            fprintf(af->fp, "%s%.17g", m > 0 ? "," : "", rows[i].f[m]);
        }
        fputc('\n', af->fp);
    }
    return pmo_atomic_commit(af, err);
}

pmo_status testproblem_run(const testproblem_request *rq, const volatile sig_atomic_t *stop,
                           testproblem_result *res, pmo_err *err)
{
    memset(res, 0, sizeof *res);
    const nsga2_testproblem *tp = rq->tp;
    if (tp == NULL || tp->n_var > TP_MAX_VAR) {
        return pmo_fail(err, PMO_ERR_ARG, "testproblem: no such problem");
    }
    double lower[TP_MAX_VAR], upper[TP_MAX_VAR];
    nsga2_problem problem;
    nsga2_testproblem_setup(tp, &problem, lower, upper);
    nsga2_settings s;
    nsga2_settings_default(&s, tp->n_var);
    s.pop_size = rq->pop;
    s.generations = rq->generations;
    s.seed = rq->seed;
    s.n_threads = rq->threads;
    s.checkpoint_path = rq->checkpoint != NULL ? rq->checkpoint : rq->resume;
    s.progress = tp_progress;
    s.progress_user = (void *)(uintptr_t)stop;

    nsga2_run *run = NULL;
    pmo_status st = nsga2_create(&run, &problem, &s, err);
    if (st != PMO_OK) {
        return st == PMO_ERR_PARSE ? st : pmo_fail(err, PMO_ERR_ARG, "%.480s", err->msg);
    }
    if (rq->resume != NULL && (st = nsga2_resume(run, rq->resume, err)) != PMO_OK) {
        nsga2_destroy(run);
        return pmo_as_input_error(st, err);
    }
    if (rq->init != NULL) {
        double *rows0 = malloc(rq->pop * tp->n_var * sizeof *rows0);
        size_t n0 = 0;
        st = rows0 == NULL ? pmo_fail(err, PMO_ERR_NOMEM, "out of memory")
                           : tp_read_init(rq->init, tp->n_var, rq->pop, rows0, &n0, err);
        if (st == PMO_OK) {
            /* validates every row (bounds, finiteness) before writing anything */
            st = nsga2_init(run, rows0, n0, err);
            if (st != PMO_OK) {
                char msg[PMO_ERR_MSG_LEN];
                snprintf(msg, sizeof msg, "%s", err->msg);
                st = pmo_fail(err, PMO_ERR_PARSE, "%s: %.480s", rq->init, msg);
            }
        }
        free(rows0);
        if (st != PMO_OK) {
            nsga2_destroy(run);
            return st;
        }
    }
    /* Open the output first, so that an unwritable path fails before the run. */
    pmo_atomic_file af;
    if ((st = pmo_atomic_open(&af, rq->out, err)) != PMO_OK) {
        nsga2_destroy(run);
        return PMO_ERR_ARG;
    }
    const double t0_s = omp_get_wtime();
    st = nsga2_solve(run, err);
    res->wall_s = omp_get_wtime() - t0_s;
    if (st != PMO_OK) {
        pmo_atomic_abort(&af);
        nsga2_destroy(run);
        return st == PMO_ERR_PARSE || st == PMO_ERR_ARG ? PMO_ERR_IO : st;
    }
    const size_t N = nsga2_pop_size(run);
    const size_t n_obj = tp->n_obj;
    size_t *idx = malloc(N * sizeof *idx);
    tp_row *rows = malloc(N * sizeof *rows);
    double *pts = malloc(N * n_obj * sizeof *pts);
    if (idx == NULL || rows == NULL || pts == NULL) {
        free(idx);
        free(rows);
        free(pts);
        pmo_atomic_abort(&af);
        nsga2_destroy(run);
        return pmo_fail(err, PMO_ERR_NOMEM, "out of memory");
    }
    const size_t n = nsga2_front(run, idx);
    const double *f = nsga2_pop_f(run);
    for (size_t i = 0; i < n; ++i) {
        memset(&rows[i], 0, sizeof rows[i]);
        for (size_t m = 0; m < n_obj; ++m) {
            rows[i].f[m] = f[idx[i] * n_obj + m];
            pts[i * n_obj + m] = rows[i].f[m];
        }
    }
    qsort(rows, n, sizeof *rows, tp_row_cmp);
    const double ref[3] = {TESTPROBLEM_HV_REF, TESTPROBLEM_HV_REF, TESTPROBLEM_HV_REF};
    pmo_err hv_err;
    pmo_err_clear(&hv_err);
    pmo_status hst = nsga2_hypervolume(pts, n, n_obj, ref, &res->hv, &hv_err);
    const size_t n_true = 4096;
    double *front_true = malloc(n_true * n_obj * sizeof *front_true);
    if (hst == PMO_OK && front_true != NULL) {
        const size_t k = nsga2_testproblem_front(tp, n_true, front_true);
        hst = nsga2_hypervolume(front_true, k, n_obj, ref, &res->hv_true, &hv_err);
    }
    res->have_hv = hst == PMO_OK;
    snprintf(res->hv_note, sizeof res->hv_note, "%s", hv_err.msg);
    free(front_true);
    free(pts);
    free(idx);
    st = tp_write_front(&af, rows, n, n_obj, err);
    free(rows);
    res->pop = N;
    res->threads = nsga2_thread_count(run);
    res->generation = nsga2_generation(run);
    res->evaluations = nsga2_evaluations(run);
    res->failed = nsga2_failed_evaluations(run);
    res->front_size = n;
    res->stopped = nsga2_stopped(run);
    nsga2_destroy(run);
    return st;
}
