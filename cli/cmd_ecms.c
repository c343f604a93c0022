/*
 * cmd_ecms.c -- 'pmopt ecms CONFIG --out DIR [options]': argv into a
 * benchmark_ecms_request, campaign_ecms (campaign/workflows/benchmark.h: the factor
 * shot until the fast plant's run ends at the target, the same controller on
 * the dynamic plant, the files of DIR), the report's key=value lines on
 * stdout, the status as the exit code.
 */
#include <stdio.h>
#include <stdlib.h>

#include "baseline_cli.h"
#include "benchmark.h"
#include "cli_util.h"
#include "cmds.h"
#include "units.h"

static void ecms_usage(FILE *out)
{
    fprintf(out,
            "usage: pmopt ecms CONFIG --out DIR [--objective fuel|h2|j_fc] [--decision-s S]\n"
            "                  [--gain K] [--tol-kJ T] [--controls-fc K] [--controls-bat L]\n"
            "                  [--soc-bat-init X] [--soc-sc-init Y] [--de-store-kJ E]\n"
            "                  [--cycle FILE.csv] [--set SECTION.KEY=VALUE]...\n\n"
            "Equivalent-consumption minimisation (causal): every decision period the fuel-cell\n"
            "and battery levels that minimise fuel + s x (stored energy drawn), the supercap\n"
            "taking the rest; s = s0 (1 + K y^3), y the stored-energy shortfall against a\n"
            "ramp to the target; s0 is shot until the run ends at the target.\n"
            "--decision-s   decision period, a multiple of [sim] ts_s (default 0.1)\n"
            "--gain         stored-energy feedback gain of the factor, 0 .. 100 (default 0.1)\n"
            "--tol-kJ       accepted |de_store - target| (default 2)\n"
            "--controls-fc, --controls-bat  levels (default 11, 33; the battery count odd)\n"
            "--objective, --soc-bat-init, --soc-sc-init, --de-store-kJ, --set: as for\n"
            "               'pmopt dp'\n\n"
            "Prints key=value lines: set (each override), s (the factor s0), iterations,\n"
            "converged, h2_g, fuel_kJ, j_fc_kJ, de_store_kJ, e_total_kJ of the fast plant's\n"
            "run; dyn_* the same controller on the dynamic plant; grid (none), controls,\n"
            "wall_s, memory_MB.\n"
            "Writes DIR/ecms.txt, trace.csv and ecms.png/.svg.\n"
            "Exit status: 0 ok, 1 the factor did not reach the target within the tolerance or\n"
            "a run failed, 2 bad input.\n");
}

static int ecms_option(int argc, char **argv, int *i, ecms_options *o)
{
    const char *value = NULL;
    pmo_err err;
    pmo_status st;
    double tol_kJ;
    if (pmopt_cli_option(argc, argv, i, "--decision-s", &value)) {
        st = pmopt_cli_parse_double("--decision-s", value, 1e-6, 1e6, &o->decision_s, &err);
    } else if (pmopt_cli_option(argc, argv, i, "--gain", &value)) {
        st = pmopt_cli_parse_double("--gain", value, 0.0, 100.0, &o->feedback_gain, &err);
    } else if (pmopt_cli_option(argc, argv, i, "--tol-kJ", &value)) {
        st = pmopt_cli_parse_double("--tol-kJ", value, 1e-6, 1e6, &tol_kJ, &err);
        o->de_store_tol_J = tol_kJ * PMO_J_PER_KJ;
    } else if (!bl_cli_controls_option(argc, argv, i, &o->controls, &st, &err)) {
        return 0;
    }
    if (st != PMO_OK) {
        pmopt_cli_input_error(&err);
        return -1;
    }
    return 1;
}

int pmopt_cmd_ecms(int argc, char **argv)
{
    if (pmopt_cli_wants_help(argc, argv)) {
        ecms_usage(stdout);
        return PMOPT_EXIT_OK;
    }
    benchmark_ecms_request rq;
    benchmark_inputs_init(&rq.in);
    pmopt_cli_sets sets = {{NULL}, 0};
    ecms_options_default(&rq.opt);
    for (int i = 1; i < argc; ++i) {
        int r = ecms_option(argc, argv, &i, &rq.opt);
        if (r == 0) {
            r = bl_cli_common_option("ecms", argc, argv, &i, &sets, &rq.in);
        }
        if (r < 0) {
            return PMOPT_EXIT_INPUT;
        }
        if (r == 0) {
            return pmopt_cli_usage_error("ecms", "unknown option '%s'", argv[i]);
        }
    }
    int rc = bl_cli_check_required("ecms", &rq.in);
    if (rc != PMOPT_EXIT_OK) {
        return rc;
    }
    benchmark_ecms_outcome *out = malloc(sizeof *out);
    if (out == NULL) {
        fprintf(stderr, "pmopt ecms: out of memory\n");
        return PMOPT_EXIT_FAIL;
    }
    pmo_err err;
    pmo_err_clear(&err);
    pmo_status st = campaign_ecms(&rq, out, &err);
    rc = st != PMO_OK ? pmopt_cli_fail("ecms", st, &err)
                      : bl_cli_print_outcome(out->report, out->plot_made, out->plot_note,
                                             rq.in.out_dir);
    free(out);
    return rc;
}
