/*
 * cmd_dp.c -- 'pmopt dp CONFIG --out DIR [options]': the option table of
 * campaign_dp (campaign/workflows/benchmark.h: the DP optimum, its replays, the grid
 * convergence study and the files of DIR), run by the driver 'dp' and
 * 'ecms' share (baseline_cli.h).
 */
#include "baseline_cli.h"
#include "cli_common.h"
#include "cli_util.h"
#include "cmds.h"

typedef struct dp_args {
    benchmark_dp_request rq;
    pmopt_cli_list sets;
    const char *format;
} dp_args;

static void dp_init(void *p)
{
    dp_args *a = p;
    benchmark_inputs_init(&a->rq.in);
    dp_options_default(&a->rq.opt);
}

static const pmopt_cli_option dp_table[] = {
    BL_CLI_COMMON_OPTIONS(dp_args, rq.in, sets),
    {.name = "--grid-bat", .arg = "N", .type = PMOPT_OPT_SIZE, .flags = PMOPT_OPT_DEFAULT,
     .offset = offsetof(dp_args, rq.opt.n_soc_bat), .min = DP_GRID_MIN, .max = DP_GRID_MAX,
     .help = "grid points over the battery's SoC window (memory capped at "
             PMOPT_CLI_STR(DP_MEMORY_CAP_MB_DEFAULT) " MiB)"},
    {.name = "--grid-sc", .arg = "M", .type = PMOPT_OPT_SIZE, .flags = PMOPT_OPT_DEFAULT,
     .offset = offsetof(dp_args, rq.opt.n_soc_sc), .min = DP_GRID_MIN, .max = DP_GRID_MAX,
     .help = "grid points over the supercap's SoC window"},
    {.name = "--stage-s", .arg = "S", .type = PMOPT_OPT_DOUBLE, .flags = PMOPT_OPT_DEFAULT,
     .offset = offsetof(dp_args, rq.opt.stage_s), .lo = 1e-6, .hi = 1e6,
     .help = "stage length [s], a multiple of [sim] ts_s dividing the cycle"},
    {.name = "--threads", .arg = "T", .type = PMOPT_OPT_SIZE, .flags = PMOPT_OPT_DEFAULT,
     .offset = offsetof(dp_args, rq.opt.threads), .max = DP_THREADS_MAX,
     .help = "OpenMP threads, 0 = all (the results do not depend on it)"},
    BL_CLI_CONTROLS_OPTIONS(dp_args, rq.opt.controls),
    PMOPT_CLI_FORMAT_OPTION(dp_args, format),
};

static int dp_run(void *p)
{
    dp_args *a = p;
    return bl_cli_run(&a->rq, NULL, &a->sets, a->format);
}

const pmopt_cli_command pmopt_cmd_dp = {
    .name = "dp",
    .summary = "dynamic-programming optimum of plant and cycle (the benchmark)",
    PMOPT_CLI_TABLE(dp_table),
    .description = "Dynamic-programming optimum over (SoC_b, SoC_sc) on the known cycle: the "
                   "yardstick for a power-management design.",
    .output = "Prints key=value lines: set (each override), h2_g, fuel_kJ (h2 x 120 MJ/kg), "
              "j_fc_kJ, de_store_kJ, e_total_kJ (j_fc - de_store) of the optimum on the DP's "
              "model; fast_* and dyn_* the same for its policy replayed on the fast and the "
              "dynamic plant; grid, controls, stages, conv_* (grid convergence), wall_s, "
              "memory_MB, out. Writes DIR/dp.txt, policy.csv, cost_to_go.csv, convergence.csv, "
              "trace.csv and dp.png/.svg.",
    .exit_status = "0 ok, 1 the problem is infeasible (the message gives the first infeasible "
                   "time) or a run failed, 2 bad input.",
    .args_size = sizeof(dp_args),
    .init = dp_init,
    .run = dp_run,
};
