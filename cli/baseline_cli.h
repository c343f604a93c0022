/*
 * baseline_cli.h -- what 'pmopt dp' and 'pmopt ecms' share on the command
 * line: the entries of their option tables that fill a benchmark_inputs
 * (campaign/workflows/benchmark.h) and a bl_controls, and the one driver that runs
 * either optimiser and prints its outcome.  Only cli/ uses this; it prints.
 */
#ifndef PMOPT_BASELINE_CLI_H
#define PMOPT_BASELINE_CLI_H

#include <stddef.h>

#include "benchmark.h"
#include "cli_common.h"
#include "cli_options.h"

/* The objectives --objective accepts (bl_objective_parse's words). */
extern const char *const bl_cli_objectives[];

/* CONFIG, --out, --objective, --soc-bat-init, --soc-sc-init,
 * --de-store-kJ and --cycle into the benchmark_inputs at member path 'in'
 * of the arguments struct 'args_t', and --set into its pmopt_cli_list
 * 'sets' (bl_cli_run hands them to the inputs). */
#define BL_CLI_COMMON_OPTIONS(args_t, in, sets)                                                    \
    PMOPT_CLI_CONFIG_ARG(args_t, in.config_path),                                                 \
    {.name = "--out", .arg = "DIR", .type = PMOPT_OPT_PATH, .flags = PMOPT_OPT_REQUIRED,        \
     .offset = offsetof(args_t, in.out_dir), .help = "the output directory"},                     \
    {.name = "--objective", .type = PMOPT_OPT_ENUM,                               \
     .offset = offsetof(args_t, in.objective), .choices = bl_cli_objectives,                      \
     .default_text = "[objective] f1 of CONFIG",                                                \
     .help = "fuel or h2 (hydrogen, LHV: the same optimum) or j_fc (the fuel cell's electric "  \
             "energy)"},                                                                        \
    {.name = "--soc-bat-init", .arg = "X", .type = PMOPT_OPT_DOUBLE,                            \
     .offset = offsetof(args_t, in.soc_bat_init), .config_key = "sim.soc_bat_init_frac",          \
     .help = "the battery's initial SoC"},                                                      \
    {.name = "--soc-sc-init", .arg = "Y", .type = PMOPT_OPT_DOUBLE,                             \
     .offset = offsetof(args_t, in.soc_sc_init), .config_key = "sim.soc_sc_init_frac",            \
     .help = "the supercap's initial SoC"},                                                     \
    {.name = "--de-store-kJ", .arg = "E", .type = PMOPT_OPT_DOUBLE, .flags = PMOPT_OPT_DEFAULT, \
     .offset = offsetof(args_t, in.de_store_kJ), .lo = -1e7, .hi = 1e7,                           \
     .help = "the stored-energy change to end with [kJ] (0: charge-sustaining)"},               \
    PMOPT_CLI_CYCLE_OPTION(args_t, in.cycle_path),                                                \
    PMOPT_CLI_SET_OPTION(args_t, sets)

/* --controls-fc K and --controls-bat L into the bl_controls at member path
 * 'controls' of 'args_t' (the battery count odd, so that 0 A is a level). */
#define BL_CLI_CONTROLS_OPTIONS(args_t, controls)                                                  \
    {.name = "--controls-fc", .arg = "K", .type = PMOPT_OPT_SIZE, .flags = PMOPT_OPT_DEFAULT,   \
     .offset = offsetof(args_t, controls.n_i_fc), .min = 2, .max = BL_LEVELS_MAX,                 \
     .help = "fuel-cell current levels"},                                                       \
    {.name = "--controls-bat", .arg = "L", .type = PMOPT_OPT_SIZE,                              \
     .flags = PMOPT_OPT_DEFAULT | PMOPT_OPT_ODD, .offset = offsetof(args_t, controls.n_i_bat),    \
     .min = 3, .max = BL_LEVELS_MAX,                                                            \
     .help = "battery current levels (0 A is one of them)"}

/* Runs the DP ('dp' not NULL) or ECMS ('ecms'), with the --set overrides
 * 'sets' and the --format 'format' (NULL: csv) put into its inputs, and prints the outcome: the plot's note
 * (when it was not made) on stderr, the report's key=value lines and
 * "out=DIR" on stdout; a failure as one line.  Returns the exit status. */
int bl_cli_run(benchmark_dp_request *dp, benchmark_ecms_request *ecms,
               const pmopt_cli_list *sets, const char *format);

#endif /* PMOPT_BASELINE_CLI_H */
