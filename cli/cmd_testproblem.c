/*
 * cmd_testproblem.c -- 'pmopt testproblem NAME --pop N --generations G
 * --seed S [--threads T] --out FRONT.csv [--checkpoint FILE] [--resume FILE]
 * [--init X.csv]':
 * runs NSGA-II (nsga2/nsga2.h) on a standard test problem
 * (nsga2/nsga2_problems.h) and writes the final feasible non-dominated front
 * as CSV, header "f1,f2[,f3]", one row per solution sorted by f1, every value
 * with %.17g (round-trips), written atomically.  Prints a short summary on
 * stdout: evaluations, front size, hypervolume w.r.t. 1.1 in every
 * objective, and the HV of the true front for scale.
 * --init seeds the initial population (warm start) with the rows of X.csv
 * (n_var comma-separated values per row, an optional header line, at most N
 * rows); the rest is random.
 * Ctrl-C stops after the current generation; the front so far is written
 * and the exit status is 1.
 * Bad input: one line on stderr, exit 2, nothing written.
 */
#include <math.h>
#include <omp.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli_util.h"
#include "cmds.h"
#include "nsga2.h"
#include "nsga2_problems.h"
#include "pmo_io.h"

#define TP_CMD "testproblem"
#define TP_MAX_VAR 64
#define TP_HV_REF 1.1

/* Set by the SIGINT handler; the only state a signal handler may touch. */
static volatile sig_atomic_t tp_interrupted;

static void tp_on_sigint(int sig)
{
    (void)sig;
    tp_interrupted = 1;
}

static int tp_progress(const nsga2_progress *p, void *user)
{
    (void)p;
    (void)user;
    return tp_interrupted != 0;
}

static void tp_usage(FILE *out)
{
    fprintf(out,
            "usage: pmopt testproblem NAME --out FRONT.csv [--pop N] [--generations G]\n"
            "                         [--seed S] [--threads T] [--checkpoint FILE]\n"
            "                         [--resume FILE] [--init X.csv]\n\n"
            "Runs NSGA-II (SBX eta_c 20, pc 0.9, polynomial mutation eta_m 20, pm 1/n_var)\n"
            "on a standard test problem and writes the final non-dominated front.\n\n"
            "  NAME               one of:");
    for (size_t i = 0; i < nsga2_testproblem_count(); ++i) {
        fprintf(out, " %s", nsga2_testproblem_at(i)->name);
    }
    fprintf(out,
            "\n"
            "  --out FRONT.csv    front, header f1,f2[,f3], %%.17g, rows sorted by f1\n"
            "  --pop N            population size, even, >= 4 (default 100)\n"
            "  --generations G    generations after the initial population (default 250)\n"
            "  --seed S           random seed (default 1); same seed, same front, any T\n"
            "  --threads T        evaluation threads (default: all cores)\n"
            "  --checkpoint FILE  rewrite FILE atomically after every generation\n"
            "  --resume FILE      continue the run saved in FILE (same NAME, --pop);\n"
            "                     keeps checkpointing to FILE unless --checkpoint says else\n"
            "  --init X.csv       warm start: rows of n_var values (optional header line),\n"
            "                     at most N rows, within the bounds; the rest is random\n\n"
            "Prints evaluations, front size and hypervolume (reference 1.1 in every objective).\n"
            "Ctrl-C stops after the current generation and writes the front so far (exit 1).\n"
            "Exit status: 0 ok, 1 interrupted or run failed, 2 bad input (nothing written).\n");
}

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

typedef struct tp_args {
    const char *name, *out, *checkpoint, *resume, *init;
    size_t pop, generations, threads;
    uint64_t seed;
} tp_args;

static int tp_parse(int argc, char **argv, tp_args *a)
{
    memset(a, 0, sizeof *a);
    a->pop = 100;
    a->generations = 250;
    a->seed = 1;
    for (int i = 1; i < argc; ++i) {
        const char *value = NULL;
        pmo_err err;
        size_t v;
        if (pmopt_cli_option(argc, argv, &i, "--out", &value)) {
            if (value == NULL || value[0] == '\0') {
                return pmopt_cli_usage_error(TP_CMD, "--out needs a FILE.csv");
            }
            a->out = value;
        } else if (pmopt_cli_option(argc, argv, &i, "--checkpoint", &value)) {
            if (value == NULL || value[0] == '\0') {
                return pmopt_cli_usage_error(TP_CMD, "--checkpoint needs a FILE");
            }
            a->checkpoint = value;
        } else if (pmopt_cli_option(argc, argv, &i, "--resume", &value)) {
            if (value == NULL || value[0] == '\0') {
                return pmopt_cli_usage_error(TP_CMD, "--resume needs a FILE");
            }
            a->resume = value;
        } else if (pmopt_cli_option(argc, argv, &i, "--init", &value)) {
            if (value == NULL || value[0] == '\0') {
                return pmopt_cli_usage_error(TP_CMD, "--init needs an X.csv");
            }
            a->init = value;
        } else if (pmopt_cli_option(argc, argv, &i, "--pop", &value)) {
            if (pmopt_cli_parse_size("--pop", value, 4, (size_t)1 << 24, &a->pop, &err) != PMO_OK) {
                return pmopt_cli_usage_error(TP_CMD, "%s", err.msg);
            }
            if (a->pop % 2 != 0) {
                return pmopt_cli_usage_error(TP_CMD, "--pop %zu must be even", a->pop);
            }
        } else if (pmopt_cli_option(argc, argv, &i, "--generations", &value)) {
            if (pmopt_cli_parse_size("--generations", value, 0, (size_t)1 << 30, &a->generations,
                                     &err) != PMO_OK) {
                return pmopt_cli_usage_error(TP_CMD, "%s", err.msg);
            }
        } else if (pmopt_cli_option(argc, argv, &i, "--seed", &value)) {
            if (pmopt_cli_parse_size("--seed", value, 0, SIZE_MAX, &v, &err) != PMO_OK) {
                return pmopt_cli_usage_error(TP_CMD, "%s", err.msg);
            }
            a->seed = (uint64_t)v;
        } else if (pmopt_cli_option(argc, argv, &i, "--threads", &value)) {
            if (pmopt_cli_parse_size("--threads", value, 1, 1024, &a->threads, &err) != PMO_OK) {
                return pmopt_cli_usage_error(TP_CMD, "%s", err.msg);
            }
        } else if (argv[i][0] == '-') {
            return pmopt_cli_usage_error(TP_CMD, "unknown option '%s'", argv[i]);
        } else if (a->name == NULL) {
            a->name = argv[i];
        } else {
            return pmopt_cli_usage_error(TP_CMD, "unexpected argument '%s'", argv[i]);
        }
    }
    if (a->name == NULL) {
        return pmopt_cli_usage_error(TP_CMD, "missing problem NAME");
    }
    if (a->out == NULL) {
        return pmopt_cli_usage_error(TP_CMD, "missing --out FRONT.csv");
    }
    if (nsga2_testproblem_find(a->name) == NULL) {
        return pmopt_cli_usage_error(TP_CMD, "unknown problem '%s'", a->name);
    }
    if (a->init != NULL && a->resume != NULL) {
        return pmopt_cli_usage_error(TP_CMD, "--init and --resume exclude each other");
    }
    if ((a->checkpoint != NULL && strcmp(a->checkpoint, a->out) == 0) ||
        (a->resume != NULL && strcmp(a->resume, a->out) == 0)) {
        return pmopt_cli_usage_error(TP_CMD, "--out must differ from the checkpoint file");
    }
    return PMOPT_EXIT_OK;
}

/* Reads the warm-start rows of 'path' into rows[max_rows * n_var]; a first
 * line that does not start with a number is a header.  Errors name
 * "PATH:LINE". */
static pmo_status tp_read_init(const char *path, size_t n_var, size_t max_rows, double *rows,
                               size_t *n_rows, pmo_err *err)
{
    FILE *fp = fopen(path, "r");
    if (fp == NULL) {
        return pmo_fail(err, PMO_ERR_IO, "%s: cannot read", path);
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

int pmopt_cmd_testproblem(int argc, char **argv)
{
    if (pmopt_cli_wants_help(argc, argv)) {
        tp_usage(stdout);
        return PMOPT_EXIT_OK;
    }
    tp_args a;
    int rc = tp_parse(argc, argv, &a);
    if (rc != PMOPT_EXIT_OK) {
        return rc;
    }
    const nsga2_testproblem *tp = nsga2_testproblem_find(a.name);
    double lower[TP_MAX_VAR], upper[TP_MAX_VAR];
    nsga2_problem problem;
    nsga2_testproblem_setup(tp, &problem, lower, upper);
    nsga2_settings s;
    nsga2_settings_default(&s, tp->n_var);
    s.pop_size = a.pop;
    s.generations = a.generations;
    s.seed = a.seed;
    s.n_threads = a.threads;
    s.checkpoint_path = a.checkpoint != NULL ? a.checkpoint : a.resume;
    s.progress = tp_progress;

    pmo_err err;
    nsga2_run *run = NULL;
    if (nsga2_create(&run, &problem, &s, &err) != PMO_OK) {
        return pmopt_cli_usage_error(TP_CMD, "%s", err.msg);
    }
    if (a.resume != NULL && nsga2_resume(run, a.resume, &err) != PMO_OK) {
        nsga2_destroy(run);
        fprintf(stderr, "pmopt %s: %s\n", TP_CMD, err.msg);
        return PMOPT_EXIT_INPUT;
    }
    if (a.init != NULL) {
        double *rows0 = malloc(a.pop * tp->n_var * sizeof *rows0);
        size_t n0 = 0;
        pmo_status ist = rows0 == NULL ? pmo_fail(&err, PMO_ERR_NOMEM, "out of memory")
                                       : tp_read_init(a.init, tp->n_var, a.pop, rows0, &n0, &err);
        if (ist == PMO_OK) {
            /* validates every row (bounds, finiteness) before writing anything */
            ist = nsga2_init(run, rows0, n0, &err);
            if (ist != PMO_OK) {
                char msg[PMO_ERR_MSG_LEN];
                snprintf(msg, sizeof msg, "%s", err.msg);
                pmo_fail(&err, ist, "%s: %s", a.init, msg);
            }
        }
        free(rows0);
        if (ist != PMO_OK) {
            nsga2_destroy(run);
            fprintf(stderr, "pmopt %s: %s\n", TP_CMD, err.msg);
            return PMOPT_EXIT_INPUT;
        }
    }
    /* Open the output first, so that an unwritable path fails before the run. */
    pmo_atomic_file af;
    if (pmo_atomic_open(&af, a.out, &err) != PMO_OK) {
        nsga2_destroy(run);
        fprintf(stderr, "pmopt %s: %s\n", TP_CMD, err.msg);
        return PMOPT_EXIT_INPUT;
    }
    tp_interrupted = 0;
    void (*old_handler)(int) = signal(SIGINT, tp_on_sigint);
    const double t0_s = omp_get_wtime();
    const pmo_status st = nsga2_solve(run, &err);
    const double wall_s = omp_get_wtime() - t0_s;
    signal(SIGINT, old_handler == SIG_ERR ? SIG_DFL : old_handler);
    if (st != PMO_OK) {
        pmo_atomic_abort(&af);
        nsga2_destroy(run);
        fprintf(stderr, "pmopt %s: %s\n", TP_CMD, err.msg);
        return PMOPT_EXIT_FAIL;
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
        fprintf(stderr, "pmopt %s: out of memory\n", TP_CMD);
        return PMOPT_EXIT_FAIL;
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
    const double ref[3] = {TP_HV_REF, TP_HV_REF, TP_HV_REF};
    double hv = 0.0;
    pmo_status hst = nsga2_hypervolume(pts, n, n_obj, ref, &hv, &err);
    double hv_true = 0.0;
    const size_t n_true = 4096;
    double *front_true = malloc(n_true * n_obj * sizeof *front_true);
    if (hst == PMO_OK && front_true != NULL) {
        const size_t k = nsga2_testproblem_front(tp, n_true, front_true);
        hst = nsga2_hypervolume(front_true, k, n_obj, ref, &hv_true, &err);
    }
    free(front_true);
    free(pts);
    free(idx);
    const pmo_status wst = tp_write_front(&af, rows, n, n_obj, &err);
    free(rows);
    const bool stopped = nsga2_stopped(run);
    if (wst != PMO_OK) {
        nsga2_destroy(run);
        fprintf(stderr, "pmopt %s: %s\n", TP_CMD, err.msg);
        return PMOPT_EXIT_FAIL;
    }
    printf("problem=%s n_var=%zu n_obj=%zu n_con=%zu pop=%zu seed=%llu threads=%zu\n", tp->name,
           tp->n_var, n_obj, tp->n_con, N, (unsigned long long)a.seed, nsga2_thread_count(run));
    printf("generations=%zu%s evaluations=%zu failed=%zu wall_s=%.3f\n", nsga2_generation(run),
           stopped ? " (interrupted)" : "", nsga2_evaluations(run), nsga2_failed_evaluations(run),
           wall_s);
    if (hst == PMO_OK) {
        printf("front=%zu hypervolume=%.6f (ref %.1f; true front %.6f) out=%s\n", n, hv, TP_HV_REF,
               hv_true, a.out);
    } else {
        printf("front=%zu hypervolume=n/a (%s) out=%s\n", n, err.msg, a.out);
    }
    nsga2_destroy(run);
    return stopped ? PMOPT_EXIT_FAIL : PMOPT_EXIT_OK;
}
