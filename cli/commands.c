/*
 * commands.c -- the pmopt program: the list of its commands (one option
 * table and run function per cli/cmd_*.c), the dispatch on argv[1], and
 * 'pmopt help': the program's and each command's help, manual page (roff)
 * and Markdown page, all generated from the tables (cli_options.h).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli_options.h"
#include "cmds.h"

static const pmopt_cli_command *const commands[] = {
    &pmopt_cmd_demand,   &pmopt_cmd_verify,   &pmopt_cmd_simulate, &pmopt_cmd_optimize,
    &pmopt_cmd_pick,     &pmopt_cmd_sweep,    &pmopt_cmd_study,    &pmopt_cmd_emulate,
    &pmopt_cmd_rigsim,   &pmopt_cmd_dp,       &pmopt_cmd_ecms,     &pmopt_cmd_patterns,
    &pmopt_cmd_evaluate, &pmopt_cmd_codegen,  &pmopt_cmd_testproblem,
};
#define N_COMMANDS (sizeof commands / sizeof commands[0])

const pmopt_cli_command *const *pmopt_cli_commands(size_t *n)
{
    *n = N_COMMANDS;
    return commands;
}

const pmopt_cli_command *pmopt_cli_command_find(const char *name)
{
    for (size_t i = 0; i < N_COMMANDS; ++i) {
        if (strcmp(commands[i]->name, name) == 0) {
            return commands[i];
        }
    }
    return NULL;
}

typedef enum help_form { HELP_TEXT, HELP_MAN, HELP_MARKDOWN } help_form;

/* One command's page in 'form', with the defaults its init gives. */
static int command_page(const pmopt_cli_command *cmd, help_form form)
{
    void *args = calloc(1, cmd->args_size);
    if (args == NULL) {
        fprintf(stderr, "pmopt help: out of memory\n");
        return PMOPT_EXIT_FAIL;
    }
    if (cmd->init != NULL) {
        cmd->init(args);
    }
    bool ok = form == HELP_MAN        ? pmopt_cli_man(stdout, cmd, args)
              : form == HELP_MARKDOWN ? pmopt_cli_markdown(stdout, cmd, args)
                                      : pmopt_cli_help(stdout, cmd, args);
    free(args);
    return ok ? PMOPT_EXIT_OK : PMOPT_EXIT_FAIL;
}

/* 'pmopt help [--man | --markdown] [COMMAND]'. */
static int help_main(int argc, char **argv)
{
    help_form form = HELP_TEXT;
    const char *name = NULL;
    for (int i = 2; i < argc; ++i) {
        if (strcmp(argv[i], "--man") == 0) {
            form = HELP_MAN;
        } else if (strcmp(argv[i], "--markdown") == 0) {
            form = HELP_MARKDOWN;
        } else if (argv[i][0] == '-' || name != NULL) {
            fprintf(stderr, "pmopt help: unexpected argument '%s' (expected [--man | --markdown] "
                            "[COMMAND])\n",
                    argv[i]);
            return PMOPT_EXIT_INPUT;
        } else {
            name = argv[i];
        }
    }
    if (name == NULL) {
        bool ok = form == HELP_MAN        ? pmopt_cli_program_man(stdout, commands, N_COMMANDS)
                  : form == HELP_MARKDOWN ? pmopt_cli_program_markdown(stdout, commands,
                                                                       N_COMMANDS)
                                          : pmopt_cli_program_help(stdout, commands, N_COMMANDS);
        return ok ? PMOPT_EXIT_OK : PMOPT_EXIT_FAIL;
    }
    const pmopt_cli_command *cmd = pmopt_cli_command_find(name);
    if (cmd == NULL) {
        fprintf(stderr, "pmopt help: unknown command '%s' (try 'pmopt --help')\n", name);
        return PMOPT_EXIT_INPUT;
    }
    return command_page(cmd, form);
}

int pmopt_cli_main(int argc, char **argv)
{
    if (argc < 2) {
        pmopt_cli_program_help(stderr, commands, N_COMMANDS);
        return PMOPT_EXIT_INPUT;
    }
    if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0 ||
        strcmp(argv[1], "help") == 0) {
        return help_main(argc, argv);
    }
    if (strcmp(argv[1], "--version") == 0) {
        printf("pmopt %s\n", PMOPT_VERSION);
        return PMOPT_EXIT_OK;
    }
    const pmopt_cli_command *cmd = pmopt_cli_command_find(argv[1]);
    if (cmd == NULL) {
        fprintf(stderr, "pmopt: unknown command '%s' (try 'pmopt --help')\n", argv[1]);
        return PMOPT_EXIT_INPUT;
    }
    return pmopt_cli_run_command(cmd, argc - 1, argv + 1);
}
