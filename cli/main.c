/*
 * main.c -- the pmopt program: dispatches to one subcommand per file
 * (cli/cmd_*.c).  Usage errors exit with status 2.
 */
#include <stdio.h>
#include <string.h>

#include "cmds.h"

typedef struct pmopt_command {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
} pmopt_command;

static const pmopt_command commands[] = {
    {"demand", pmopt_cmd_demand, "bus load of a drive cycle: energy, mean and peak power"},
    {"verify", pmopt_cmd_verify, "component model checks against the paper's section 4"},
    {"simulate", pmopt_cmd_simulate, "closed loop of the online controller on plant and cycle"},
    {"optimize", pmopt_cmd_optimize, "NSGA-II campaign over the controller parameters"},
    {"pick", pmopt_cmd_pick, "choose a point of a campaign's front as a parameter file"},
    {"sweep", pmopt_cmd_sweep, "supercap/fuel-cell sizing study: one campaign per size (figs 21, 23, 25)"},
    {"study", pmopt_cmd_study, "priority cases of one run's front (fig 24)"},
    {"emulate", pmopt_cmd_emulate, "the controller in real time against programmable sources and sinks (SCPI)"},
    {"rig-sim", pmopt_cmd_rigsim, "simulated SCPI source-sink instruments for 'emulate'"},
    {"dp", pmopt_cmd_dp, "dynamic-programming optimum of plant and cycle (the benchmark)"},
    {"ecms", pmopt_cmd_ecms, "equivalent-consumption controller, factor shot to charge-sustaining"},
    {"patterns", pmopt_cmd_patterns, "drive-pattern classes of training cycles: windows, features, k-means"},
    {"evaluate", pmopt_cmd_evaluate, "controllers and the DP optimum per drive cycle, charge-corrected"},
    {"codegen", pmopt_cmd_codegen, "write a parameter file as a C header for the controller"},
    {"fmu", pmopt_cmd_fmu, "the controller as a co-simulation FMU (FMI 2.0 / 3.0)"},
    {"testproblem", pmopt_cmd_testproblem, "run NSGA-II on a standard test problem (ZDT, DTLZ, ...)"},
};

static void usage(FILE *out)
{
    fprintf(out,
            "usage: pmopt COMMAND [ARGS...]\n"
            "       pmopt COMMAND --help\n"
            "       pmopt --version\n\n"
            "Power management design for a fuel-cell / battery / supercapacitor vehicle.\n\n"
            "commands:\n");
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; ++i) {
        fprintf(out, "  %-12s %s\n", commands[i].name, commands[i].summary);
    }
    fprintf(out, "\nExit status: 0 ok, 1 a check or run failed, 2 bad input.\n");
}

int pmopt_cli_main(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return PMOPT_EXIT_INPUT;
    }
    if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0 ||
        strcmp(argv[1], "help") == 0) {
        usage(stdout);
        return PMOPT_EXIT_OK;
    }
    if (strcmp(argv[1], "--version") == 0) {
        printf("pmopt %s\n", PMOPT_VERSION);
        return PMOPT_EXIT_OK;
    }
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; ++i) {
        if (strcmp(argv[1], commands[i].name) == 0) {
            return commands[i].run(argc - 1, argv + 1);
        }
    }
    fprintf(stderr, "pmopt: unknown command '%s' (try 'pmopt --help')\n", argv[1]);
    return PMOPT_EXIT_INPUT;
}

/* pmopt-mpi compiles this file with PMOPT_CLI_NO_MAIN: its own main
 * (cli/main_mpi.c) calls pmopt_cli_main on rank 0. */
#ifndef PMOPT_CLI_NO_MAIN
int main(int argc, char **argv)
{
    return pmopt_cli_main(argc, argv);
}
#endif
