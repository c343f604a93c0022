/*
 * cmd_testproblem.c -- 'pmopt testproblem' (being built; see the open issue).
 */
#include <stdio.h>

#include "cmds.h"

int pmopt_cmd_testproblem(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "pmopt testproblem: not built yet\n");
    return PMOPT_EXIT_INPUT;
}
