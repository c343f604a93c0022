/*
 * cmd_dp.c -- 'pmopt dp CONFIG --out DIR [options]': argv into a
 * benchmark_dp_request, campaign_dp (campaign/workflows/benchmark.h: the DP optimum,
 * its replays, the grid convergence study and the files of DIR), the
 * report's key=value lines on stdout, the status as the exit code.
 */
#include <stdio.h>
#include <stdlib.h>

#include "baseline_cli.h"
#include "benchmark.h"
#include "cli_util.h"
#include "cmds.h"

static void dp_usage(FILE *out)
{
    fprintf(out,
            "usage: pmopt dp CONFIG --out DIR [--grid-bat N] [--grid-sc M] [--stage-s S]\n"
            "                [--objective fuel|h2|j_fc] [--threads T] [--controls-fc K]\n"
            "                [--controls-bat L] [--soc-bat-init X] [--soc-sc-init Y]\n"
            "                [--de-store-kJ E] [--cycle FILE.csv] [--set SECTION.KEY=VALUE]...\n\n"
            "Dynamic-programming optimum over (SoC_b, SoC_sc) on the known cycle: the\n"
            "yardstick for a power-management design.\n"
            "--grid-bat, --grid-sc  grid points over the battery and supercap SoC windows\n"
            "               (default 161, 193; %d .. %d; memory capped at %d MiB)\n"
            "--stage-s      stage length, a multiple of [sim] ts_s dividing the cycle (default 3)\n"
            "--objective    fuel or h2 (hydrogen, LHV) or j_fc (fuel-cell energy); default\n"
            "               [objective] f1\n"
            "--threads      OpenMP threads (default 0: all); results do not depend on it\n"
            "--controls-fc, --controls-bat  fuel-cell and battery levels (default 11, 33;\n"
            "               the battery count odd)\n"
            "--soc-bat-init, --soc-sc-init  initial SoCs (default: the non-optimal set's)\n"
            "--de-store-kJ  stored-energy change to end with (default 0: charge-sustaining)\n"
            "--set          override one key of CONFIG (repeatable), checked as the file is\n\n"
            "Prints key=value lines: set (each override), h2_g, fuel_kJ (h2 x 120 MJ/kg),\n"
            "j_fc_kJ, de_store_kJ, e_total_kJ (j_fc - de_store) of the optimum on the DP's\n"
            "model; fast_* and dyn_* the same for its policy replayed on the fast and the\n"
            "dynamic plant; grid, controls, stages, conv_* (grid convergence), wall_s,\n"
            "memory_MB.\n"
            "Writes DIR/dp.txt, policy.csv, cost_to_go.csv, convergence.csv, trace.csv and\n"
            "dp.png/.svg.\n"
            "Exit status: 0 ok, 1 the problem is infeasible (the message gives the first\n"
            "infeasible time) or a run failed, 2 bad input.\n",
            DP_GRID_MIN, DP_GRID_MAX, DP_MEMORY_CAP_MB_DEFAULT);
}

/* Parses the DP's own options into 'o'; -1 after a printed error, 1 when
 * consumed, 0 when not one of them. */
static int dp_option(int argc, char **argv, int *i, dp_options *o)
{
    const char *value = NULL;
    pmo_err err;
    pmo_status st;
    if (pmopt_cli_option(argc, argv, i, "--grid-bat", &value)) {
        st = pmopt_cli_parse_size("--grid-bat", value, DP_GRID_MIN, DP_GRID_MAX, &o->n_soc_bat,
                                  &err);
    } else if (pmopt_cli_option(argc, argv, i, "--grid-sc", &value)) {
        st = pmopt_cli_parse_size("--grid-sc", value, DP_GRID_MIN, DP_GRID_MAX, &o->n_soc_sc,
                                  &err);
    } else if (pmopt_cli_option(argc, argv, i, "--stage-s", &value)) {
        st = pmopt_cli_parse_double("--stage-s", value, 1e-6, 1e6, &o->stage_s, &err);
    } else if (pmopt_cli_option(argc, argv, i, "--threads", &value)) {
        st = pmopt_cli_parse_size("--threads", value, 0, DP_THREADS_MAX, &o->threads, &err);
    } else if (!bl_cli_controls_option(argc, argv, i, &o->controls, &st, &err)) {
        return 0;
    }
    if (st != PMO_OK) {
        pmopt_cli_input_error(&err);
        return -1;
    }
    return 1;
}

int pmopt_cmd_dp(int argc, char **argv)
{
    if (pmopt_cli_wants_help(argc, argv)) {
        dp_usage(stdout);
        return PMOPT_EXIT_OK;
    }
    benchmark_dp_request rq;
    benchmark_inputs_init(&rq.in);
    pmopt_cli_sets sets = {{NULL}, 0};
    dp_options_default(&rq.opt);
    for (int i = 1; i < argc; ++i) {
        int r = dp_option(argc, argv, &i, &rq.opt);
        if (r == 0) {
            r = bl_cli_common_option("dp", argc, argv, &i, &sets, &rq.in);
        }
        if (r < 0) {
            return PMOPT_EXIT_INPUT;
        }
        if (r == 0) {
            return pmopt_cli_usage_error("dp", "unknown option '%s'", argv[i]);
        }
    }
    int rc = bl_cli_check_required("dp", &rq.in);
    if (rc != PMOPT_EXIT_OK) {
        return rc;
    }
    benchmark_dp_outcome *out = malloc(sizeof *out);
    if (out == NULL) {
        fprintf(stderr, "pmopt dp: out of memory\n");
        return PMOPT_EXIT_FAIL;
    }
    pmo_err err;
    pmo_err_clear(&err);
    pmo_status st = campaign_dp(&rq, out, &err);
    rc = st != PMO_OK ? pmopt_cli_fail("dp", st, &err)
                      : bl_cli_print_outcome(out->report, out->plot_made, out->plot_note,
                                             rq.in.out_dir);
    free(out);
    return rc;
}
