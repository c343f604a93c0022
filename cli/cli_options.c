/*
 * cli_options.c -- reading an entry of a command's option table (cli_options.h)
 * as the parser (cli_parse.c) and the renderings (cli_doc.c) both
 * see it: its range and help, or those of the configuration key it refers
 * to (campaign/config/config.h), its choices and its value's name.
 */
#include "cli_options.h"

#include <stdio.h>
#include <string.h>

#include "cfg.h"
#include "config.h"

bool pmopt_cli_is_option(const pmopt_cli_option *o)
{
    return o->name[0] == '-';
}

/* The configuration key an entry refers to, NULL when none (or when
 * 'config_key' names no key: the unit test of the tables rules that out). */
static const cfg_key *config_key_of(const pmopt_cli_option *o)
{
    if (o->config_key == NULL) {
        return NULL;
    }
    const char *dot = strchr(o->config_key, '.');
    char section[64];
    if (dot == NULL || (size_t)(dot - o->config_key) >= sizeof section) {
        return NULL;
    }
    memcpy(section, o->config_key, (size_t)(dot - o->config_key));
    section[dot - o->config_key] = '\0';
    return pmopt_config_key(section, dot + 1);
}

void pmopt_cli_view(const pmopt_cli_option *o, pmopt_cli_option_view *v)
{
    v->min = o->min;
    v->max = o->max;
    v->lo = o->lo;
    v->hi = o->hi;
    v->help = o->help != NULL ? o->help : "";
    v->count_max = (o->max > 0 && o->max < PMOPT_CLI_LIST_MAX) ? (size_t)o->max
                                                                : PMOPT_CLI_LIST_MAX;
    const cfg_key *k = config_key_of(o);
    if (k == NULL) {
        return;
    }
    if (o->type == PMOPT_OPT_SIZE || o->type == PMOPT_OPT_INT) {
        v->min = k->min > 0.0 ? (uint64_t)k->min : 0u;
        v->max = k->max > 0.0 ? (uint64_t)k->max : 0u;
    } else {
        v->lo = k->min;
        v->hi = k->max;
    }
    if (o->help == NULL) {
        v->help = k->help;
    }
}

size_t pmopt_cli_choice_count(const pmopt_cli_option *o)
{
    size_t n = 0;
    if (o->choice_at != NULL) {
        while (o->choice_at(n) != NULL) {
            ++n;
        }
    } else if (o->choices != NULL) {
        while (o->choices[n] != NULL) {
            ++n;
        }
    }
    return n;
}

const char *pmopt_cli_choice(const pmopt_cli_option *o, size_t i)
{
    return o->choice_at != NULL ? o->choice_at(i) : o->choices[i];
}

/* "a, b or c" into 'buf'. */
void pmopt_cli_choice_text(const pmopt_cli_option *o, char *buf, size_t cap)
{
    size_t n = pmopt_cli_choice_count(o), used = 0;
    buf[0] = '\0';
    for (size_t i = 0; i < n && used < cap; ++i) {
        const char *sep = i == 0 ? "" : i + 1 == n ? " or " : ", ";
        int w = snprintf(buf + used, cap - used, "%s%s", sep, pmopt_cli_choice(o, i));
        used += w > 0 ? (size_t)w : 0;
    }
}

void pmopt_cli_arg_text(const pmopt_cli_option *o, char *buf, size_t cap)
{
    buf[0] = '\0';
    if (o->arg != NULL) {
        snprintf(buf, cap, "%s", o->arg);
        return;
    }
    if (o->type != PMOPT_OPT_ENUM || !pmopt_cli_is_option(o)) {
        return;
    }
    size_t used = 0;
    for (size_t i = 0; i < pmopt_cli_choice_count(o) && used < cap; ++i) {
        int w = snprintf(buf + used, cap - used, "%s%s", i == 0 ? "" : "|", pmopt_cli_choice(o, i));
        used += w > 0 ? (size_t)w : 0;
    }
}

const pmopt_cli_option *pmopt_cli_find(const pmopt_cli_command *cmd, const char *name)
{
    for (size_t i = 0; i < cmd->n_options; ++i) {
        if (strcmp(cmd->options[i].name, name) == 0) {
            return &cmd->options[i];
        }
    }
    return NULL;
}

bool pmopt_cli_word_is_option(const char *word)
{
    return word[0] == '-' && word[1] != '\0';
}

/* "more than one CONFIG", "more than STUDY RUN", "no argument": what an
 * extra positional is against. */
void pmopt_cli_positional_names(const pmopt_cli_command *cmd, char *buf, size_t cap)
{
    size_t n = 0, used = 0;
    const char *only = NULL;
    for (size_t i = 0; i < cmd->n_options; ++i) {
        if (!pmopt_cli_is_option(&cmd->options[i])) {
            only = cmd->options[i].name;
            ++n;
        }
    }
    if (n == 0) {
        snprintf(buf, cap, "expected no argument");
        return;
    }
    if (n == 1) {
        snprintf(buf, cap, "more than one %s", only);
        return;
    }
    int w = snprintf(buf, cap, "more than");
    used = w > 0 ? (size_t)w : 0;
    for (size_t i = 0; i < cmd->n_options && used < cap; ++i) {
        if (!pmopt_cli_is_option(&cmd->options[i])) {
            w = snprintf(buf + used, cap - used, " %s", cmd->options[i].name);
            used += w > 0 ? (size_t)w : 0;
        }
    }
}
