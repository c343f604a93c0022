/*
 * cmd_fmu.c -- 'pmopt fmu PARAMS.ini --out NAME.fmu [--fmi 2|3] [--real
 * double|float]': the controller parameter file as a co-simulation FMU;
 * 'pmopt fmu CONFIG --plant [--params FILE] --out NAME.fmu': the closed
 * loop of the configuration as one (campaign/workflows/fmu.h does the
 * work).  Prints key=value lines.  Bad
 * input: one line on stderr, exit status 2, no file written; a build or a
 * write that fails: exit 1.
 */
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli_util.h"
#include "cmds.h"
#include "fmu.h"

#define FMU_CMD "fmu"

static void fmu_usage(FILE *out)
{
    fprintf(out,
            "usage: pmopt fmu PARAMS.ini --out NAME.fmu [--fmi 2|3] [--real double|float]\n"
            "       pmopt fmu CONFIG --plant [--params FILE.ini] --out NAME.fmu [--fmi 2|3]\n"
            "                 [--set SECTION.KEY=VALUE]...\n\n"
            "Writes the controller parameter file PARAMS.ini (from 'pmopt pick' or by hand) as\n"
            "a co-simulation Functional Mock-up Unit: the firmware core of controller/ compiled\n"
            "with the header 'pmopt codegen' writes for the set, behind the FMI interface.\n"
            "Inputs i_board_A, soc_bat, soc_sc; outputs i_fc_A, i_bat_A, i_sc_A, mode, status,\n"
            "bat_saturated; every LUT value and SoC boundary a tunable parameter (unit, min,\n"
            "max); a fixed communication step, the set's ts_s.\n"
            "PARAMS.ini may also be a multi-set file ('pmopt patterns'): the N sets (parameters\n"
            "setK.*) and the drive-pattern recognizer, with the speed v_mps as an input and the\n"
            "set in use, active_set, as an output.\n"
            "With --plant, the closed loop of CONFIG instead: vehicle speed v_mps and road grade\n"
            "grade_frac in; the backward vehicle, the controller (the set of --params, default\n"
            "the built-in non-optimal one) and the fast plant inside; soc_bat, soc_sc, fuel_kJ,\n"
            "h2_g, j_fc_kJ, de_store_kJ and the sources' currents out.\n\n"
            "  --out NAME.fmu     the FMU to write (atomically); NAME is its model identifier\n"
            "  --fmi 2|3          FMI 2.0 (default) or 3.0\n"
            "  --real float       the float build (-DPM_REAL_FLOAT); default double\n"
            "  --plant            the closed loop of CONFIG (double build only)\n"
            "  --params FILE.ini  with --plant: the controller's set\n"
            "  --set S.K=V        with --plant: override one key of CONFIG (repeatable)\n\n"
            "The compiler is $CC (a name in PATH or a path), else cc from PATH; none: exit 2.\n"
            "An existing NAME.fmu is replaced only when pmopt wrote it.\n"
            "Exit status: 0 written, 1 the build or a write failed, 2 bad input (nothing "
            "written).\n");
}

int pmopt_cmd_fmu(int argc, char **argv)
{
    if (pmopt_cli_wants_help(argc, argv)) {
        fmu_usage(stdout);
        return PMOPT_EXIT_OK;
    }
    fmu_request rq = {.params_path = NULL, .out_path = NULL, .fmi_version = 2u, .real_bits = 64u};
    const char *input = NULL;
    const char *params = NULL;
    bool plant = false;
    pmopt_cli_sets sets = {{NULL}, 0};
    for (int i = 1; i < argc; ++i) {
        const char *v = NULL;
        bool bad = false;
        if (pmopt_cli_set_option(argc, argv, &i, FMU_CMD, &sets, &bad)) {
            if (bad) {
                return PMOPT_EXIT_INPUT;
            }
        } else if (strcmp(argv[i], "--plant") == 0) {
            plant = true;
        } else if (pmopt_cli_option(argc, argv, &i, "--params", &v)) {
            if (v == NULL || v[0] == '\0') {
                return pmopt_cli_usage_error(FMU_CMD, "--params needs a FILE.ini");
            }
            params = v;
        } else if (pmopt_cli_option(argc, argv, &i, "--out", &v)) {
            if (v == NULL || v[0] == '\0') {
                return pmopt_cli_usage_error(FMU_CMD, "--out needs a NAME.fmu");
            }
            rq.out_path = v;
        } else if (pmopt_cli_option(argc, argv, &i, "--fmi", &v)) {
            if (v != NULL && strcmp(v, "2") == 0) {
                rq.fmi_version = 2u;
            } else if (v != NULL && strcmp(v, "3") == 0) {
                rq.fmi_version = 3u;
            } else {
                return pmopt_cli_usage_error(FMU_CMD, "--fmi '%s' (expected 2 or 3)",
                                             v != NULL ? v : "");
            }
        } else if (pmopt_cli_option(argc, argv, &i, "--real", &v)) {
            if (v != NULL && strcmp(v, "double") == 0) {
                rq.real_bits = 64u;
            } else if (v != NULL && strcmp(v, "float") == 0) {
                rq.real_bits = 32u;
            } else {
                return pmopt_cli_usage_error(FMU_CMD, "--real '%s' (expected double or float)",
                                             v != NULL ? v : "");
            }
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            return pmopt_cli_usage_error(FMU_CMD, "unknown option '%s'", argv[i]);
        } else if (input == NULL) {
            input = argv[i];
        } else {
            return pmopt_cli_usage_error(FMU_CMD, "more than one input file ('%s')", argv[i]);
        }
    }
    if (input == NULL) {
        return pmopt_cli_usage_error(FMU_CMD, plant ? "no CONFIG given" : "no parameter file given");
    }
    if (!plant && (params != NULL || sets.n > 0)) {
        return pmopt_cli_usage_error(FMU_CMD, "--params and --set are for --plant (expected "
                                              "PARAMS.ini alone for the controller FMU)");
    }
    rq.config_path = plant ? input : NULL;
    rq.params_path = plant ? params : input;
    rq.sets = sets.v;
    rq.n_sets = sets.n;
    if (rq.out_path == NULL) {
        return pmopt_cli_usage_error(FMU_CMD, "--out NAME.fmu is required");
    }
    if (strcmp(rq.out_path, input) == 0 || (params != NULL && strcmp(rq.out_path, params) == 0)) {
        return pmopt_cli_usage_error(FMU_CMD, "--out '%s' would overwrite an input file",
                                     rq.out_path);
    }
    fmu_result res;
    pmo_err err;
    pmo_err_clear(&err);
    pmo_status st = campaign_fmu(&rq, &res, &err);
    if (st != PMO_OK) {
        return pmopt_cli_fail(FMU_CMD, st, &err);
    }
    printf("out=%s\nkind=%s\nmodel_identifier=%s\nfmi=%u.0\nreal=%s\ntoken=%s\ncompiler=%s\n"
           "params_checksum=0x%016llx\n",
           rq.out_path, res.kind, res.model_identifier, rq.fmi_version,
           rq.real_bits == 32u ? "float" : "double", res.token, res.compiler,
           res.params_checksum);
    return PMOPT_EXIT_OK;
}
