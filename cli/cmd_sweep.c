/*
 * cmd_sweep.c -- 'pmopt sweep CONFIG --sc-parallel LIST [--n-fc LIST] --out
 * DIR ...': the option table, signals and printing around campaign_sweep
 * (campaign/workflows/sweep.h documents the study and its files).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli_campaign.h"
#include "cli_common.h"
#include "cli_util.h"
#include "cmds.h"
#include "study_util.h"
#include "sweep.h"

typedef struct sweep_args {
    sweep_request rq;
    const char *sc, *fc, *pick; /* the lists and the rule, parsed by campaign/ */
    pmopt_cli_list sets;
    bool quiet;
} sweep_args;

static void sweep_init(void *p)
{
    sweep_args *a = p;
    /* the honest default: a charge-sustaining set, not a point that spends
     * stored energy */
    a->pick = "sustaining";
}

static const pmopt_cli_option sweep_table[] = {
    PMOPT_CLI_CONFIG_ARG(sweep_args, rq.config_path),
    {.name = "--sc-parallel", .arg = "LIST", .type = PMOPT_OPT_STRING,
     .flags = PMOPT_OPT_REQUIRED, .offset = offsetof(sweep_args, sc),
     .help = "supercap strings in parallel, e.g. 1,2,4,8 (at most " PMOPT_CLI_STR(SWEEP_MAX_LIST)
             " distinct values in 1 .. " PMOPT_CLI_STR(OVERRIDES_MAX_UNITS) ")"},
    {.name = "--n-fc", .arg = "LIST", .type = PMOPT_OPT_STRING, .offset = offsetof(sweep_args, fc),
     .help = "fuel-cell modules, a list as --sc-parallel's (the fuel-cell converter's rating "
             "scales with it)"},
    {.name = "--out", .arg = "DIR", .type = PMOPT_OPT_PATH, .flags = PMOPT_OPT_REQUIRED,
     .offset = offsetof(sweep_args, rq.out_dir), .help = "the sweep directory, new"},
    {.name = "--pick", .arg = "RULE", .type = PMOPT_OPT_STRING, .flags = PMOPT_OPT_DEFAULT,
     .offset = offsetof(sweep_args, pick),
     .help = "the set chosen per size, as 'pmopt pick --by' (sustaining: the least-fuel row with "
             "|dE_store| within the run's sustain_tol_kJ; knee, weights=..., sustaining=TOL)"},
    PMOPT_CLI_BUDGET_OPTIONS(sweep_args, rq),
    PMOPT_CLI_CYCLE_OPTION(sweep_args, rq.cycle_path),
    {.name = "--set", .arg = "SECTION.KEY=VALUE", .type = PMOPT_OPT_STRING,
     .flags = PMOPT_OPT_REPEAT, .offset = offsetof(sweep_args, sets), .max = PMOPT_MAX_SETS,
     .help = "overrides one key of CONFIG, checked as the file is, applied to every size and "
             "recorded in each manifest (not supercap.sc_parallel, nor fuelcell.n_fc with "
             "--n-fc)"},
    {.name = "--benchmarks", .type = PMOPT_OPT_FLAG, .offset = offsetof(sweep_args, rq.benchmarks),
     .help = "the DP optimum and ECMS at every size (as optimize --benchmarks): what each size "
             "allows at best"},
    {.name = "--quiet", .type = PMOPT_OPT_FLAG, .offset = offsetof(sweep_args, quiet),
     .help = "no progress output"},
};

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

/* The sizes and the rule (campaign/'s parsers) and the configuration. */
static int sweep_prepare(sweep_args *a, pmopt_config *cfg)
{
    sweep_request *rq = &a->rq;
    if (strlen(rq->out_dir) > SWEEP_PATH_LEN - 100) {
        return pmopt_cli_usage_error("sweep", "--out DIR is longer than %d characters",
                                     SWEEP_PATH_LEN - 100);
    }
    pmo_err err;
    pmo_err_clear(&err);
    if (sweep_parse_list("--sc-parallel", a->sc, rq->sc, &rq->n_sc, &err) != PMO_OK ||
        (a->fc != NULL && sweep_parse_list("--n-fc", a->fc, rq->fc, &rq->n_fc, &err) != PMO_OK) ||
        pmopt_pick_parse(a->pick, &rq->pick, &err) != PMO_OK) {
        return pmopt_cli_usage_error("sweep", "%s", err.msg);
    }
    rq->fc_given = a->fc != NULL;
    pmo_status st = pmopt_config_load_set(rq->config_path, a->sets.v, a->sets.n, cfg, &err);
    if (st != PMO_OK) {
        return pmopt_cli_fail("sweep", st, &err);
    }
    rq->config = cfg;
    return PMOPT_EXIT_OK;
}

static int sweep_run(void *p)
{
    sweep_args *a = p;
    pmopt_config *cfg = malloc(sizeof *cfg);
    if (cfg == NULL) {
        fprintf(stderr, "pmopt sweep: out of memory\n");
        return PMOPT_EXIT_FAIL;
    }
    int rc = sweep_prepare(a, cfg);
    if (rc != PMOPT_EXIT_OK) {
        free(cfg);
        return rc;
    }
    sweep_view view = {a->quiet, {0}};
    pmopt_cli_optimize_view("sweep", a->quiet, &view.campaign);
    sweep_hooks hooks;
    memset(&hooks, 0, sizeof hooks);
    pmopt_cli_optimize_hooks(&view.campaign, &hooks.campaign);
    hooks.on_size = on_size;
    hooks.on_campaign = on_campaign;
    hooks.user = &view;
    sweep_summary sum;
    pmo_err err;
    pmo_err_clear(&err);
    pmopt_cli_signals_install();
    pmo_status st = campaign_sweep(&a->rq, &hooks, &sum, &err);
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
    const char *dir = a->rq.out_dir;
    printf("sweep=%s\nsizes=%zu\npicked=%zu\nsweep_csv=%s/sweep.csv\nreport=%s/report.md\n"
           "plots=%s\n",
           dir, sum.n_sizes, sum.picked, dir, dir, sum.plots_made ? "made" : "skipped");
    return PMOPT_EXIT_OK;
}

const pmopt_cli_command pmopt_cmd_sweep = {
    .name = "sweep",
    .summary = "supercap/fuel-cell sizing study: one campaign per size (figs 21, 23, 25)",
    PMOPT_CLI_TABLE(sweep_table),
    .description =
        "Supercap sizing study (paper section 7, figs 21, 23, 25): one campaign per size into "
        "DIR/sc_K[_fc_N]/ with the same seed and budget, one after another (each with all "
        "threads), the --pick rule per size, and the built-in non-optimal set with its charge "
        "balance (SAE J1711 style) at every size.",
    .output =
        "Writes DIR/sweep.csv (per size the picked set's and the non-optimal set's fuel_kJ, h2_g, "
        "j_fc_kJ, de_store_kJ, e_total_kJ = J_FC - dE_store, fuel_sustain_kJ, e_terminal_kJ (fig "
        "25), losses split into resistive and self-discharge, SoC statistics, the non-optimal "
        "set's J1711 intercept; see README), sweep_nonopt.csv, sweep_charge_balance.csv, "
        "trace_<size>.csv, convergence/soc_fc/energy plots (PNG and SVG) and report.md; prints "
        "every campaign's key=value summary, then sweep=, sizes=, picked=, sweep_csv=, report=, "
        "plots=.",
    .exit_status = "0 done, 1 a campaign failed or was interrupted, 2 bad input.",
    .args_size = sizeof(sweep_args),
    .init = sweep_init,
    .run = sweep_run,
};
