/*
 * cmd_optimize.c -- 'pmopt optimize CONFIG --out RUN ...': argv, signals,
 * progress and the key=value summary around campaign_optimize
 * (campaign/workflows/optimize.h, which documents the run directory).
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "cli_campaign.h"
#include "cli_util.h"
#include "cmds.h"
#include "optimize.h"

/* Set by the signal handler, read by the campaign between generations: the
 * one piece of process state of the campaign commands (cli/ only). */
static volatile sig_atomic_t cli_stop_signal = 0;
/* The handlers before pmopt_cli_signals_install (process state, cli/ only). */
static struct sigaction cli_old_int, cli_old_term;

static void cli_on_signal(int sig)
{
    if (cli_stop_signal != 0) {
        signal(sig, SIG_DFL);
        raise(sig);
        return;
    }
    cli_stop_signal = sig;
}

void pmopt_cli_signals_install(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = cli_on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &cli_old_int);
    sigaction(SIGTERM, &sa, &cli_old_term);
}

void pmopt_cli_signals_restore(void)
{
    sigaction(SIGINT, &cli_old_int, NULL);
    sigaction(SIGTERM, &cli_old_term, NULL);
}

const volatile sig_atomic_t *pmopt_cli_stop_flag(void)
{
    return &cli_stop_signal;
}

static void optimize_usage(FILE *out)
{
    fprintf(out,
            "usage: pmopt optimize CONFIG --out RUN [--pop N] [--generations G] [--seed S]\n"
            "                      [--threads T] [--resume] [--verify-front] [--cycle FILE.csv]\n"
            "                      [--seed-params FILE.ini]... [--set SECTION.KEY=VALUE]...\n"
            "                      [--benchmarks] [--quiet]\n\n"
            "NSGA-II over the controller's mode rows, boundaries and initial SoCs, each\n"
            "individual a closed-loop run of the fast fidelity on the cycle of CONFIG.\n"
            "Objectives ([objective]): f1 = the fuel's energy [kJ] (or H2 [g], J_FC [kJ]);\n"
            "formulation penalty: f2 = alpha|dSoC_b| + beta|dSoC_sc|; formulation sustaining:\n"
            "abs(dE_store) <= sustain_tol_kJ a constraint, f2 = fc_degradation, bat_wear or\n"
            "i_bat_rms.  Every front row is also given at zero stored-energy change.\n"
            "Budget and bounds: [optimize] and [optimize.bounds] of CONFIG; options override.\n\n"
            "  --out RUN        run directory (new, or with --resume an interrupted one)\n"
            "  --resume         continue RUN from its checkpoint (same config; a run killed\n"
            "                   before its first checkpoint starts again)\n"
            "  --verify-front   re-simulate every front row with the dynamic fidelity\n"
            "                   (default: the two extremes and the knee)\n"
            "  --threads T      evaluation threads (default: [optimize] threads, 0 = all cores)\n"
            "  --seed-params F  a parameter set for the initial population (repeatable; the\n"
            "                   non-optimal set is one unless [optimize] seed_nonoptimal = false)\n"
            "  --set S.K=V      override one key of CONFIG (repeatable; recorded in the manifest,\n"
            "                   a resume needs the same)\n"
            "  --benchmarks     after the search, the DP optimum and ECMS of the same plant and\n"
            "                   cycle (charge-sustaining, [sim]'s initial SoCs) in the report\n"
            "                   (about 15 s more)\n"
            "  --quiet          no progress output\n\n"
            "Writes RUN/manifest.ini, config.ini, seeds.csv, checkpoint, front.csv,\n"
            "convergence.csv, report.md and PNG plots; prints key=value lines at the end.  Ctrl-C stops after the current\n"
            "generation (resume with --resume).\n"
            "Exit status: 0 done, 1 interrupted or failed, 2 bad input.\n");
}

static void print_progress(const optimize_progress *p, void *user)
{
    const optimize_view *v = user;
    if (v->quiet) {
        return;
    }
    double done = p->generations > 0 ? (double)p->generation / (double)p->generations : 1.0;
    double eta_s = done > 0.0 ? p->elapsed_s * (1.0 - done) / done : NAN;
    if (v->tty) {
        char bar[31];
        size_t filled = (size_t)(done * 30.0 + 0.5);
        for (size_t i = 0; i < 30; ++i) {
            bar[i] = i < filled ? '#' : '.';
        }
        bar[30] = '\0';
        fprintf(stderr, "\r[%s] gen %zu/%zu  %.0f eval/s  ETA %4.0f s  HV %.6g  front %zu ", bar,
                p->generation, p->generations, p->evals_per_s, isnan(eta_s) ? 0.0 : eta_s, p->hv,
                p->front_size);
        if (p->generation >= p->generations) {
            fputc('\n', stderr);
        }
    } else {
        fprintf(stderr,
                "generation %zu/%zu evaluations %zu eval/s %.0f feasible %zu front %zu "
                "hypervolume %.9g\n",
                p->generation, p->generations, p->evaluations, p->evals_per_s, p->feasible,
                p->front_size, p->hv);
    }
    fflush(stderr);
}

static void print_note(const char *text, void *user)
{
    const optimize_view *v = user;
    if (!v->quiet) {
        fprintf(stderr, "%s\n", text);
    }
}

static void print_warning(const char *text, void *user)
{
    const optimize_view *v = user;
    fprintf(stderr, "pmopt %s: %s\n", v->cmd, text);
}

/* The evaluator pmopt-mpi's main sets before it runs a command (NULL: the
 * threads of this process): process state of the program, cli/ only. */
static const optimize_evaluator *cli_evaluator = NULL;

void pmopt_cli_set_evaluator(const optimize_evaluator *evaluator)
{
    cli_evaluator = evaluator;
}

void pmopt_cli_optimize_hooks(optimize_view *view, const volatile sig_atomic_t *stop,
                              optimize_hooks *hooks)
{
    *hooks = (optimize_hooks){print_progress, print_note, print_warning, stop, view,
                              cli_evaluator};
}

void pmopt_cli_print_optimize_summary(const optimize_request *rq, const optimize_summary *sum)
{
    printf("run=%s\nstatus=%s\ngeneration=%zu\nevaluations=%zu\nfailures=%zu\nfront_size=%zu\n",
           rq->out_dir, sum->complete ? "complete" : "interrupted", sum->generation,
           sum->evaluations, sum->failures, sum->front_size);
    printf("hypervolume=%.9g\nwall_s=%.2f\nevals_per_s=%.1f\n", sum->hv, sum->wall_s,
           sum->wall_s > 0 ? (double)sum->evaluations / sum->wall_s : 0.0);
    if (sum->front_size > 0) {
        printf("best_%s=%.6f\nbest_%s=%.6g\n", sum->f1_name, sum->best_f1, sum->f2_name,
               sum->best_f2);
    }
    printf("nonopt_f1_sustain=%.6f\nnonopt_f1_sustain_each=%.6f\nsustain_tol_kJ=%.6g\n",
           sum->nonopt_f1_sustain, sum->nonopt_f1_sustain_each, sum->sustain_tol_kJ);
    if (sum->sustain_row != SIZE_MAX) {
        printf("sustain_row=%zu\nsustain_f1=%.6f\nsustain_de_store_kJ=%.6f\n"
               "sustain_de_bat_kJ=%.6f\nsustain_de_sc_kJ=%.6f\nsustain_f1_sustain=%.6f\n"
               "sustain_f1_sustain_each=%.6f\n",
               sum->sustain_row, sum->sustain_f1, sum->sustain_de_store_kJ,
               sum->sustain_de_bat_kJ, sum->sustain_de_sc_kJ, sum->sustain_f1_sustain,
               sum->sustain_f1_sustain_each);
        printf("sustain_fuel_kJ=%.6f\nsustain_h2_g=%.6f\nsustain_j_fc_kJ=%.6f\n"
               "sustain_e_total_kJ=%.6f\n",
               sum->sustain_fuel_kJ, sum->sustain_h2_g, sum->sustain_j_fc_kJ,
               sum->sustain_e_total_kJ);
    } else {
        printf("sustain_row=none\n");
    }
    if (!isnan(sum->dp_f1) || !isnan(sum->ecms_f1)) {
        printf("dp_f1=%.6f\ndp_fast_f1=%.6f\necms_f1=%.6f\n", sum->dp_f1, sum->dp_fast_f1,
               sum->ecms_f1);
    }
    printf("front=%s\nmanifest=%s\nreport=%s\n", sum->front_path, sum->manifest_path,
           sum->report_path);
}

static int optimize_main(const optimize_request *rq, bool quiet, optimize_summary *sum)
{
    optimize_view view = {quiet, isatty(STDERR_FILENO) != 0, "optimize"};
    optimize_hooks hooks;
    pmopt_cli_optimize_hooks(&view, pmopt_cli_stop_flag(), &hooks);
    pmopt_cli_signals_install();
    pmo_err err;
    pmo_err_clear(&err);
    pmo_status st = campaign_optimize(rq, &hooks, sum, &err);
    pmopt_cli_signals_restore();
    if (st != PMO_OK) {
        return pmopt_cli_fail("optimize", st, &err);
    }
    pmopt_cli_print_optimize_summary(rq, sum);
    if (!sum->complete) {
        fprintf(stderr, "pmopt optimize: stopped at generation %zu of %zu; continue with "
                        "'pmopt optimize %s --out %s --resume'\n",
                sum->generation, sum->generations, sum->config_path, rq->out_dir);
        return PMOPT_EXIT_FAIL;
    }
    return PMOPT_EXIT_OK;
}

int pmopt_cli_budget_options(const char *cmd, const char *pop_s, const char *gen_s,
                             const char *seed_s, const char *threads_s, optimize_request *rq)
{
    pmo_err err;
    if ((pop_s != NULL &&
         pmopt_cli_parse_size("--pop", pop_s, 4, 100000, &rq->pop, &err) != PMO_OK) ||
        (gen_s != NULL &&
         pmopt_cli_parse_size("--generations", gen_s, 0, 1000000, &rq->generations, &err) !=
             PMO_OK) ||
        (seed_s != NULL &&
         pmopt_cli_parse_size("--seed", seed_s, 0, (size_t)1e15, &rq->seed, &err) != PMO_OK) ||
        (threads_s != NULL &&
         pmopt_cli_parse_size("--threads", threads_s, 0, 1024, &rq->threads, &err) != PMO_OK)) {
        return pmopt_cli_usage_error(cmd, "%s", err.msg);
    }
    rq->has_pop = pop_s != NULL;
    rq->has_generations = gen_s != NULL;
    rq->has_seed = seed_s != NULL;
    rq->has_threads = threads_s != NULL;
    if (rq->has_pop && rq->pop % 2 != 0) {
        return pmopt_cli_usage_error(cmd, "--pop %zu (expected an even number >= 4)", rq->pop);
    }
    return PMOPT_EXIT_OK;
}

int pmopt_cmd_optimize(int argc, char **argv)
{
    if (pmopt_cli_wants_help(argc, argv)) {
        optimize_usage(stdout);
        return PMOPT_EXIT_OK;
    }
    const char *pop_s = NULL, *gen_s = NULL, *seed_s = NULL, *threads_s = NULL;
    bool quiet = false;
    optimize_request rq;
    memset(&rq, 0, sizeof rq);
    pmopt_cli_sets sets = {{NULL}, 0};
    pmopt_cli_sets seeds = {{NULL}, 0};
    for (int i = 1; i < argc; ++i) {
        const char *v = NULL;
        bool bad = false;
        if (pmopt_cli_set_option(argc, argv, &i, "optimize", &sets, &bad)) {
            if (bad) {
                return PMOPT_EXIT_INPUT;
            }
            continue;
        }
        if (pmopt_cli_option(argc, argv, &i, "--seed-params", &v)) {
            if (v != NULL && seeds.n >= PMOPT_CLI_MAX_SETS) {
                return pmopt_cli_usage_error("optimize", "more than %d --seed-params",
                                             PMOPT_CLI_MAX_SETS);
            }
            if (v != NULL) {
                seeds.v[seeds.n++] = v;
            }
        } else if (pmopt_cli_option(argc, argv, &i, "--out", &v)) {
            rq.out_dir = v;
        } else if (pmopt_cli_option(argc, argv, &i, "--cycle", &v)) {
            rq.cycle_path = v;
        } else if (pmopt_cli_option(argc, argv, &i, "--pop", &v)) {
            pop_s = v;
        } else if (pmopt_cli_option(argc, argv, &i, "--generations", &v)) {
            gen_s = v;
        } else if (pmopt_cli_option(argc, argv, &i, "--seed", &v)) {
            seed_s = v;
        } else if (pmopt_cli_option(argc, argv, &i, "--threads", &v)) {
            threads_s = v;
        } else if (strcmp(argv[i], "--resume") == 0) {
            rq.resume = true;
            continue;
        } else if (strcmp(argv[i], "--verify-front") == 0) {
            rq.verify_front = true;
            continue;
        } else if (strcmp(argv[i], "--benchmarks") == 0) {
            rq.benchmarks = true;
            continue;
        } else if (strcmp(argv[i], "--quiet") == 0) {
            quiet = true;
            continue;
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            return pmopt_cli_usage_error("optimize", "unknown option '%s'", argv[i]);
        } else if (rq.config_path == NULL) {
            rq.config_path = argv[i];
            continue;
        } else {
            return pmopt_cli_usage_error("optimize", "unexpected argument '%s'", argv[i]);
        }
        if (v == NULL) {
            return pmopt_cli_usage_error("optimize", "%s needs a value", argv[i]);
        }
    }
    if (rq.config_path == NULL) {
        return pmopt_cli_usage_error("optimize", "missing CONFIG");
    }
    if (rq.out_dir == NULL) {
        return pmopt_cli_usage_error("optimize", "missing --out RUN");
    }
    rq.sets = sets.v;
    rq.n_sets = sets.n;
    rq.seed_params = seeds.v;
    rq.n_seed_params = seeds.n;
    int rc = pmopt_cli_budget_options("optimize", pop_s, gen_s, seed_s, threads_s, &rq);
    if (rc != PMOPT_EXIT_OK) {
        return rc;
    }
    optimize_summary sum;
    return optimize_main(&rq, quiet, &sum);
}
