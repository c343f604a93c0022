/*
 * cmd_optimize.c -- 'pmopt optimize CONFIG --out RUN ...': the option table
 * of campaign_optimize (campaign/workflows/optimize.h, which documents the run
 * directory), the campaign's signals, progress and key=value summary
 * (cli_campaign.h).
 */
#include <stdio.h>
#include <string.h>

#include "cli_campaign.h"
#include "cli_common.h"
#include "cli_util.h"
#include "cmds.h"
#include "optimize.h"

/* The seed sets one command line may name. */
#define OPTIMIZE_MAX_SEED_PARAMS 32

typedef struct optimize_args {
    optimize_request rq;
    pmopt_cli_list sets;  /* --set */
    pmopt_cli_list seeds; /* --seed-params */
    bool quiet;
    const char *format;
} optimize_args;

static const pmopt_cli_option optimize_table[] = {
    PMOPT_CLI_CONFIG_ARG(optimize_args, rq.config_path),
    {.name = "--out", .arg = "RUN", .type = PMOPT_OPT_PATH, .flags = PMOPT_OPT_REQUIRED,
     .offset = offsetof(optimize_args, rq.out_dir),
     .help = "the run directory: new, or with --resume an interrupted one"},
    PMOPT_CLI_BUDGET_OPTIONS(optimize_args, rq),
    {.name = "--resume", .type = PMOPT_OPT_FLAG, .offset = offsetof(optimize_args, rq.resume),
     .help = "continue RUN from its checkpoint (the same config, overrides and budget; a run "
             "killed before its first checkpoint starts again)"},
    {.name = "--verify-front", .type = PMOPT_OPT_FLAG,
     .offset = offsetof(optimize_args, rq.verify_front),
     .help = "re-simulate every front row with the dynamic fidelity (without it: the two "
             "extremes and the knee)"},
    PMOPT_CLI_CYCLE_OPTION(optimize_args, rq.cycle_path),
    {.name = "--seed-params", .arg = "FILE.ini", .type = PMOPT_OPT_PATH,
     .flags = PMOPT_OPT_REPEAT, .offset = offsetof(optimize_args, seeds),
     .max = OPTIMIZE_MAX_SEED_PARAMS,
     .help = "a controller parameter set for the initial population (the non-optimal set is one "
             "unless [optimize] seed_nonoptimal = false)"},
    PMOPT_CLI_SET_OPTION(optimize_args, sets),
    {.name = "--benchmarks", .type = PMOPT_OPT_FLAG,
     .offset = offsetof(optimize_args, rq.benchmarks),
     .help = "after the search, the DP optimum and ECMS of the same plant and cycle "
             "(charge-sustaining, from [sim]'s initial SoCs) in the report (about 15 s more)"},
    {.name = "--quiet", .type = PMOPT_OPT_FLAG, .offset = offsetof(optimize_args, quiet),
     .help = "no progress output"},
    PMOPT_CLI_FORMAT_OPTION(optimize_args, format),
};

static int optimize_run(void *p)
{
    optimize_args *a = p;
    a->rq.sets = a->sets.v;
    a->rq.n_sets = a->sets.n;
    a->rq.seed_params = a->seeds.v;
    a->rq.n_seed_params = a->seeds.n;
    a->rq.mat = PMOPT_CLI_WANTS_MAT(a->format);
    optimize_view view;
    optimize_hooks hooks;
    pmopt_cli_optimize_view("optimize", a->quiet, &view);
    pmopt_cli_optimize_hooks(&view, &hooks);
    optimize_summary sum;
    pmo_err err;
    pmo_err_clear(&err);
    pmopt_cli_signals_install();
    pmo_status st = campaign_optimize(&a->rq, &hooks, &sum, &err);
    pmopt_cli_signals_restore();
    if (st != PMO_OK) {
        return pmopt_cli_fail("optimize", st, &err);
    }
    pmopt_cli_print_optimize_summary(&a->rq, &sum);
    if (!sum.complete) {
        fprintf(stderr, "pmopt optimize: stopped at generation %zu of %zu; continue with "
                        "'pmopt optimize %s --out %s --resume'\n",
                sum.generation, sum.generations, sum.config_path, a->rq.out_dir);
        return PMOPT_EXIT_FAIL;
    }
    return PMOPT_EXIT_OK;
}

const pmopt_cli_command pmopt_cmd_optimize = {
    .name = "optimize",
    .summary = "NSGA-II campaign over the controller parameters",
    PMOPT_CLI_TABLE(optimize_table),
    .description =
        "NSGA-II over the controller's mode rows, boundaries and initial SoCs, each individual a "
        "closed-loop run of the fast fidelity on the cycle of CONFIG. Objectives ([objective]): "
        "f1 = the fuel's energy [kJ] (or H2 [g], J_FC [kJ]); formulation penalty: f2 = "
        "alpha|dSoC_b| + beta|dSoC_sc|; formulation sustaining: abs(dE_store) <= sustain_tol_kJ "
        "a constraint, f2 = fc_degradation, bat_wear or i_bat_rms. Every front row is also given "
        "at zero stored-energy change.\n\n"
        "Budget and bounds: [optimize] and [optimize.bounds] of CONFIG; the options override "
        "them. The --set overrides are recorded in the manifest, and a resume needs the same.",
    .output = "Writes RUN/manifest.ini, config.ini, seeds.csv, checkpoint, front.csv, "
              "convergence.csv, report.md and PNG plots; prints key=value lines at the end. "
              "Ctrl-C stops after the current generation (continue with --resume).",
    .exit_status = "0 done, 1 interrupted or failed, 2 bad input.",
    .args_size = sizeof(optimize_args),
    .run = optimize_run,
};
