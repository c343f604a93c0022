/*
 * main.c -- the pmopt program's entry point: the command line goes to
 * pmopt_cli_main (cli/commands.c), which dispatches to one subcommand per
 * file (cli/cmd_*.c).  pmopt-mpi has its own (cli/main_mpi.c).
 */
#include "cmds.h"

int main(int argc, char **argv)
{
    return pmopt_cli_main(argc, argv);
}
