/*
 * cmd_codegen.c -- 'pmopt codegen PARAMS.ini --out NAME.h [--symbol PREFIX]
 * [--real double|float] [--a2l FILE.a2l --elf FIRMWARE.elf]': reads a
 * controller parameter file, or a multi-set file, and writes it as a C99
 * header and/or an A2L description (campaign/workflows/codegen_run.h does
 * the work).  Bad input: one line on stderr, exit status 2, no file
 * written; a write that fails: exit 1.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli_util.h"
#include "cmds.h"
#include "codegen.h"
#include "codegen_run.h"

#define CODEGEN_CMD "codegen"

static void codegen_usage(FILE *out)
{
    fprintf(out,
            "usage: pmopt codegen PARAMS.ini --out NAME.h [--symbol PREFIX] [--real double|float]\n"
            "       pmopt codegen PARAMS.ini --a2l FILE.a2l --elf FIRMWARE.elf [--symbol PREFIX]\n"
            "                     [--real double|float] [--out NAME.h]\n\n"
            "Writes the controller parameter file PARAMS.ini (from 'pmopt pick' or by hand)\n"
            "as a C99 header for controller/pm.h: 'static const pm_params PREFIX_params',\n"
            "size macros, a layout check, PREFIX_CHECKSUM (FNV-1a 64 over the values'\n"
            "bit patterns) and the provenance.  Values are exact hex floats (%%a).\n"
            "With --a2l, also (or only) an ASAM MCD-2 MC 1.71 description of PREFIX_params\n"
            "for a calibration tool, at the address the symbol has in FIRMWARE.elf (a\n"
            "32-bit little-endian ARM image built with the header; its data must equal\n"
            "PARAMS.ini's values).\n"
            "PARAMS.ini may also be a multi-set file ('pmopt patterns'): then the header holds\n"
            "its N sets and the recognizer of controller/pm_multi.h (PREFIX_multi).\n\n"
            "  --out NAME.h       header to write (atomically: temporary file + rename)\n"
            "  --symbol PREFIX    C identifier prefix (default: NAME, or FILE of --a2l, without\n"
            "                     directory and extension, other characters replaced by '_')\n"
            "  --real float       the header of the float build (controller compiled with\n"
            "                     -DPM_REAL_FLOAT): binary32 values; default double\n"
            "  --a2l FILE.a2l     A2L file to write (atomically); needs --elf\n"
            "  --elf FIRMWARE.elf the image whose symbol table gives PREFIX_params' address;\n"
            "                     its size gives the build unless --real says it\n\n"
            "Exit status: 0 written, 1 a write failed, 2 bad input (nothing written).\n");
}

int pmopt_cmd_codegen(int argc, char **argv)
{
    if (pmopt_cli_wants_help(argc, argv)) {
        codegen_usage(stdout);
        return PMOPT_EXIT_OK;
    }
    const char *params_path = NULL;
    const char *out_path = NULL;
    const char *symbol = NULL;
    const char *a2l_path = NULL;
    const char *elf_path = NULL;
    unsigned real_bits = 0u; /* 0: not given (the header is double, the A2L follows the ELF) */
    for (int i = 1; i < argc; ++i) {
        const char *v = NULL;
        if (pmopt_cli_option(argc, argv, &i, "--out", &v)) {
            if (v == NULL || v[0] == '\0') {
                return pmopt_cli_usage_error(CODEGEN_CMD, "--out needs a file name");
            }
            out_path = v;
        } else if (pmopt_cli_option(argc, argv, &i, "--symbol", &v)) {
            if (v == NULL) {
                return pmopt_cli_usage_error(CODEGEN_CMD, "--symbol needs a C identifier");
            }
            symbol = v;
        } else if (pmopt_cli_option(argc, argv, &i, "--real", &v)) {
            if (v != NULL && strcmp(v, "double") == 0) {
                real_bits = 64u;
            } else if (v != NULL && strcmp(v, "float") == 0) {
                real_bits = 32u;
            } else {
                return pmopt_cli_usage_error(CODEGEN_CMD, "--real '%s' (expected double or float)",
                                             v != NULL ? v : "");
            }
        } else if (pmopt_cli_option(argc, argv, &i, "--a2l", &v)) {
            if (v == NULL || v[0] == '\0') {
                return pmopt_cli_usage_error(CODEGEN_CMD, "--a2l needs a file name");
            }
            a2l_path = v;
        } else if (pmopt_cli_option(argc, argv, &i, "--elf", &v)) {
            if (v == NULL || v[0] == '\0') {
                return pmopt_cli_usage_error(CODEGEN_CMD, "--elf needs a file name");
            }
            elf_path = v;
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            return pmopt_cli_usage_error(CODEGEN_CMD, "unknown option '%s'", argv[i]);
        } else if (params_path == NULL) {
            params_path = argv[i];
        } else {
            return pmopt_cli_usage_error(CODEGEN_CMD, "more than one parameter file ('%s')",
                                         argv[i]);
        }
    }
    if (params_path == NULL) {
        return pmopt_cli_usage_error(CODEGEN_CMD, "no parameter file given");
    }
    if (out_path == NULL && a2l_path == NULL) {
        return pmopt_cli_usage_error(CODEGEN_CMD, "--out NAME.h is required (or --a2l FILE.a2l "
                                                  "with --elf FIRMWARE.elf)");
    }
    if (a2l_path != NULL && elf_path == NULL) {
        return pmopt_cli_usage_error(CODEGEN_CMD, "--a2l needs --elf FIRMWARE.elf (expected the "
                                                  "image built with the header)");
    }
    if (elf_path != NULL && a2l_path == NULL) {
        return pmopt_cli_usage_error(CODEGEN_CMD, "--elf is only read for --a2l FILE.a2l");
    }
    const char *outs[3] = {out_path, a2l_path, elf_path};
    for (int a = 0; a < 3; ++a) {
        for (int b = a + 1; b < 3; ++b) {
            if (outs[a] != NULL && outs[b] != NULL && strcmp(outs[a], outs[b]) == 0) {
                return pmopt_cli_usage_error(CODEGEN_CMD, "'%s' given for two of --out, --a2l, "
                                                          "--elf (expected different files)",
                                             outs[a]);
            }
        }
    }
    if ((out_path != NULL && strcmp(out_path, params_path) == 0) ||
        (a2l_path != NULL && strcmp(a2l_path, params_path) == 0)) {
        return pmopt_cli_usage_error(CODEGEN_CMD, "--%s '%s' would overwrite the parameter file",
                                     out_path != NULL && strcmp(out_path, params_path) == 0 ? "out"
                                                                                            : "a2l",
                                     params_path);
    }

    if (symbol != NULL && !cg_symbol_valid(symbol)) {
        return pmopt_cli_usage_error(CODEGEN_CMD,
                                     "--symbol '%s' is not a usable C identifier prefix (a letter, "
                                     "then at most %d letters, digits or '_'; not 'pm')",
                                     symbol, CG_SYMBOL_MAX - 1);
    }
    codegen_request rq = {.params_path = params_path,
                          .out_path = out_path,
                          .a2l_path = a2l_path,
                          .elf_path = elf_path,
                          .symbol = symbol,
                          .real_bits = real_bits};
    pmo_err err;
    pmo_err_clear(&err);
    pmo_status st = campaign_codegen(&rq, &err);
    return st == PMO_OK ? PMOPT_EXIT_OK : pmopt_cli_fail(CODEGEN_CMD, st, &err);
}
