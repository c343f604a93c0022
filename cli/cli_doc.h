/*
 * cli_doc.h -- the renderings of the option tables (cli_options.h): the
 * help, the man page and the Markdown page of a command and of the program.
 */
#ifndef PMOPT_CLI_DOC_H
#define PMOPT_CLI_DOC_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

#include "cli_options.h"

/* The renderings of one command's table ('defaults' the arguments struct
 * after cmd->init, for the defaults shown; NULL shows none):
 *   help      'pmopt CMD --help': synopsis, text, arguments, options,
 *             filled to 79 columns;
 *   man       a man(7) page, section 1, without a date (the same bytes for
 *             the same program);
 *   markdown  one Markdown page.
 * Each returns false when a write to 'fp' failed. */
bool pmopt_cli_help(FILE *fp, const pmopt_cli_command *cmd, const void *defaults);
bool pmopt_cli_man(FILE *fp, const pmopt_cli_command *cmd, const void *defaults);
bool pmopt_cli_markdown(FILE *fp, const pmopt_cli_command *cmd, const void *defaults);

/* The same three for the whole program: 'pmopt --help' and the pmopt(1) page
 * (the commands' names and summaries, the exit statuses). */
bool pmopt_cli_program_help(FILE *fp, const pmopt_cli_command *const *cmds, size_t n);
bool pmopt_cli_program_man(FILE *fp, const pmopt_cli_command *const *cmds, size_t n);
bool pmopt_cli_program_markdown(FILE *fp, const pmopt_cli_command *const *cmds, size_t n);

#endif /* PMOPT_CLI_DOC_H */
