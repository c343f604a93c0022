/*
 * cli_options_internal.h -- what the parser (cli_options.c) and the
 * renderings (cli_options_doc.c) of the option tables share.
 */
#ifndef PMOPT_CLI_OPTIONS_INTERNAL_H
#define PMOPT_CLI_OPTIONS_INTERNAL_H

#include "cli_options.h"

/* An entry as the parser and the help see it: its own range and help, or
 * those of the configuration key it refers to. */
typedef struct pmopt_cli_option_view {
    uint64_t min, max;   /* SIZE, INT */
    double lo, hi;       /* DOUBLE, RANGE */
    size_t count_max;    /* REPEAT, LIST: at most this many values */
    const char *help;    /* never NULL */
} pmopt_cli_option_view;

void pmopt_cli_view(const pmopt_cli_option *o, pmopt_cli_option_view *v);

/* true for an option ("--name"), false for a positional argument. */
bool pmopt_cli_is_option(const pmopt_cli_option *o);

/* true for a word of argv that is an option: '-' and more ("-" alone is a
 * positional word). */
bool pmopt_cli_word_is_option(const char *word);

/* ENUM: the number of choices, the i-th one, and "a, b or c". */
size_t pmopt_cli_choice_count(const pmopt_cli_option *o);
const char *pmopt_cli_choice(const pmopt_cli_option *o, size_t i);
void pmopt_cli_choice_text(const pmopt_cli_option *o, char *buf, size_t cap);

/* The value's name of 'o' for messages and the help: 'arg', or for an
 * ENUM without one its choices "a|b|c"; "" for a flag. */
void pmopt_cli_arg_text(const pmopt_cli_option *o, char *buf, size_t cap);

/* What an extra positional word goes beyond: "more than one CONFIG",
 * "more than STUDY RUN", "expected no argument". */
void pmopt_cli_positional_names(const pmopt_cli_command *cmd, char *buf, size_t cap);

#endif /* PMOPT_CLI_OPTIONS_INTERNAL_H */
