/*
 * cli_options.h -- the command line as data: every pmopt command declares
 * its arguments and options in one 'static const' table of
 * pmopt_cli_option (the model is git's parse-options: one table per
 * command, one parser for all), and the same table drives
 *   - the parser: types, ranges and choices checked as each value is read,
 *     each value stored at its offset in the command's own arguments struct;
 *   - 'pmopt CMD --help', the synopsis and the option list included;
 *   - the manual page (roff, man(7)) and the Markdown page of the command
 *     ('pmopt help --man CMD', 'pmopt help --markdown CMD').
 *
 * Messages (one line on stderr, exit status 2, nothing else done):
 *   a value that is wrong:  "--option: what is wrong (what was expected)"
 *   a command line that is: "pmopt CMD: what is wrong (try 'pmopt CMD --help')"
 *     (an unknown option, a missing value, a missing or extra argument, a
 *     required option absent, an option given twice that may be given once).
 *
 * Syntax: "--name VALUE" or "--name=VALUE"; a flag takes no value; a
 * repeatable option appends; any other option given twice keeps the last
 * value.  A word that does not start with '-' (or is "-" alone) is the next
 * positional argument, or the next item of the list option just given.
 * "--help" or "-h" anywhere shows the help instead of running.
 *
 * Only cli/ uses this (it prints).  The tables and the parser hold no
 * state: everything parsed goes to the caller's struct.
 */
#ifndef PMOPT_CLI_OPTIONS_H
#define PMOPT_CLI_OPTIONS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

/* What a value is and where it goes (the field's C type in brackets). */
typedef enum pmopt_opt_type {
    PMOPT_OPT_FLAG,     /* no value: stores true [bool] */
    PMOPT_OPT_FLAG_OFF, /* no value: stores false [bool] */
    PMOPT_OPT_SIZE,     /* decimal digits, min .. max [size_t] */
    PMOPT_OPT_INT,      /* decimal digits, min .. max [uint64_t] */
    PMOPT_OPT_DOUBLE,   /* a finite number, lo .. hi, stored times 'scale' [double] */
    PMOPT_OPT_RANGE,    /* "A:B", lo <= A < B <= hi [double[2]] */
    PMOPT_OPT_STRING,   /* any text [const char *] */
    PMOPT_OPT_PATH,     /* a file or directory name, not empty [const char *] */
    PMOPT_OPT_ENUM,     /* one of the choices [const char *: the text given] */
    PMOPT_OPT_LIST      /* the words after it, up to the next option [pmopt_cli_list] */
} pmopt_opt_type;

/* Flags of an entry (bits). */
#define PMOPT_OPT_REQUIRED 0x01u /* an option that must be given; a positional that must be there */
#define PMOPT_OPT_REPEAT 0x02u   /* STRING/PATH: every use appends to a pmopt_cli_list (at most
                                    'max'); a positional: takes every word left */
#define PMOPT_OPT_ONCE 0x04u     /* given twice is an error (otherwise the last one wins) */
#define PMOPT_OPT_EVEN 0x08u     /* SIZE: an even number */
#define PMOPT_OPT_ODD 0x10u      /* SIZE: an odd number */
#define PMOPT_OPT_DEFAULT 0x20u  /* the help shows the field's initial value as the default */
#define PMOPT_OPT_GIVEN 0x40u    /* 'given_offset' names a bool set true when it is given */
#define PMOPT_OPT_ANYCASE 0x80u  /* ENUM: the choices match in any case of ASCII letters */

/* The values of a repeatable or list option, in order (pointers into argv). */
#define PMOPT_CLI_LIST_MAX 64
typedef struct pmopt_cli_list {
    const char *v[PMOPT_CLI_LIST_MAX];
    size_t n;
} pmopt_cli_list;

/* One argument or option.  An entry whose name starts with "--" is an
 * option; any other is a positional argument ("CONFIG"), taken in table
 * order (the type of a positional is PATH, STRING or ENUM). */
typedef struct pmopt_cli_option {
    const char *name;        /* "--out", or a positional's "CONFIG" */
    const char *arg;         /* the value's name in the help ("DIR"); NULL for a flag or a
                                positional */
    pmopt_opt_type type;
    unsigned flags;          /* PMOPT_OPT_* above */
    size_t offset;           /* offsetof(the command's arguments struct, field) */
    size_t given_offset;     /* with PMOPT_OPT_GIVEN: offsetof a bool */
    uint64_t min, max;       /* SIZE, INT: the accepted range; REPEAT, LIST: at most 'max'
                                values (0: PMOPT_CLI_LIST_MAX) */
    double lo, hi;           /* DOUBLE, RANGE: the accepted range, in the option's unit */
    double scale;            /* DOUBLE: the field holds the value times this (0: 1), e.g.
                                1000 for an option in kJ into a field in J */
    const char *config_key;  /* "SECTION.KEY" of the configuration (config.h): its key table
                                gives the range (SIZE, DOUBLE) and, when 'help' is NULL, the
                                meaning; the default is that key of CONFIG */
    const char *const *choices; /* ENUM: NULL-terminated */
    const char *(*choice_at)(size_t i); /* ENUM, instead of 'choices': the i-th choice, NULL
                                           after the last (a list another layer owns) */
    const char *help;        /* one paragraph: what it means */
    const char *default_text; /* the default when it is not a value ("the config's [sim] SoC") */
} pmopt_cli_option;

/* One command.  The texts are paragraphs separated by blank lines; a
 * paragraph whose lines start with two blanks is kept as it is (a table,
 * a list of rules), any other is filled to the page. */
typedef struct pmopt_cli_command {
    const char *name;        /* "dp" */
    const char *summary;     /* one line: 'pmopt --help' and the manual page's NAME */
    const pmopt_cli_option *options; /* positionals first, in order */
    size_t n_options;
    const char *description; /* what it does */
    const char *output;      /* what it prints and writes (may be NULL) */
    const char *exit_status; /* what each exit status means */
    size_t args_size;        /* sizeof the arguments struct */
    void (*init)(void *args);  /* the defaults (the struct is zeroed first); may be NULL */
    int (*run)(void *args);    /* after a parse that succeeded: the exit status */
} pmopt_cli_command;

/* The .options and .n_options of a pmopt_cli_command from its table. */
#define PMOPT_CLI_TABLE(table) .options = (table), .n_options = sizeof(table) / sizeof((table)[0])

/* At most this many entries per command (the parser's bookkeeping). */
#define PMOPT_CLI_MAX_OPTIONS 48

/* The entry of 'cmd' called 'name' ("--out", "CONFIG"), NULL when none. */
const pmopt_cli_option *pmopt_cli_find(const pmopt_cli_command *cmd, const char *name);

/* ---- reading an entry (cli_options.c): what the parser (cli_parse.c) and
 * the renderings (cli_doc.c) both see ---- */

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

#endif /* PMOPT_CLI_OPTIONS_H */
