/*
 * baseline_cli.h -- the command line that 'pmopt dp' and 'pmopt ecms'
 * share: their common options into a benchmark_inputs (campaign/workflows/benchmark.h),
 * and what both print after a run.  Only cli/ uses this; it prints.
 *
 * Common options: --objective fuel|h2|j_fc (default: the config's [objective]
 * f1), --soc-bat-init X and --soc-sc-init Y (default: the config's [sim]
 * initial SoCs), --de-store-kJ E (the stored-energy change to end with;
 * default 0, charge-sustaining), --cycle FILE.csv, --out DIR, --set
 * SECTION.KEY=VALUE (repeatable), and CONFIG (the first positional argument).
 */
#ifndef PMOPT_BASELINE_CLI_H
#define PMOPT_BASELINE_CLI_H

#include <stdbool.h>

#include "benchmark.h"
#include "cli_util.h"

/* Consumes a common option at argv[*i] (or CONFIG); --set values go to
 * 'sets' (in->sets points there).  Returns 1 when consumed, 0 when argv[*i]
 * is not one of them, and -1 after printing a usage error (the command then
 * exits 2). */
int bl_cli_common_option(const char *cmd, int argc, char **argv, int *i, pmopt_cli_sets *sets,
                         benchmark_inputs *in);

/* Consumes --controls-fc K (2 .. BL_LEVELS_MAX) or --controls-bat L (odd,
 * 3 .. BL_LEVELS_MAX, so that 0 A is a level) at argv[*i] into 'c': returns
 * true when argv[*i] is one of them, with '*st' and 'err' the parse's
 * outcome (nothing printed); false otherwise. */
bool bl_cli_controls_option(int argc, char **argv, int *i, bl_controls *c, pmo_status *st,
                            pmo_err *err);

/* The required arguments: prints the usage error of 'cmd' and returns
 * PMOPT_EXIT_INPUT when CONFIG or --out is missing, else PMOPT_EXIT_OK. */
int bl_cli_check_required(const char *cmd, const benchmark_inputs *in);

/* After a run that succeeded: the plot's note (when it was not made) on
 * stderr, the report on stdout, then "out=DIR".  Returns the exit status. */
int bl_cli_print_outcome(const char *report, bool plot_made, const char *plot_note,
                         const char *out_dir);

#endif /* PMOPT_BASELINE_CLI_H */
