/*
 * cmd_optimize.c -- 'pmopt optimize' (being built; see the open issue).
 */
#include <stdio.h>

#include "cmds.h"

int pmopt_cmd_optimize(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "pmopt optimize: not built yet\n");
    return PMOPT_EXIT_INPUT;
}
