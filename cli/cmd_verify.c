/*
 * cmd_verify.c -- 'pmopt verify' (being built; see the open issue).
 */
#include <stdio.h>

#include "cmds.h"

int pmopt_cmd_verify(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "pmopt verify: not built yet\n");
    return PMOPT_EXIT_INPUT;
}
