/*
 * cmd_testproblem.c -- 'pmopt testproblem NAME --pop N --generations G
 * --seed S [--threads T] --out FRONT.csv [--checkpoint FILE] [--resume FILE]
 * [--init X.csv]': argv and printing around testproblem_run
 * (nsga2/testproblem.h documents the run and the front file).
 * Ctrl-C stops after the current generation; the front so far is written
 * and the exit status is 1.  Bad input: one line on stderr, exit 2,
 * nothing written.
 */
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli_util.h"
#include "cmds.h"
#include "nsga2_problems.h"
#include "testproblem.h"

#define TP_CMD "testproblem"

/* Set by the SIGINT handler; the only state a signal handler may touch. */
static volatile sig_atomic_t tp_interrupted;

static void tp_on_sigint(int sig)
{
    (void)sig;
    tp_interrupted = 1;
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
    testproblem_request rq = {tp,     a.out, a.checkpoint,   a.resume,
                              a.init, a.pop, a.generations, a.threads, a.seed};
    testproblem_result res;
    pmo_err err;
    pmo_err_clear(&err);
    tp_interrupted = 0;
    void (*old_handler)(int) = signal(SIGINT, tp_on_sigint);
    pmo_status st = testproblem_run(&rq, &tp_interrupted, &res, &err);
    signal(SIGINT, old_handler == SIG_ERR ? SIG_DFL : old_handler);
    if (st != PMO_OK) {
        int code = pmopt_cli_exit_of(st);
        fprintf(stderr, "pmopt %s: %s\n", TP_CMD, err.msg);
        return code;
    }
    printf("problem=%s n_var=%zu n_obj=%zu n_con=%zu pop=%zu seed=%llu threads=%zu\n", tp->name,
           tp->n_var, tp->n_obj, tp->n_con, res.pop, (unsigned long long)a.seed, res.threads);
    printf("generations=%zu%s evaluations=%zu failed=%zu wall_s=%.3f\n", res.generation,
           res.stopped ? " (interrupted)" : "", res.evaluations, res.failed, res.wall_s);
    if (res.have_hv) {
        printf("front=%zu hypervolume=%.6f (ref %.1f; true front %.6f) out=%s\n", res.front_size,
               res.hv, TESTPROBLEM_HV_REF, res.hv_true, a.out);
    } else {
        printf("front=%zu hypervolume=n/a (%s) out=%s\n", res.front_size, res.hv_note, a.out);
    }
    return res.stopped ? PMOPT_EXIT_FAIL : PMOPT_EXIT_OK;
}
