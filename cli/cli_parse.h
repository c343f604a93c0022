/*
 * cli_parse.h -- the one parser of every command's option table
 * (cli_options.h): each word of argv matched against the table, each value
 * checked by its type and range and stored at its offset, the required
 * entries checked at the end.  Prints its one-line messages (cli/ only).
 */
#ifndef PMOPT_CLI_PARSE_H
#define PMOPT_CLI_PARSE_H

#include "cli_options.h"

/* Parses argv[1 .. argc-1] (argv[0] is the command's name) into 'args',
 * which the caller initialised with the defaults.  Returns 0, or 2 after
 * printing the one-line message above. */
int pmopt_cli_parse(const pmopt_cli_command *cmd, int argc, char **argv, void *args);

#endif /* PMOPT_CLI_PARSE_H */
