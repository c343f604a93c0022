/*
 * cli_util.h -- small helpers shared by the pmopt subcommands: number
 * parsing with one-line errors (the option parser's, cli_options.h), and
 * the "print one line on stderr, return exit status 2" convention for bad
 * input.  Only cli/ uses these (they print).
 */
#ifndef PMOPT_CLI_UTIL_H
#define PMOPT_CLI_UTIL_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

#include "pmo_status.h"

/* Exit statuses shared by every subcommand. */
#define PMOPT_EXIT_OK 0
#define PMOPT_EXIT_FAIL 1
#define PMOPT_EXIT_INPUT 2

/* A macro's value as a string literal, for help texts in static tables
 * ("at most " PMOPT_CLI_STR(SWEEP_MAX_LIST)). */
#define PMOPT_CLI_STR(x) PMOPT_CLI_STR_(x)
#define PMOPT_CLI_STR_(x) #x

/* Prints PREFIX (may be NULL) and 'msg' as one line on 'fp': control
 * characters escaped (\n, \t, \xHH), a leading "PATH:LINE:" whose PATH is
 * longer than PMOPT_CLI_PATH_SHOWN shortened in the middle ("head...tail"),
 * the reason always whole. */
#define PMOPT_CLI_PATH_SHOWN 120
void pmopt_cli_print_message(FILE *fp, const char *prefix, const char *msg);

/* Prints err->msg (already "FILE:LINE: ..." for input errors) as one line
 * on stderr and returns PMOPT_EXIT_INPUT (2). */
int pmopt_cli_input_error(const pmo_err *err);

/* The exit status of a library status: 0 for PMO_OK, 2 (bad input) for
 * PMO_ERR_PARSE and PMO_ERR_ARG, 1 (a run or write failed, out of memory)
 * for every other code. */
int pmopt_cli_exit_of(pmo_status st);

/* Prints a library error as one line on stderr -- err->msg as it is for bad
 * input (it already reads "FILE:LINE: ..."), "pmopt CMD: <message>" for a
 * failure while running -- and returns pmopt_cli_exit_of(st). */
int pmopt_cli_fail(const char *cmd, pmo_status st, const pmo_err *err);

/* Prints "pmopt CMD: <message> (try 'pmopt CMD --help')" on stderr and
 * returns PMOPT_EXIT_INPUT (2). */
#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
int pmopt_cli_usage_error(const char *cmd, const char *fmt, ...);

/* Parses a finite double in [lo, hi] from all of 'text'.  On failure fills
 * 'err' with "OPTION: 'TEXT' is not a number (expected LO .. HI)" or
 * "... out of range ..." and returns PMO_ERR_ARG. */
pmo_status pmopt_cli_parse_double(const char *option, const char *text, double lo, double hi,
                                  double *out, pmo_err *err);

/* Parses a non-negative integer in [lo, hi] (decimal digits only). */
pmo_status pmopt_cli_parse_size(const char *option, const char *text, size_t lo, size_t hi,
                                size_t *out, pmo_err *err);

/* Parses "A:B" with finite A < B, both in [lo, hi]. */
pmo_status pmopt_cli_parse_range(const char *option, const char *text, double lo, double hi,
                                 double *a, double *b, pmo_err *err);

#endif /* PMOPT_CLI_UTIL_H */
