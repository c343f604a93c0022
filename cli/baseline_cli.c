/*
 * baseline_cli.c -- the command line shared by 'pmopt dp' and 'pmopt ecms'
 * (baseline_cli.h).
 */
#include "baseline_cli.h"

#include <stdio.h>
#include <string.h>

#include "cli_util.h"
#include "cmds.h"

int bl_cli_common_option(const char *cmd, int argc, char **argv, int *i, pmopt_cli_sets *sets,
                         benchmark_inputs *in)
{
    const char *value = NULL;
    pmo_err err;
    bool bad = false;
    if (pmopt_cli_set_option(argc, argv, i, cmd, sets, &bad)) {
        in->sets = sets->v;
        in->n_sets = sets->n;
        return bad ? -1 : 1;
    }
    bool bad_format = false;
    if (pmopt_cli_format_option(argc, argv, i, cmd, &in->mat, &bad_format)) {
        return bad_format ? -1 : 1;
    }
    if (pmopt_cli_option(argc, argv, i, "--cycle", &value)) {
        if (value == NULL) {
            pmopt_cli_usage_error(cmd, "--cycle needs a FILE.csv");
            return -1;
        }
        in->cycle_path = value;
        return 1;
    }
    if (pmopt_cli_option(argc, argv, i, "--out", &value)) {
        if (value == NULL || value[0] == '\0') {
            pmopt_cli_usage_error(cmd, "--out needs a DIR");
            return -1;
        }
        in->out_dir = value;
        return 1;
    }
    if (pmopt_cli_option(argc, argv, i, "--objective", &value)) {
        bl_objective obj;
        if (value == NULL || !bl_objective_parse(value, &obj)) {
            fprintf(stderr, "--objective: '%s' (expected fuel, h2 or j_fc)\n",
                    value != NULL ? value : "");
            return -1;
        }
        in->objective = value;
        return 1;
    }
    static const struct {
        const char *name;
        size_t field; /* 0 soc_bat_init, 1 soc_sc_init, 2 de_store_kJ */
    } nums[] = {{"--soc-bat-init", 0}, {"--soc-sc-init", 1}, {"--de-store-kJ", 2}};
    for (size_t n = 0; n < sizeof nums / sizeof nums[0]; ++n) {
        if (pmopt_cli_option(argc, argv, i, nums[n].name, &value)) {
            double *dst = nums[n].field == 0   ? &in->soc_bat_init
                          : nums[n].field == 1 ? &in->soc_sc_init
                                               : &in->de_store_kJ;
            double lo = nums[n].field == 2 ? -1e7 : 0.0, hi = nums[n].field == 2 ? 1e7 : 1.0;
            if (pmopt_cli_parse_double(nums[n].name, value, lo, hi, dst, &err) != PMO_OK) {
                pmopt_cli_input_error(&err);
                return -1;
            }
            return 1;
        }
    }
    if (argv[*i][0] == '-' && argv[*i][1] != '\0') {
        return 0;
    }
    if (in->config_path == NULL) {
        in->config_path = argv[*i];
        return 1;
    }
    pmopt_cli_usage_error(cmd, "unexpected argument '%s'", argv[*i]);
    return -1;
}

bool bl_cli_controls_option(int argc, char **argv, int *i, bl_controls *c, pmo_status *st,
                            pmo_err *err)
{
    const char *value = NULL;
    if (pmopt_cli_option(argc, argv, i, "--controls-fc", &value)) {
        *st = pmopt_cli_parse_size("--controls-fc", value, 2, BL_LEVELS_MAX, &c->n_i_fc, err);
        return true;
    }
    if (!pmopt_cli_option(argc, argv, i, "--controls-bat", &value)) {
        return false;
    }
    *st = pmopt_cli_parse_size("--controls-bat", value, 3, BL_LEVELS_MAX, &c->n_i_bat, err);
    if (*st == PMO_OK && c->n_i_bat % 2 == 0) {
        *st = pmo_fail(err, PMO_ERR_ARG, "--controls-bat: %s is even (expected an odd count, "
                       "so that 0 A is a level)", value);
    }
    return true;
}

int bl_cli_check_required(const char *cmd, const benchmark_inputs *in)
{
    if (in->config_path == NULL) {
        return pmopt_cli_usage_error(cmd, "missing CONFIG");
    }
    if (in->out_dir == NULL) {
        return pmopt_cli_usage_error(cmd, "missing --out DIR");
    }
    return PMOPT_EXIT_OK;
}

int bl_cli_print_outcome(const char *report, bool plot_made, const char *plot_note,
                         const char *out_dir)
{
    if (!plot_made && plot_note[0] != '\0') {
        fprintf(stderr, "pmopt: %s\n", plot_note);
    }
    fputs(report, stdout);
    printf("out=%s\n", out_dir);
    return PMOPT_EXIT_OK;
}
