/*
 * cmds.h -- the pmopt subcommands.  Each takes the arguments after its name
 * (argv[0] is the subcommand name) and returns the process exit status:
 * 0 success, 1 a check or run failed, 2 bad input (usage, config, files).
 * Only cli/ prints or exits.
 */
#ifndef PMOPT_CMDS_H
#define PMOPT_CMDS_H

#include "pmo_version.h"

/* Exit statuses shared by every subcommand. */
#define PMOPT_EXIT_OK 0
#define PMOPT_EXIT_FAIL 1
#define PMOPT_EXIT_INPUT 2

int pmopt_cmd_demand(int argc, char **argv);
int pmopt_cmd_verify(int argc, char **argv);
int pmopt_cmd_testproblem(int argc, char **argv);
int pmopt_cmd_simulate(int argc, char **argv);
int pmopt_cmd_codegen(int argc, char **argv);
int pmopt_cmd_fmu(int argc, char **argv);
int pmopt_cmd_optimize(int argc, char **argv);
int pmopt_cmd_pick(int argc, char **argv);
int pmopt_cmd_sweep(int argc, char **argv);
int pmopt_cmd_study(int argc, char **argv);
int pmopt_cmd_emulate(int argc, char **argv);
int pmopt_cmd_rigsim(int argc, char **argv);
int pmopt_cmd_dp(int argc, char **argv);
int pmopt_cmd_ecms(int argc, char **argv);
int pmopt_cmd_patterns(int argc, char **argv);
int pmopt_cmd_evaluate(int argc, char **argv);

/* The whole program (cli/main.c): argv[1] names the command.  pmopt's
 * main is this; pmopt-mpi's (cli/main_mpi.c) calls it on rank 0. */
int pmopt_cli_main(int argc, char **argv);

#endif /* PMOPT_CMDS_H */
