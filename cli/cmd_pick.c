/*
 * cmd_pick.c -- 'pmopt pick' (being built; see the open issue).
 */
#include <stdio.h>

#include "cmds.h"

int pmopt_cmd_pick(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "pmopt pick: not built yet\n");
    return PMOPT_EXIT_INPUT;
}
