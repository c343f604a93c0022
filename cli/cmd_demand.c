/*
 * cmd_demand.c -- 'pmopt demand' (being built; see the open issue).
 */
#include <stdio.h>

#include "cmds.h"

int pmopt_cmd_demand(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "pmopt demand: not built yet\n");
    return PMOPT_EXIT_INPUT;
}
