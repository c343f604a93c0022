/*
 * cmd_testproblem.c -- 'pmopt testproblem NAME --pop N --generations G
 * --seed S [--threads T] --out FRONT.csv [--checkpoint FILE] [--resume FILE]
 * [--init X.csv]': the option table and printing around testproblem_run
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

#include "cli_options.h"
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

typedef struct tp_args {
    const char *name, *out, *checkpoint, *resume, *init;
    size_t pop, generations, threads;
    uint64_t seed;
} tp_args;

static void tp_init(void *p)
{
    tp_args *a = p;
    a->pop = 100;
    a->generations = 250;
    a->seed = 1;
}

static const char *tp_problem_at(size_t i)
{
    return i < nsga2_testproblem_count() ? nsga2_testproblem_at(i)->name : NULL;
}

static const pmopt_cli_option tp_table[] = {
    {.name = "NAME", .type = PMOPT_OPT_ENUM, .flags = PMOPT_OPT_REQUIRED | PMOPT_OPT_ANYCASE,
     .offset = offsetof(tp_args, name), .choice_at = tp_problem_at,
     .help = "the problem (in any case)"},
    {.name = "--out", .arg = "FRONT.csv", .type = PMOPT_OPT_PATH, .flags = PMOPT_OPT_REQUIRED,
     .offset = offsetof(tp_args, out),
     .help = "the front: header f1,f2[,f3], %.17g, rows sorted by f1"},
    {.name = "--pop", .arg = "N", .type = PMOPT_OPT_SIZE,
     .flags = PMOPT_OPT_EVEN | PMOPT_OPT_DEFAULT, .offset = offsetof(tp_args, pop), .min = 4,
     .max = (uint64_t)1 << 24, .help = "the population size"},
    {.name = "--generations", .arg = "G", .type = PMOPT_OPT_SIZE, .flags = PMOPT_OPT_DEFAULT,
     .offset = offsetof(tp_args, generations), .max = (uint64_t)1 << 30,
     .help = "generations after the initial population"},
    {.name = "--seed", .arg = "S", .type = PMOPT_OPT_INT, .flags = PMOPT_OPT_DEFAULT,
     .offset = offsetof(tp_args, seed), .max = SIZE_MAX,
     .help = "the random seed: the same seed gives the same front for any T"},
    {.name = "--threads", .arg = "T", .type = PMOPT_OPT_SIZE, .offset = offsetof(tp_args, threads),
     .min = 1, .max = 1024, .default_text = "all cores", .help = "evaluation threads"},
    {.name = "--checkpoint", .arg = "FILE", .type = PMOPT_OPT_PATH,
     .offset = offsetof(tp_args, checkpoint),
     .help = "rewrite FILE atomically after every generation"},
    {.name = "--resume", .arg = "FILE", .type = PMOPT_OPT_PATH, .offset = offsetof(tp_args, resume),
     .help = "continue the run saved in FILE (the same NAME and --pop); keeps checkpointing to "
             "FILE unless --checkpoint says else"},
    {.name = "--init", .arg = "X.csv", .type = PMOPT_OPT_PATH, .offset = offsetof(tp_args, init),
     .help = "warm start: rows of n_var values (an optional header line), at most N rows, "
             "within the bounds; the rest is random"},
};

/* The rules between the options that the table cannot state. */
static int tp_check(const tp_args *a)
{
    if (a->init != NULL && a->resume != NULL) {
        return pmopt_cli_usage_error(TP_CMD, "--init and --resume exclude each other");
    }
    if ((a->checkpoint != NULL && strcmp(a->checkpoint, a->out) == 0) ||
        (a->resume != NULL && strcmp(a->resume, a->out) == 0)) {
        return pmopt_cli_usage_error(TP_CMD, "--out must differ from the checkpoint file");
    }
    return PMOPT_EXIT_OK;
}

static int tp_run(void *p)
{
    const tp_args *a = p;
    int rc = tp_check(a);
    if (rc != PMOPT_EXIT_OK) {
        return rc;
    }
    const nsga2_testproblem *tp = nsga2_testproblem_find(a->name);
    testproblem_request rq = {tp,      a->out, a->checkpoint,   a->resume,  a->init,
                              a->pop, a->generations, a->threads, a->seed};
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
           tp->n_var, tp->n_obj, tp->n_con, res.pop, (unsigned long long)a->seed, res.threads);
    printf("generations=%zu%s evaluations=%zu failed=%zu wall_s=%.3f\n", res.generation,
           res.stopped ? " (interrupted)" : "", res.evaluations, res.failed, res.wall_s);
    if (res.have_hv) {
        printf("front=%zu hypervolume=%.6f (ref %.1f; true front %.6f) out=%s\n", res.front_size,
               res.hv, TESTPROBLEM_HV_REF, res.hv_true, a->out);
    } else {
        printf("front=%zu hypervolume=n/a (%s) out=%s\n", res.front_size, res.hv_note, a->out);
    }
    return res.stopped ? PMOPT_EXIT_FAIL : PMOPT_EXIT_OK;
}

const pmopt_cli_command pmopt_cmd_testproblem = {
    .name = TP_CMD,
    .summary = "run NSGA-II on a standard test problem (ZDT, DTLZ, ...)",
    PMOPT_CLI_TABLE(tp_table),
    .description = "Runs NSGA-II (SBX eta_c 20, pc 0.9, polynomial mutation eta_m 20, pm 1/n_var) "
                   "on a standard test problem and writes the final non-dominated front.",
    .output = "Prints evaluations, front size and hypervolume (reference 1.1 in every "
              "objective). Ctrl-C stops after the current generation and writes the front so far "
              "(exit 1).",
    .exit_status = "0 ok, 1 interrupted or run failed, 2 bad input (nothing written).",
    .args_size = sizeof(tp_args),
    .init = tp_init,
    .run = tp_run,
};
