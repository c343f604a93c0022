/*
 * cmds.h -- the pmopt subcommands.  Each is an option table and a run
 * function (cli_options.h) in its own cli/cmd_*.c; run through
 * pmopt_cli_run_command it returns the process exit status: 0 success, 1 a
 * check or run failed, 2 bad input (usage, config, files).  Only cli/
 * prints or exits.
 */
#ifndef PMOPT_CMDS_H
#define PMOPT_CMDS_H

#include <stddef.h>

#include "cli_options.h"
#include "cli_util.h"
#include "pmo_version.h"


extern const pmopt_cli_command pmopt_cmd_demand;
extern const pmopt_cli_command pmopt_cmd_verify;
extern const pmopt_cli_command pmopt_cmd_testproblem;
extern const pmopt_cli_command pmopt_cmd_simulate;
extern const pmopt_cli_command pmopt_cmd_codegen;
extern const pmopt_cli_command pmopt_cmd_fmu;
extern const pmopt_cli_command pmopt_cmd_optimize;
extern const pmopt_cli_command pmopt_cmd_pick;
extern const pmopt_cli_command pmopt_cmd_sweep;
extern const pmopt_cli_command pmopt_cmd_study;
extern const pmopt_cli_command pmopt_cmd_emulate;
extern const pmopt_cli_command pmopt_cmd_rigsim;
extern const pmopt_cli_command pmopt_cmd_dp;
extern const pmopt_cli_command pmopt_cmd_ecms;
extern const pmopt_cli_command pmopt_cmd_patterns;
extern const pmopt_cli_command pmopt_cmd_evaluate;
extern const pmopt_cli_command pmopt_cmd_help;

/* Every command, in the order 'pmopt --help' lists them; '*n' their count. */
const pmopt_cli_command *const *pmopt_cli_commands(size_t *n);

/* The command called 'name', NULL when none. */
const pmopt_cli_command *pmopt_cli_command_find(const char *name);

/* The whole program: argv[1] names the command ('pmopt help ...' and
 * 'pmopt --version' included).  pmopt's main is this (cli/main.c);
 * pmopt-mpi's (cli/main_mpi.c) calls it on rank 0. */
int pmopt_cli_main(int argc, char **argv);

/* One command (commands.c): a zeroed arguments struct, cmd->init, then the help
 * (exit status 0) when argv holds "--help" or "-h", else the parse and
 * cmd->run.  Returns the exit status (1 when memory runs out). */
int pmopt_cli_run_command(const pmopt_cli_command *cmd, int argc, char **argv);

#endif /* PMOPT_CMDS_H */
