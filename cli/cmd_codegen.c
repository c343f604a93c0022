/*
 * cmd_codegen.c -- 'pmopt codegen PARAMS.ini --out NAME.h [--symbol PREFIX]
 * [--real double|float] [--a2l FILE.a2l --elf FIRMWARE.elf]': reads a
 * controller parameter file, or a multi-set file, and writes it as a C99
 * header and/or an A2L description (campaign/workflows/codegen_run.h does
 * the work).  Bad input: one line on stderr, exit status 2, no file
 * written; a write that fails: exit 1.
 */
#include <stdio.h>
#include <string.h>

#include "cli_options.h"
#include "cli_util.h"
#include "cmds.h"
#include "codegen.h"
#include "codegen_run.h"

#define CODEGEN_CMD "codegen"

typedef struct codegen_args {
    const char *params_path, *out_path, *symbol, *a2l_path, *elf_path;
    const char *real; /* NULL: not given (the header is double, the A2L follows the ELF) */
} codegen_args;

static const char *const codegen_reals[] = {"double", "float", NULL};

static const pmopt_cli_option codegen_table[] = {
    {.name = "PARAMS.ini", .type = PMOPT_OPT_PATH, .flags = PMOPT_OPT_REQUIRED,
     .offset = offsetof(codegen_args, params_path),
     .help = "the controller parameter file ('pmopt pick' or by hand) or a multi-set file "
             "('pmopt patterns')"},
    {.name = "--out", .arg = "NAME.h", .type = PMOPT_OPT_PATH,
     .offset = offsetof(codegen_args, out_path),
     .help = "the header to write (atomically: a temporary file, then a rename); required "
             "unless --a2l is given"},
    {.name = "--symbol", .arg = "PREFIX", .type = PMOPT_OPT_STRING,
     .offset = offsetof(codegen_args, symbol),
     .default_text = "NAME, or FILE of --a2l, without directory and extension, other characters "
                     "replaced by '_'",
     .help = "the C identifier prefix"},
    {.name = "--real", .type = PMOPT_OPT_ENUM, .offset = offsetof(codegen_args, real),
     .choices = codegen_reals, .default_text = "double",
     .help = "float: the header of the float build (the controller compiled with "
             "-DPM_REAL_FLOAT), binary32 values"},
    {.name = "--a2l", .arg = "FILE.a2l", .type = PMOPT_OPT_PATH,
     .offset = offsetof(codegen_args, a2l_path),
     .help = "the A2L file to write (atomically); needs --elf"},
    {.name = "--elf", .arg = "FIRMWARE.elf", .type = PMOPT_OPT_PATH,
     .offset = offsetof(codegen_args, elf_path),
     .help = "the image whose symbol table gives PREFIX_params' address; its size gives the "
             "build unless --real says it"},
};

/* The rules between the options that the table cannot state. */
static int codegen_check(const codegen_args *a)
{
    if (a->out_path == NULL && a->a2l_path == NULL) {
        return pmopt_cli_usage_error(CODEGEN_CMD, "--out NAME.h is required (or --a2l FILE.a2l "
                                                  "with --elf FIRMWARE.elf)");
    }
    if (a->a2l_path != NULL && a->elf_path == NULL) {
        return pmopt_cli_usage_error(CODEGEN_CMD, "--a2l needs --elf FIRMWARE.elf (expected the "
                                                  "image built with the header)");
    }
    if (a->elf_path != NULL && a->a2l_path == NULL) {
        return pmopt_cli_usage_error(CODEGEN_CMD, "--elf is only read for --a2l FILE.a2l");
    }
    const char *outs[3] = {a->out_path, a->a2l_path, a->elf_path};
    for (int i = 0; i < 3; ++i) {
        for (int j = i + 1; j < 3; ++j) {
            if (outs[i] != NULL && outs[j] != NULL && strcmp(outs[i], outs[j]) == 0) {
                return pmopt_cli_usage_error(CODEGEN_CMD, "'%s' given for two of --out, --a2l, "
                                                          "--elf (expected different files)",
                                             outs[i]);
            }
        }
    }
    for (int i = 0; i < 2; ++i) {
        if (outs[i] != NULL && strcmp(outs[i], a->params_path) == 0) {
            return pmopt_cli_usage_error(CODEGEN_CMD, "--%s '%s' would overwrite the parameter "
                                                      "file",
                                         i == 0 ? "out" : "a2l", a->params_path);
        }
    }
    if (a->symbol != NULL && !cg_symbol_valid(a->symbol)) {
        return pmopt_cli_usage_error(CODEGEN_CMD,
                                     "--symbol '%s' is not a usable C identifier prefix (a letter, "
                                     "then at most %d letters, digits or '_'; not 'pm')",
                                     a->symbol, CG_SYMBOL_MAX - 1);
    }
    return PMOPT_EXIT_OK;
}

static int codegen_run(void *p)
{
    const codegen_args *a = p;
    int rc = codegen_check(a);
    if (rc != PMOPT_EXIT_OK) {
        return rc;
    }
    unsigned real_bits = a->real == NULL ? 0u : strcmp(a->real, "float") == 0 ? 32u : 64u;
    codegen_request rq = {.params_path = a->params_path,
                          .out_path = a->out_path,
                          .a2l_path = a->a2l_path,
                          .elf_path = a->elf_path,
                          .symbol = a->symbol,
                          .real_bits = real_bits};
    pmo_err err;
    pmo_err_clear(&err);
    pmo_status st = campaign_codegen(&rq, &err);
    return st == PMO_OK ? PMOPT_EXIT_OK : pmopt_cli_fail(CODEGEN_CMD, st, &err);
}

const pmopt_cli_command pmopt_cmd_codegen = {
    .name = CODEGEN_CMD,
    .summary = "write a parameter file as a C header for the controller",
    PMOPT_CLI_TABLE(codegen_table),
    .description =
        "Writes the controller parameter file PARAMS.ini as a C99 header for controller/pm.h: "
        "'static const pm_params PREFIX_params', size macros, a layout check, PREFIX_CHECKSUM "
        "(FNV-1a 64 over the values' bit patterns) and the provenance. Values are exact hex "
        "floats (%a).\n\n"
        "With --a2l, also (or only) an ASAM MCD-2 MC 1.71 description of PREFIX_params for a "
        "calibration tool, at the address the symbol has in FIRMWARE.elf (a 32-bit "
        "little-endian ARM image built with the header; its data must equal PARAMS.ini's "
        "values).\n\n"
        "PARAMS.ini may also be a multi-set file ('pmopt patterns'): then the header holds its N "
        "sets and the recognizer of controller/pm_multi.h (PREFIX_multi).",
    .exit_status = "0 written, 1 a write failed, 2 bad input (nothing written).",
    .args_size = sizeof(codegen_args),
    .run = codegen_run,
};
