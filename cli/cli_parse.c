/*
 * cli_parse.c -- the one parser of every pmopt command's table
 * (cli_options.h): each word of argv is matched against the table, each
 * value checked by its type and range and stored at its offset, and the
 * required entries are checked at the end.  What the parser and the
 * renderings of the same tables (cli_doc.c) both read of an entry is in
 * cli_options.c; running a command (help or parse, then run) in commands.c.
 */
#include "cli_parse.h"

#include <stdlib.h>
#include <string.h>

#include "cfg.h"
#include "cli_util.h"

static void *field_of(void *args, size_t offset)
{
    return (char *)args + offset;
}

/* ---- values ---- */

static int value_error(const pmo_err *err)
{
    return pmopt_cli_input_error(err);
}

static int store_size(const pmopt_cli_option *o, const pmopt_cli_option_view *v,
                      const char *text, void *dst)
{
    pmo_err err;
    size_t got = 0;
    uint64_t max = v->max;
    if (o->type == PMOPT_OPT_SIZE && max > SIZE_MAX) {
        max = SIZE_MAX;
    }
    if (pmopt_cli_parse_size(o->name, text, (size_t)v->min, (size_t)max, &got, &err) != PMO_OK) {
        return value_error(&err);
    }
    if (((o->flags & PMOPT_OPT_EVEN) != 0u && got % 2u != 0u) ||
        ((o->flags & PMOPT_OPT_ODD) != 0u && got % 2u == 0u)) {
        bool even = (o->flags & PMOPT_OPT_EVEN) != 0u;
        pmo_fail(&err, PMO_ERR_ARG, "%s: %zu is %s (expected an %s number in %zu .. %zu)",
                 o->name, got, even ? "odd" : "even", even ? "even" : "odd", (size_t)v->min,
                 (size_t)max);
        return value_error(&err);
    }
    if (o->type == PMOPT_OPT_SIZE) {
        *(size_t *)dst = got;
    } else {
        *(uint64_t *)dst = (uint64_t)got;
    }
    return PMOPT_EXIT_OK;
}

/* 'a' and 'b' equal, or with 'anycase' equal but for the case of ASCII
 * letters. */
static bool same_word(const char *a, const char *b, bool anycase)
{
    for (; *a != '\0' && *b != '\0'; ++a, ++b) {
        char x = *a, y = *b;
        if (anycase) {
            x = x >= 'A' && x <= 'Z' ? (char)(x - 'A' + 'a') : x;
            y = y >= 'A' && y <= 'Z' ? (char)(y - 'A' + 'a') : y;
        }
        if (x != y) {
            return false;
        }
    }
    return *a == *b;
}

static int store_enum(const pmopt_cli_option *o, const char *text, const char **dst,
                      const char *cmd_name)
{
    size_t n = pmopt_cli_choice_count(o);
    for (size_t i = 0; i < n; ++i) {
        if (same_word(text, pmopt_cli_choice(o, i), (o->flags & PMOPT_OPT_ANYCASE) != 0u)) {
            *dst = text;
            return PMOPT_EXIT_OK;
        }
    }
    char choices[512];
    pmopt_cli_choice_text(o, choices, sizeof choices);
    if (!pmopt_cli_is_option(o)) {
        return pmopt_cli_usage_error(cmd_name, "%s '%s' is not known (expected %s)", o->name,
                                     text, choices);
    }
    pmo_err err;
    pmo_fail(&err, PMO_ERR_ARG, "%s: '%s' (expected %s)", o->name, text, choices);
    return value_error(&err);
}

static int append(const pmopt_cli_option *o, const pmopt_cli_option_view *v, const char *text,
                  pmopt_cli_list *list)
{
    if (list->n >= v->count_max) {
        pmo_err err;
        pmo_fail(&err, PMO_ERR_ARG, "%s: more than %zu given (expected at most %zu)", o->name,
                 v->count_max, v->count_max);
        return value_error(&err);
    }
    list->v[list->n++] = text;
    return PMOPT_EXIT_OK;
}

/* Checks 'text' against the type of 'o' and stores it into 'args'. */
static int store_value(const char *cmd_name, const pmopt_cli_option *o, const char *text,
                       void *args)
{
    pmopt_cli_option_view v;
    pmopt_cli_view(o, &v);
    void *dst = field_of(args, o->offset);
    pmo_err err;
    switch (o->type) {
    case PMOPT_OPT_SIZE:
    case PMOPT_OPT_INT:
        return store_size(o, &v, text, dst);
    case PMOPT_OPT_DOUBLE: {
        double x = 0.0;
        if (pmopt_cli_parse_double(o->name, text, v.lo, v.hi, &x, &err) != PMO_OK) {
            return value_error(&err);
        }
        *(double *)dst = o->scale != 0.0 ? x * o->scale : x;
        return PMOPT_EXIT_OK;
    }
    case PMOPT_OPT_RANGE: {
        double *ab = dst;
        if (pmopt_cli_parse_range(o->name, text, v.lo, v.hi, &ab[0], &ab[1], &err) != PMO_OK) {
            return value_error(&err);
        }
        return PMOPT_EXIT_OK;
    }
    case PMOPT_OPT_ENUM:
        return store_enum(o, text, (const char **)dst, cmd_name);
    case PMOPT_OPT_PATH:
        if (text[0] == '\0') {
            if (!pmopt_cli_is_option(o)) {
                return pmopt_cli_usage_error(cmd_name, "%s is an empty name (expected %s)",
                                             o->name, v.help);
            }
            pmo_fail(&err, PMO_ERR_ARG, "%s: an empty name (expected %s)", o->name,
                     o->arg != NULL ? o->arg : "a name");
            return value_error(&err);
        }
        break;
    case PMOPT_OPT_STRING:
        break;
    case PMOPT_OPT_LIST:
        return append(o, &v, text, dst);
    case PMOPT_OPT_FLAG:
    case PMOPT_OPT_FLAG_OFF:
        return PMOPT_EXIT_OK;
    }
    if ((o->flags & PMOPT_OPT_REPEAT) != 0u) {
        return append(o, &v, text, dst);
    }
    *(const char **)dst = text;
    return PMOPT_EXIT_OK;
}

/* ---- the words of argv ---- */

typedef struct parse_state {
    const pmopt_cli_command *cmd;
    void *args;
    bool given[PMOPT_CLI_MAX_OPTIONS];
    size_t next_positional;         /* index into cmd->options */
    const pmopt_cli_option *list;   /* a LIST option taking the words that follow */
} parse_state;

static const pmopt_cli_option *find_option(const pmopt_cli_command *cmd, const char *word,
                                           size_t name_len)
{
    for (size_t i = 0; i < cmd->n_options; ++i) {
        const char *name = cmd->options[i].name;
        if (pmopt_cli_is_option(&cmd->options[i]) && strlen(name) == name_len &&
            strncmp(name, word, name_len) == 0) {
            return &cmd->options[i];
        }
    }
    return NULL;
}

static int take_option(parse_state *ps, int argc, char **argv, int *i)
{
    const char *word = argv[*i];
    const char *eq = strchr(word, '=');
    size_t name_len = eq != NULL ? (size_t)(eq - word) : strlen(word);
    const pmopt_cli_option *o = find_option(ps->cmd, word, name_len);
    const char *cmd_name = ps->cmd->name;
    if (o == NULL) {
        return pmopt_cli_usage_error(cmd_name, "unknown option '%s'", word);
    }
    size_t idx = (size_t)(o - ps->cmd->options);
    char arg[160];
    pmopt_cli_arg_text(o, arg, sizeof arg);
    if ((o->flags & PMOPT_OPT_ONCE) != 0u && ps->given[idx]) {
        return pmopt_cli_usage_error(cmd_name, "%s given twice", o->name);
    }
    ps->given[idx] = true;
    if ((o->flags & PMOPT_OPT_GIVEN) != 0u) {
        *(bool *)field_of(ps->args, o->given_offset) = true;
    }
    if (o->type == PMOPT_OPT_FLAG || o->type == PMOPT_OPT_FLAG_OFF) {
        if (eq != NULL) {
            return pmopt_cli_usage_error(cmd_name, "%s takes no value ('%s')", o->name, word);
        }
        *(bool *)field_of(ps->args, o->offset) = o->type == PMOPT_OPT_FLAG;
        return PMOPT_EXIT_OK;
    }
    if (o->type == PMOPT_OPT_LIST) {
        bool next_is_word = *i + 1 < argc && !pmopt_cli_word_is_option(argv[*i + 1]);
        if ((eq == NULL || eq[1] == '\0') && !next_is_word) {
            return pmopt_cli_usage_error(cmd_name, "%s needs %s...", o->name, arg);
        }
        ps->list = o;
        return eq != NULL && eq[1] != '\0' ? store_value(cmd_name, o, eq + 1, ps->args)
                                           : PMOPT_EXIT_OK;
    }
    const char *value = NULL;
    if (eq != NULL) {
        value = eq + 1;
    } else if (*i + 1 < argc) {
        *i += 1;
        value = argv[*i];
    } else {
        return pmopt_cli_usage_error(cmd_name, "%s needs %s", o->name, arg);
    }
    return store_value(cmd_name, o, value, ps->args);
}

static int take_positional(parse_state *ps, const char *word)
{
    const pmopt_cli_command *cmd = ps->cmd;
    if (ps->list != NULL) {
        return store_value(cmd->name, ps->list, word, ps->args);
    }
    while (ps->next_positional < cmd->n_options &&
           pmopt_cli_is_option(&cmd->options[ps->next_positional])) {
        ps->next_positional++;
    }
    if (ps->next_positional >= cmd->n_options) {
        char names[256];
        pmopt_cli_positional_names(cmd, names, sizeof names);
        return pmopt_cli_usage_error(cmd->name, "unexpected argument '%s' (%s)", word, names);
    }
    const pmopt_cli_option *o = &cmd->options[ps->next_positional];
    ps->given[ps->next_positional] = true;
    if ((o->flags & PMOPT_OPT_REPEAT) == 0u) {
        ps->next_positional++;
    }
    return store_value(cmd->name, o, word, ps->args);
}

static int check_required(const parse_state *ps)
{
    const pmopt_cli_command *cmd = ps->cmd;
    /* the arguments first, in order, then the options */
    for (int pass = 0; pass < 2; ++pass) {
        for (size_t i = 0; i < cmd->n_options; ++i) {
            const pmopt_cli_option *o = &cmd->options[i];
            bool is_option = pmopt_cli_is_option(o);
            if ((o->flags & PMOPT_OPT_REQUIRED) == 0u || ps->given[i] || is_option != (pass == 1)) {
                continue;
            }
            if (!is_option) {
                pmopt_cli_option_view v;
                pmopt_cli_view(o, &v);
                return pmopt_cli_usage_error(cmd->name, "missing %s, %s", o->name, v.help);
            }
            char arg[160];
            pmopt_cli_arg_text(o, arg, sizeof arg);
            return pmopt_cli_usage_error(cmd->name, "%s %s%s is required", o->name, arg,
                                         o->type == PMOPT_OPT_LIST ? "..." : "");
        }
    }
    return PMOPT_EXIT_OK;
}

int pmopt_cli_parse(const pmopt_cli_command *cmd, int argc, char **argv, void *args)
{
    parse_state ps;
    memset(&ps, 0, sizeof ps);
    ps.cmd = cmd;
    ps.args = args;
    if (cmd->n_options > PMOPT_CLI_MAX_OPTIONS) {
        fprintf(stderr, "pmopt %s: %zu options in the table (at most %d)\n", cmd->name,
                cmd->n_options, PMOPT_CLI_MAX_OPTIONS);
        return PMOPT_EXIT_FAIL;
    }
    for (int i = 1; i < argc; ++i) {
        int rc;
        if (pmopt_cli_word_is_option(argv[i])) {
            ps.list = NULL;
            rc = take_option(&ps, argc, argv, &i);
        } else {
            rc = take_positional(&ps, argv[i]);
        }
        if (rc != PMOPT_EXIT_OK) {
            return rc;
        }
    }
    return check_required(&ps);
}
