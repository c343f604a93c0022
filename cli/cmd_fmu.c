/*
 * cmd_fmu.c -- 'pmopt fmu PARAMS.ini --out NAME.fmu [--fmi 2|3] [--real
 * double|float]': the controller parameter file (or a multi-set file) as a
 * co-simulation FMU; 'pmopt fmu CONFIG --plant [--params FILE] --out
 * NAME.fmu': the closed loop of the configuration as one
 * (campaign/workflows/fmu.h does the work).  Prints key=value lines.  Bad
 * input: one line on stderr, exit status 2, no file written; a build or a
 * write that fails: exit 1.
 */
#include <stdbool.h>
#include <stdio.h>
#include <string.h>

#include "cli_common.h"
#include "cli_options.h"
#include "cli_util.h"
#include "cmds.h"
#include "fmu.h"

#define FMU_CMD "fmu"

typedef struct fmu_args {
    const char *input;  /* PARAMS.ini, or CONFIG with --plant */
    const char *out_path;
    const char *fmi;    /* "2" or "3" */
    const char *real;   /* "double" or "float" */
    bool plant;
    const char *params; /* --plant: the controller's set */
    pmopt_cli_list sets;
} fmu_args;

static const char *const fmu_versions[] = {"2", "3", NULL};
static const char *const fmu_reals[] = {"double", "float", NULL};

static const pmopt_cli_option fmu_table[] = {
    {.name = "PARAMS.ini", .type = PMOPT_OPT_PATH, .flags = PMOPT_OPT_REQUIRED,
     .offset = offsetof(fmu_args, input),
     .help = "the controller parameter file ('pmopt pick' or by hand), a multi-set file "
             "('pmopt patterns'), or with --plant the configuration CONFIG"},
    {.name = "--out", .arg = "NAME.fmu", .type = PMOPT_OPT_PATH, .flags = PMOPT_OPT_REQUIRED,
     .offset = offsetof(fmu_args, out_path),
     .help = "the FMU to write (atomically: a temporary file, then a rename); NAME is its model "
             "identifier"},
    {.name = "--fmi", .type = PMOPT_OPT_ENUM, .offset = offsetof(fmu_args, fmi),
     .choices = fmu_versions, .default_text = "2", .help = "FMI 2.0 or 3.0"},
    {.name = "--real", .type = PMOPT_OPT_ENUM, .offset = offsetof(fmu_args, real),
     .choices = fmu_reals, .default_text = "double",
     .help = "float: the float build of the controller (-DPM_REAL_FLOAT)"},
    {.name = "--plant", .type = PMOPT_OPT_FLAG, .offset = offsetof(fmu_args, plant),
     .help = "the closed loop of CONFIG instead (the double build only)"},
    {.name = "--params", .arg = "FILE.ini", .type = PMOPT_OPT_PATH,
     .offset = offsetof(fmu_args, params),
     .default_text = "the built-in non-optimal set",
     .help = "with --plant: the controller's parameter file"},
    PMOPT_CLI_SET_OPTION(fmu_args, sets),
};

static int fmu_run(void *p)
{
    const fmu_args *a = p;
    if (!a->plant && (a->params != NULL || a->sets.n > 0)) {
        return pmopt_cli_usage_error(FMU_CMD, "--params and --set are for --plant (expected "
                                              "PARAMS.ini alone for the controller FMU)");
    }
    if (strcmp(a->out_path, a->input) == 0 ||
        (a->params != NULL && strcmp(a->out_path, a->params) == 0)) {
        return pmopt_cli_usage_error(FMU_CMD, "--out '%s' would overwrite an input file",
                                     a->out_path);
    }
    fmu_request rq = {
        .config_path = a->plant ? a->input : NULL,
        .params_path = a->plant ? a->params : a->input,
        .out_path = a->out_path,
        .fmi_version = a->fmi != NULL && strcmp(a->fmi, "3") == 0 ? 3u : 2u,
        .real_bits = a->real != NULL && strcmp(a->real, "float") == 0 ? 32u : 64u,
        .sets = a->sets.v,
        .n_sets = a->sets.n,
    };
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

const pmopt_cli_command pmopt_cmd_fmu = {
    .name = FMU_CMD,
    .summary = "the controller as a co-simulation FMU (FMI 2.0 / 3.0)",
    PMOPT_CLI_TABLE(fmu_table),
    .description =
        "Writes the controller parameter file PARAMS.ini as a co-simulation Functional Mock-up "
        "Unit: the firmware core of controller/ compiled with the header 'pmopt codegen' writes "
        "for the set, behind the FMI interface. Inputs i_board_A, soc_bat, soc_sc; outputs "
        "i_fc_A, i_bat_A, i_sc_A, mode, status, bat_saturated; every LUT value and SoC "
        "boundary a tunable parameter (unit, min, max); a fixed communication step, the set's "
        "ts_s.\n\n"
        "PARAMS.ini may also be a multi-set file ('pmopt patterns'): the N sets (parameters "
        "setK.*) and the drive-pattern recognizer, with the speed v_mps as an input and the set "
        "in use, active_set, as an output.\n\n"
        "With --plant, the closed loop of CONFIG instead: vehicle speed v_mps and road grade "
        "grade_frac in; the backward vehicle, the controller and the fast plant inside; "
        "soc_bat, soc_sc, fuel_kJ, h2_g, j_fc_kJ, de_store_kJ and the sources' currents out.\n\n"
        "The compiler is $CC (a name in PATH or a path), else cc from PATH; none is bad input. "
        "An existing NAME.fmu is replaced only when pmopt wrote it.",
    .output = "Prints key=value lines: out, kind, model_identifier, fmi, real, token, compiler, "
              "params_checksum.",
    .exit_status = "0 written, 1 the build or a write failed, 2 bad input (nothing written).",
    .args_size = sizeof(fmu_args),
    .run = fmu_run,
};
