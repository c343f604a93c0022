/*
 * cmd_simulate.c -- 'pmopt simulate' (being built; see the open issue).
 */
#include <stdio.h>

#include "cmds.h"

int pmopt_cmd_simulate(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "pmopt simulate: not built yet\n");
    return PMOPT_EXIT_INPUT;
}
