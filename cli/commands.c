/*
 * commands.c -- the pmopt program: the list of its commands (one option
 * table and run function per cli/cmd_*.c), the dispatch on argv[1], and
 * 'pmopt help' (a command of its own table): the program's and each
 * command's help, manual page (roff) and Markdown page, all generated from
 * the tables (cli_options.h).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli_doc.h"
#include "cli_parse.h"
#include "cli_util.h"
#include "cmds.h"

static const pmopt_cli_command *const commands[] = {
    &pmopt_cmd_demand,   &pmopt_cmd_verify,   &pmopt_cmd_simulate, &pmopt_cmd_optimize,
    &pmopt_cmd_pick,     &pmopt_cmd_sweep,    &pmopt_cmd_study,    &pmopt_cmd_emulate,
    &pmopt_cmd_rigsim,   &pmopt_cmd_dp,       &pmopt_cmd_ecms,     &pmopt_cmd_patterns,
    &pmopt_cmd_evaluate, &pmopt_cmd_codegen,  &pmopt_cmd_fmu,      &pmopt_cmd_testproblem,
    &pmopt_cmd_help,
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

typedef struct help_args {
    const char *name; /* COMMAND, NULL: the program */
    bool man, markdown;
} help_args;

static const char *command_at(size_t i)
{
    return i < N_COMMANDS ? commands[i]->name : NULL;
}

static const pmopt_cli_option help_table[] = {
    {.name = "COMMAND", .type = PMOPT_OPT_ENUM, .offset = offsetof(help_args, name),
     .choice_at = command_at, .help = "the command (without it: the program)"},
    {.name = "--man", .type = PMOPT_OPT_FLAG, .offset = offsetof(help_args, man),
     .help = "the manual page (roff, man(7), section 1) instead of the help"},
    {.name = "--markdown", .type = PMOPT_OPT_FLAG, .offset = offsetof(help_args, markdown),
     .help = "the Markdown page instead of the help"},
};

/* One command's page, with the defaults its init gives. */
static int command_page(const pmopt_cli_command *cmd, const help_args *a)
{
    void *args = calloc(1, cmd->args_size);
    if (args == NULL) {
        fprintf(stderr, "pmopt help: out of memory\n");
        return PMOPT_EXIT_FAIL;
    }
    if (cmd->init != NULL) {
        cmd->init(args);
    }
    bool ok = a->man        ? pmopt_cli_man(stdout, cmd, args)
              : a->markdown ? pmopt_cli_markdown(stdout, cmd, args)
                            : pmopt_cli_help(stdout, cmd, args);
    free(args);
    return ok ? PMOPT_EXIT_OK : PMOPT_EXIT_FAIL;
}

static int help_run(void *p)
{
    const help_args *a = p;
    if (a->man && a->markdown) {
        return pmopt_cli_usage_error("help", "--man and --markdown exclude each other");
    }
    if (a->name == NULL) {
        bool ok = a->man        ? pmopt_cli_program_man(stdout, commands, N_COMMANDS)
                  : a->markdown ? pmopt_cli_program_markdown(stdout, commands, N_COMMANDS)
                                : pmopt_cli_program_help(stdout, commands, N_COMMANDS);
        return ok ? PMOPT_EXIT_OK : PMOPT_EXIT_FAIL;
    }
    return command_page(pmopt_cli_command_find(a->name), a);
}

const pmopt_cli_command pmopt_cmd_help = {
    .name = "help",
    .summary = "the help, manual page or Markdown page of a command or of the program",
    PMOPT_CLI_TABLE(help_table),
    .description = "Writes what 'pmopt COMMAND --help' shows, or the same as a manual page or a "
                   "Markdown page, from the command's option table; without COMMAND, the "
                   "program's page.",
    .output = "The page on stdout.",
    .exit_status = "0 written, 1 the output could not be written, 2 bad input.",
    .args_size = sizeof(help_args),
    .run = help_run,
};

int pmopt_cli_main(int argc, char **argv)
{
    if (argc < 2) {
        pmopt_cli_program_help(stderr, commands, N_COMMANDS);
        return PMOPT_EXIT_INPUT;
    }
    if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0) {
        return pmopt_cli_program_help(stdout, commands, N_COMMANDS) ? PMOPT_EXIT_OK
                                                                     : PMOPT_EXIT_FAIL;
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

static bool wants_help(int argc, char **argv)
{
    for (int i = 1; i < argc; ++i) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            return true;
        }
    }
    return false;
}

int pmopt_cli_run_command(const pmopt_cli_command *cmd, int argc, char **argv)
{
    void *args = calloc(1, cmd->args_size);
    if (args == NULL) {
        fprintf(stderr, "pmopt %s: out of memory\n", cmd->name);
        return PMOPT_EXIT_FAIL;
    }
    if (cmd->init != NULL) {
        cmd->init(args);
    }
    int rc;
    if (wants_help(argc, argv)) {
        rc = pmopt_cli_help(stdout, cmd, args) ? PMOPT_EXIT_OK : PMOPT_EXIT_FAIL;
    } else {
        rc = pmopt_cli_parse(cmd, argc, argv, args);
        if (rc == PMOPT_EXIT_OK) {
            rc = cmd->run(args);
        }
    }
    free(args);
    return rc;
}
