/*
 * cmd_sweep.c -- 'pmopt sweep CONFIG --sc-parallel LIST [--n-fc LIST] --out
 * DIR ...': argv, signals and printing around campaign_sweep
 * (campaign/workflows/sweep.h documents the study and its files).
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli_campaign.h"
#include "cli_util.h"
#include "cmds.h"
#include "study_util.h"
#include "sweep.h"

static void sweep_usage(FILE *out)
{
    fprintf(out,
            "usage: pmopt sweep CONFIG --sc-parallel K1,K2,... [--n-fc N1,N2,...] --out DIR\n"
            "                   [--pick RULE] [--pop N] [--generations G] [--seed S]\n"
            "                   [--threads T] [--cycle FILE.csv] [--set SECTION.KEY=VALUE]...\n"
            "                   [--benchmarks] [--quiet]\n\n"
            "Supercap sizing study (paper section 7, figs 21, 23, 25): one campaign per size\n"
            "into DIR/sc_K[_fc_N]/ with the same seed and budget, one after another (each\n"
            "with all threads), the --pick rule per size, and the built-in non-optimal set\n"
            "with its charge balance (SAE J1711 style) at every size.\n\n"
            "  --sc-parallel LIST  supercap strings in parallel, e.g. 1,2,4,8 (1..%d, distinct)\n"
            "  --n-fc LIST         fuel-cell modules (the FC converter's rating scales with it)\n"
            "  --out DIR           new sweep directory\n"
            "  --pick RULE         default sustaining (the least-fuel row with |dE_store| within\n"
            "                      the run's sustain_tol_kJ); knee, weights=..., sustaining=TOL,\n"
            "                      ... as 'pmopt pick --by'\n"
            "  --set S.K=V         override one key of CONFIG (repeatable; checked as the file\n"
            "                      is, applied to every size, recorded in each manifest; not\n"
            "                      supercap.sc_parallel, nor fuelcell.n_fc with --n-fc)\n"
            "  --benchmarks        the DP optimum and ECMS at every size (as optimize\n"
            "                      --benchmarks): what each size allows at best\n\n"
            "Writes DIR/sweep.csv (per size the picked set's and the non-optimal set's fuel_kJ,\n"
            "h2_g, j_fc_kJ, de_store_kJ, e_total_kJ = J_FC - dE_store, fuel_sustain_kJ,\n"
            "e_terminal_kJ (fig 25), losses split into resistive and self-discharge, SoC\n"
            "statistics, the non-optimal set's J1711 intercept; see README), sweep_nonopt.csv,\n"
            "sweep_charge_balance.csv, trace_<size>.csv, convergence/soc_fc/energy plots (PNG\n"
            "and SVG) and report.md.\n"
            "Exit status: 0 done, 1 a campaign failed or was interrupted, 2 bad input.\n",
            OVERRIDES_MAX_UNITS);
}

typedef struct sweep_view {
    bool quiet;
    optimize_view campaign;
} sweep_view;

static void on_size(const char *name, const char *overrides, const char *dir, void *user)
{
    const sweep_view *v = user;
    if (!v->quiet) {
        fprintf(stderr, "sweep: %s (%s) into %s\n", name, overrides, dir);
    }
}

static void on_campaign(const optimize_request *rq, const optimize_summary *sum, void *user)
{
    (void)user;
    pmopt_cli_print_optimize_summary(rq, sum);
    fflush(stdout);
}

int pmopt_cmd_sweep(int argc, char **argv)
{
    if (pmopt_cli_wants_help(argc, argv)) {
        sweep_usage(stdout);
        return PMOPT_EXIT_OK;
    }
    sweep_request rq;
    memset(&rq, 0, sizeof rq);
    /* the honest default: a charge-sustaining set, not a point that spends
     * stored energy */
    const char *sc_s = NULL, *fc_s = NULL, *pick_s = "sustaining";
    const char *pop_s = NULL, *gen_s = NULL, *seed_s = NULL, *threads_s = NULL;
    bool quiet = false;
    pmopt_cli_sets sets = {{NULL}, 0};
    for (int i = 1; i < argc; ++i) {
        const char *v = NULL;
        bool bad = false;
        if (pmopt_cli_set_option(argc, argv, &i, "sweep", &sets, &bad)) {
            if (bad) {
                return PMOPT_EXIT_INPUT;
            }
            continue;
        }
        if (pmopt_cli_option(argc, argv, &i, "--out", &v)) {
            rq.out_dir = v;
        } else if (pmopt_cli_option(argc, argv, &i, "--sc-parallel", &v)) {
            sc_s = v;
        } else if (pmopt_cli_option(argc, argv, &i, "--n-fc", &v)) {
            fc_s = v;
        } else if (pmopt_cli_option(argc, argv, &i, "--pick", &v)) {
            pick_s = v;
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
        } else if (strcmp(argv[i], "--quiet") == 0) {
            quiet = true;
            continue;
        } else if (strcmp(argv[i], "--benchmarks") == 0) {
            rq.benchmarks = true;
            continue;
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            return pmopt_cli_usage_error("sweep", "unknown option '%s'", argv[i]);
        } else if (rq.config_path == NULL) {
            rq.config_path = argv[i];
            continue;
        } else {
            return pmopt_cli_usage_error("sweep", "unexpected argument '%s'", argv[i]);
        }
        if (v == NULL) {
            return pmopt_cli_usage_error("sweep", "%s needs a value", argv[i]);
        }
    }
    if (rq.config_path == NULL) {
        return pmopt_cli_usage_error("sweep", "missing CONFIG");
    }
    if (sc_s == NULL) {
        return pmopt_cli_usage_error("sweep", "missing --sc-parallel LIST");
    }
    if (rq.out_dir == NULL) {
        return pmopt_cli_usage_error("sweep", "missing --out DIR");
    }
    if (strlen(rq.out_dir) > SWEEP_PATH_LEN - 100) {
        return pmopt_cli_usage_error("sweep", "--out DIR is longer than %d characters",
                                     SWEEP_PATH_LEN - 100);
    }
    pmo_err err;
    pmo_err_clear(&err);
    if (sweep_parse_list("--sc-parallel", sc_s, rq.sc, &rq.n_sc, &err) != PMO_OK ||
        (fc_s != NULL && sweep_parse_list("--n-fc", fc_s, rq.fc, &rq.n_fc, &err) != PMO_OK) ||
        pmopt_pick_parse(pick_s, &rq.pick, &err) != PMO_OK) {
        return pmopt_cli_usage_error("sweep", "%s", err.msg);
    }
    rq.fc_given = fc_s != NULL;
    /* the budget options as pmopt optimize checks them, before any campaign */
    optimize_request budget;
    memset(&budget, 0, sizeof budget);
    int rc = pmopt_cli_budget_options("sweep", pop_s, gen_s, seed_s, threads_s, &budget);
    if (rc != PMOPT_EXIT_OK) {
        return rc;
    }
    rq.has_pop = budget.has_pop;
    rq.pop = budget.pop;
    rq.has_generations = budget.has_generations;
    rq.generations = budget.generations;
    rq.has_seed = budget.has_seed;
    rq.seed = budget.seed;
    rq.has_threads = budget.has_threads;
    rq.threads = budget.threads;
    pmopt_config *cfg = malloc(sizeof *cfg);
    if (cfg == NULL) {
        fprintf(stderr, "pmopt sweep: out of memory\n");
        return PMOPT_EXIT_FAIL;
    }
    pmo_status st = pmopt_config_load_set(rq.config_path, sets.v, sets.n, cfg, &err);
    if (st != PMO_OK) {
        free(cfg);
        return pmopt_cli_fail("sweep", st, &err);
    }
    rq.config = cfg;

    sweep_view view = {quiet, {quiet, isatty(STDERR_FILENO) != 0, "sweep"}};
    sweep_hooks hooks;
    memset(&hooks, 0, sizeof hooks);
    pmopt_cli_optimize_hooks(&view.campaign, pmopt_cli_stop_flag(), &hooks.campaign);
    hooks.on_size = on_size;
    hooks.on_campaign = on_campaign;
    hooks.user = &view;
    pmopt_cli_signals_install();
    sweep_summary sum;
    st = campaign_sweep(&rq, &hooks, &sum, &err);
    pmopt_cli_signals_restore();
    free(cfg);
    if (st != PMO_OK) {
        return pmopt_cli_fail("sweep", st, &err);
    }
    if (!sum.complete) {
        fprintf(stderr, "pmopt sweep: the campaign of %s was interrupted; sweep stopped\n",
                sum.stopped_size);
        return PMOPT_EXIT_FAIL;
    }
    printf("sweep=%s\nsizes=%zu\npicked=%zu\nsweep_csv=%s/sweep.csv\nreport=%s/report.md\n"
           "plots=%s\n",
           rq.out_dir, sum.n_sizes, sum.picked, rq.out_dir, rq.out_dir,
           sum.plots_made ? "made" : "skipped");
    return PMOPT_EXIT_OK;
}
