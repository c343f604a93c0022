/*
 * cmd_codegen.c -- 'pmopt codegen' (being built; see the open issue).
 */
#include <stdio.h>

#include "cmds.h"

int pmopt_cmd_codegen(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "pmopt codegen: not built yet\n");
    return PMOPT_EXIT_INPUT;
}
