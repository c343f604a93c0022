/*
 * test_cli_options.c -- the one option parser of the pmopt commands and
 * its renderings (cli/cli_options.h):
 *   1. a test table with every type: each value read back equals the
 *      number its text spells (a closed form), the ranges' ends are
 *      accepted and the values just past them refused, repeatable options
 *      keep their order, a list option takes the words up to the next
 *      option, and every refusal is one line of the documented form;
 *   2. every real command's table is well formed: names unique, positionals
 *      first, every configuration key it names is in the configuration's
 *      key table (config.h) and of the option's type, every default shown
 *      lies in the option's range, the texts are ASCII;
 *   3. the budget options take their ranges from the configuration's key
 *      table: [optimize] pop's maximum is accepted, the next even number
 *      refused, for both commands that take it;
 *   4. every command's help names each of its options, fits 79 columns,
 *      and its man page passes groff -ww without a warning (skipped
 *      without groff); the Markdown page names each option.
 */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include <fcntl.h>
#include <inttypes.h>
#include <unistd.h>

#include "cli_options.h"
#include "cli_doc.h"
#include "cli_parse.h"
#include "cmds.h"
#include "config.h"
#include "test_util.h"

/* ---- 1. a table with every type ---- */

typedef struct t_args {
    const char *config;
    pmopt_cli_list cycles;   /* a repeated positional */
    bool flag, on;
    size_t size, odd;
    uint64_t seed;
    double x_J, window[2];
    const char *out, *name, *kind, *once;
    bool has_size;
    pmopt_cli_list sets, items;
} t_args;

static const char *const t_kinds[] = {"fast", "dynamic", NULL};

static const pmopt_cli_option t_table[] = {
    {.name = "CONFIG", .type = PMOPT_OPT_PATH, .flags = PMOPT_OPT_REQUIRED,
     .offset = offsetof(t_args, config), .help = "the configuration file"},
    {.name = "CYCLE.csv", .type = PMOPT_OPT_PATH, .flags = PMOPT_OPT_REPEAT,
     .offset = offsetof(t_args, cycles), .max = 3, .help = "a cycle"},
    {.name = "--flag", .type = PMOPT_OPT_FLAG, .offset = offsetof(t_args, flag), .help = "a flag"},
    {.name = "--no-on", .type = PMOPT_OPT_FLAG_OFF, .offset = offsetof(t_args, on),
     .help = "clears"},
    {.name = "--size", .arg = "N", .type = PMOPT_OPT_SIZE,
     .flags = PMOPT_OPT_EVEN | PMOPT_OPT_GIVEN,
     .offset = offsetof(t_args, size), .given_offset = offsetof(t_args, has_size), .min = 4,
     .max = 100, .help = "an even size"},
    {.name = "--odd", .arg = "L", .type = PMOPT_OPT_SIZE, .flags = PMOPT_OPT_ODD,
     .offset = offsetof(t_args, odd), .min = 3, .max = 9, .help = "an odd size"},
    {.name = "--seed", .arg = "S", .type = PMOPT_OPT_INT, .offset = offsetof(t_args, seed),
     .max = UINT64_MAX, .help = "a seed"},
    {.name = "--x-kJ", .arg = "E", .type = PMOPT_OPT_DOUBLE, .offset = offsetof(t_args, x_J),
     .lo = -2.5, .hi = 7.0, .scale = 1000.0, .help = "kJ into J"},
    {.name = "--window", .arg = "T0:T1", .type = PMOPT_OPT_RANGE,
     .offset = offsetof(t_args, window), .lo = 0.0, .hi = 100.0, .help = "a window"},
    {.name = "--out", .arg = "DIR", .type = PMOPT_OPT_PATH, .flags = PMOPT_OPT_REQUIRED,
     .offset = offsetof(t_args, out), .help = "out"},
    {.name = "--name", .arg = "TEXT", .type = PMOPT_OPT_STRING, .offset = offsetof(t_args, name),
     .help = "any text"},
    {.name = "--kind", .type = PMOPT_OPT_ENUM, .flags = PMOPT_OPT_ANYCASE,
     .offset = offsetof(t_args, kind), .choices = t_kinds, .help = "a choice"},
    {.name = "--once", .arg = "R", .type = PMOPT_OPT_STRING, .flags = PMOPT_OPT_ONCE,
     .offset = offsetof(t_args, once), .help = "once"},
    {.name = "--set", .arg = "S.K=V", .type = PMOPT_OPT_STRING, .flags = PMOPT_OPT_REPEAT,
     .offset = offsetof(t_args, sets), .max = 2, .help = "repeatable"},
    {.name = "--items", .arg = "ITEM", .type = PMOPT_OPT_LIST, .offset = offsetof(t_args, items),
     .max = 4, .help = "a list"},
};

static int t_run(void *p)
{
    (void)p;
    return 0;
}

static const pmopt_cli_command t_cmd = {
    .name = "t",
    .summary = "the test command",
    .options = t_table,
    .n_options = sizeof t_table / sizeof t_table[0],
    .description = "A test.",
    .exit_status = "0 ok.",
    .args_size = sizeof(t_args),
    .run = t_run,
};

#define ERR_CAP 4096

/* Parses the words of 'line' (blank-separated) into 'a' (zeroed, 'on'
 * true), the message on stderr into 'err'; returns the parser's status. */
static int parse_line(const char *line, t_args *a, char *err)
{
    static char buf[2048];
    char *argv[64];
    int argc = 0;
    snprintf(buf, sizeof buf, "t %s", line);
    for (char *w = strtok(buf, " "); w != NULL && argc < 63; w = strtok(NULL, " ")) {
        argv[argc++] = w;
    }
    argv[argc] = NULL;
    memset(a, 0, sizeof *a);
    a->on = true;
    char path[512];
    snprintf(path, sizeof path, "%s/test_cli_options.%ld.err", build_dir(), (long)getpid());
    fflush(stderr);
    int saved = dup(2);
    int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    assert_true(saved >= 0 && fd >= 0);
    dup2(fd, 2);
    close(fd);
    int rc = pmopt_cli_parse(&t_cmd, argc, argv, a);
    fflush(stderr);
    dup2(saved, 2);
    close(saved);
    read_into(path, err, ERR_CAP);
    remove(path);
    return rc;
}

static void values_are_what_their_text_says(void **state)
{
    (void)state;
    static t_args a;
    static char err[ERR_CAP];
    assert_int_equal(parse_line("c.ini a.csv --flag --no-on --size 100 --odd=9 --seed "
                                "18446744073709551615 --x-kJ -2.5 --window 0:100 --out d b.csv "
                                "--name= --kind DYNAMIC --set a.b=1 --set=c.d=2 --items i j k "
                                "--once r c.csv",
                                &a, err),
                     0);
    assert_string_equal(err, "");
    assert_string_equal(a.config, "c.ini");
    assert_int_equal(a.cycles.n, 3);
    assert_string_equal(a.cycles.v[0], "a.csv");
    assert_string_equal(a.cycles.v[1], "b.csv");
    assert_string_equal(a.cycles.v[2], "c.csv");
    assert_true(a.flag);
    assert_false(a.on);
    assert_int_equal(a.size, 100);
    assert_true(a.has_size);
    assert_int_equal(a.odd, 9);
    assert_true(a.seed == UINT64_MAX);
    assert_true(a.x_J == -2500.0);
    assert_true(a.window[0] == 0.0 && a.window[1] == 100.0);
    assert_string_equal(a.out, "d");
    assert_string_equal(a.name, "");
    assert_string_equal(a.kind, "DYNAMIC");
    assert_int_equal(a.sets.n, 2);
    assert_string_equal(a.sets.v[0], "a.b=1");
    assert_string_equal(a.sets.v[1], "c.d=2");
    assert_int_equal(a.items.n, 3);
    assert_string_equal(a.items.v[2], "k");
    assert_string_equal(a.once, "r");
    /* the last of a plain option wins; the other ends of the ranges */
    assert_int_equal(parse_line("c --out d --size 8 --size 4 --odd 3 --x-kJ 7 --seed 0", &a, err),
                     0);
    assert_int_equal(a.size, 4);
    assert_int_equal(a.odd, 3);
    assert_true(a.x_J == 7000.0);
    assert_true(a.seed == 0);
    assert_false(a.flag);
    assert_true(a.on);
    /* "-" alone is a word, not an option */
    assert_int_equal(parse_line("- --out -", &a, err), 0);
    assert_string_equal(a.config, "-");
    assert_string_equal(a.out, "-");
}

typedef struct refusal {
    const char *line;
    const char *message; /* the whole line on stderr, without its newline */
} refusal;

static void refusals_are_one_line_of_the_documented_form(void **state)
{
    (void)state;
    static const refusal cases[] = {
        {"c --out d --size 102", "--size: 102 out of range (expected 4 .. 100)"},
        {"c --out d --size 2", "--size: 2 out of range (expected 4 .. 100)"},
        {"c --out d --size 7", "--size: 7 is odd (expected an even number in 4 .. 100)"},
        {"c --out d --odd 4", "--odd: 4 is even (expected an odd number in 3 .. 9)"},
        {"c --out d --size 1e2", "--size: '1e2' is not an integer (expected 4 .. 100)"},
        {"c --out d --seed 18446744073709551616",
         "--seed: 18446744073709551616 out of range (expected 0 .. 18446744073709551615)"},
        {"c --out d --x-kJ 7.0001", "--x-kJ: 7.0001 out of range (expected -2.5 .. 7)"},
        {"c --out d --x-kJ nan", "--x-kJ: 'nan' is not a number (expected -2.5 .. 7)"},
        {"c --out d --window 5:5", "--window: '5:5' (expected A < B)"},
        {"c --out d --window 5", "--window: '5' (expected A:B, e.g. 820:1144)"},
        {"c --out d --kind slow", "--kind: 'slow' (expected fast or dynamic)"},
        {"c --out=", "--out: an empty name (expected DIR)"},
        {"c --out d --set a --set b --set c", "--set: more than 2 given (expected at most 2)"},
        {"c x y z w --out d", "CYCLE.csv: more than 3 given (expected at most 3)"},
        {"c --out d --items", "pmopt t: --items needs ITEM... (try 'pmopt t --help')"},
        {"c --out d --items --flag", "pmopt t: --items needs ITEM... (try 'pmopt t --help')"},
        {"c --out d --once a --once b", "pmopt t: --once given twice (try 'pmopt t --help')"},
        {"c --out d --flag=1",
         "pmopt t: --flag takes no value ('--flag=1') (try 'pmopt t --help')"},
        {"c --out d --frob", "pmopt t: unknown option '--frob' (try 'pmopt t --help')"},
        {"c --out d --fla", "pmopt t: unknown option '--fla' (try 'pmopt t --help')"},
        {"c --out", "pmopt t: --out needs DIR (try 'pmopt t --help')"},
        {"c --kind", "pmopt t: --kind needs fast|dynamic (try 'pmopt t --help')"},
        {"c", "pmopt t: --out DIR is required (try 'pmopt t --help')"},
        {"--out d", "pmopt t: missing CONFIG, the configuration file (try 'pmopt t --help')"},
    };
    static t_args a;
    static char err[ERR_CAP];
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        int rc = parse_line(cases[i].line, &a, err);
        char want[1024];
        snprintf(want, sizeof want, "%s\n", cases[i].message);
        if (rc != 2 || strcmp(err, want) != 0) {
            fail_msg("'%s': rc %d, stderr '%s' (expected 2 and '%s')", cases[i].line, rc, err,
                     cases[i].message);
        }
    }
}

/* ---- 2. every command's table ---- */

static bool ascii(const char *s)
{
    for (; s != NULL && *s != '\0'; ++s) {
        if ((unsigned char)*s > 0x7e || ((unsigned char)*s < 0x20 && *s != '\n')) {
            return false;
        }
    }
    return true;
}

/* The configuration key entry 'o' refers to (asserted to exist). */
static const cfg_key *key_of(const pmopt_cli_option *o)
{
    char section[64];
    const char *dot = strchr(o->config_key, '.');
    assert_non_null(dot);
    snprintf(section, sizeof section, "%.*s", (int)(dot - o->config_key), o->config_key);
    const cfg_key *k = pmopt_config_key(section, dot + 1);
    if (k == NULL) {
        fail_msg("%s: config key '%s' is not in the configuration's key table", o->name,
                 o->config_key);
    }
    return k;
}

/* The default of a numeric option lies in its range. */
static void default_in_range(const pmopt_cli_command *cmd, const pmopt_cli_option *o,
                             const void *args)
{
    pmopt_cli_option_view v;
    pmopt_cli_view(o, &v);
    const char *f = (const char *)args + o->offset;
    if (o->type == PMOPT_OPT_SIZE) {
        size_t x = *(const size_t *)(const void *)f;
        if (x < v.min || x > v.max) {
            fail_msg("%s %s: default %zu outside %" PRIu64 " .. %" PRIu64, cmd->name, o->name, x,
                     v.min, v.max);
        }
    } else if (o->type == PMOPT_OPT_DOUBLE) {
        double x = *(const double *)(const void *)f / (o->scale != 0.0 ? o->scale : 1.0);
        if (!(x >= v.lo && x <= v.hi)) {
            fail_msg("%s %s: default %g outside %g .. %g", cmd->name, o->name, x, v.lo, v.hi);
        }
    }
}

static void check_entry(const pmopt_cli_command *cmd, size_t i, const void *args)
{
    const pmopt_cli_option *o = &cmd->options[i];
    bool opt = o->name[0] == '-';
    if (opt && strncmp(o->name, "--", 2) != 0) {
        fail_msg("%s: option '%s' does not start with --", cmd->name, o->name);
    }
    if (!opt && i > 0 && cmd->options[i - 1].name[0] == '-') {
        fail_msg("%s: positional %s after an option (positionals come first)", cmd->name, o->name);
    }
    if (!opt && i > 0 && (cmd->options[i - 1].flags & PMOPT_OPT_REPEAT) != 0u) {
        fail_msg("%s: %s after a repeated positional", cmd->name, o->name);
    }
    for (size_t j = 0; j < i; ++j) {
        if (strcmp(cmd->options[j].name, o->name) == 0) {
            fail_msg("%s: %s listed twice", cmd->name, o->name);
        }
    }
    pmopt_cli_option_view v;
    pmopt_cli_view(o, &v);
    if (v.help[0] == '\0' || !ascii(v.help) || !ascii(o->default_text) || !ascii(o->arg)) {
        fail_msg("%s %s: empty or non-ASCII help", cmd->name, o->name);
    }
    if (o->type == PMOPT_OPT_ENUM && pmopt_cli_choice_count(o) == 0) {
        fail_msg("%s %s: an enum without choices", cmd->name, o->name);
    }
    if (o->config_key != NULL) {
        const cfg_key *k = key_of(o);
        bool same_type = (o->type == PMOPT_OPT_SIZE && k->type == CFG_SIZE) ||
                         (o->type == PMOPT_OPT_DOUBLE && k->type == CFG_DOUBLE);
        if (!same_type) {
            fail_msg("%s %s: not of the type of [%s]", cmd->name, o->name, o->config_key);
        }
    }
    if ((o->flags & PMOPT_OPT_DEFAULT) != 0u) {
        default_in_range(cmd, o, args);
    }
}

static void every_table_is_well_formed(void **state)
{
    (void)state;
    size_t n = 0;
    const pmopt_cli_command *const *cmds = pmopt_cli_commands(&n);
    assert_true(n >= 15);
    for (size_t c = 0; c < n; ++c) {
        const pmopt_cli_command *cmd = cmds[c];
        assert_ptr_equal(pmopt_cli_command_find(cmd->name), cmd);
        assert_true(cmd->n_options <= PMOPT_CLI_MAX_OPTIONS);
        assert_true(ascii(cmd->summary) && ascii(cmd->description) && ascii(cmd->output) &&
                    ascii(cmd->exit_status));
        void *args = calloc(1, cmd->args_size);
        assert_non_null(args);
        if (cmd->init != NULL) {
            cmd->init(args);
        }
        for (size_t i = 0; i < cmd->n_options; ++i) {
            check_entry(cmd, i, args);
        }
        free(args);
    }
}

/* ---- 3. the budget ranges are the configuration's ---- */

static void budget_ranges_are_the_config_keys(void **state)
{
    (void)state;
    const cfg_key *pop = pmopt_config_key("optimize", "pop");
    const cfg_key *gen = pmopt_config_key("optimize", "generations");
    assert_non_null(pop);
    assert_non_null(gen);
    assert_true(pop->type == CFG_SIZE && gen->type == CFG_SIZE);
    assert_null(pmopt_config_key("optimize", "no_such_key"));
    assert_null(pmopt_config_key("no_such_section", "pop"));
    const char *names[] = {"optimize", "sweep"};
    for (size_t c = 0; c < 2; ++c) {
        const pmopt_cli_command *cmd = pmopt_cli_command_find(names[c]);
        assert_non_null(cmd);
        const pmopt_cli_option *o = pmopt_cli_find(cmd, "--pop");
        const pmopt_cli_option *g = pmopt_cli_find(cmd, "--generations");
        assert_non_null(o);
        assert_non_null(g);
        pmopt_cli_option_view v, w;
        pmopt_cli_view(o, &v);
        pmopt_cli_view(g, &w);
        assert_true((double)v.min == pop->min && (double)v.max == pop->max);
        assert_true((double)w.min == gen->min && (double)w.max == gen->max);
        /* the parser applies them: the maximum is taken, the next even number is not */
        void *args = calloc(1, cmd->args_size);
        assert_non_null(args);
        char max_s[32], over_s[32];
        snprintf(max_s, sizeof max_s, "%.0f", pop->max);
        snprintf(over_s, sizeof over_s, "%.0f", pop->max + 2.0);
        char *ok_argv[] = {(char *)"x", (char *)"c.ini", (char *)"--out", (char *)"d",
                           (char *)"--sc-parallel", (char *)"1", (char *)"--pop", max_s, NULL};
        char *bad_argv[] = {(char *)"x", (char *)"c.ini", (char *)"--out", (char *)"d",
                            (char *)"--sc-parallel", (char *)"1", (char *)"--pop", over_s, NULL};
        int skip = c == 0 ? 2 : 0; /* optimize has no --sc-parallel */
        if (skip > 0) {
            ok_argv[4] = ok_argv[6];
            ok_argv[5] = ok_argv[7];
            ok_argv[6] = NULL;
            bad_argv[4] = bad_argv[6];
            bad_argv[5] = bad_argv[7];
            bad_argv[6] = NULL;
        }
        assert_int_equal(pmopt_cli_parse(cmd, 8 - skip, ok_argv, args), 0);
        fflush(stderr);
        int saved = dup(2);
        int fd = open("/dev/null", O_WRONLY);
        dup2(fd, 2);
        close(fd);
        int rc = pmopt_cli_parse(cmd, 8 - skip, bad_argv, args);
        fflush(stderr);
        dup2(saved, 2);
        close(saved);
        assert_int_equal(rc, 2);
        free(args);
    }
}

/* ---- 4. the renderings ---- */

/* The page of 'cmd' in 'form' (0 help, 1 man, 2 markdown) into 'path'. */
static void render(const pmopt_cli_command *cmd, int form, const char *path)
{
    FILE *fp = fopen(path, "w");
    assert_non_null(fp);
    void *args = calloc(1, cmd->args_size);
    assert_non_null(args);
    if (cmd->init != NULL) {
        cmd->init(args);
    }
    bool ok = form == 0   ? pmopt_cli_help(fp, cmd, args)
              : form == 1 ? pmopt_cli_man(fp, cmd, args)
                          : pmopt_cli_markdown(fp, cmd, args);
    free(args);
    assert_true(ok);
    assert_int_equal(fclose(fp), 0);
}

/* 'name' as the man page writes it (each '-' as "\-"). */
static void man_name(const char *name, char *buf, size_t cap)
{
    size_t o = 0;
    for (const char *c = name; *c != '\0' && o + 3 < cap; ++c) {
        if (*c == '-') {
            buf[o++] = '\\';
        }
        buf[o++] = *c;
    }
    buf[o] = '\0';
}

static void pages_name_every_option(void **state)
{
    (void)state;
    size_t n = 0;
    const pmopt_cli_command *const *cmds = pmopt_cli_commands(&n);
    bool groff = have_tool("groff");
    char path[3][512];
    for (int form = 0; form < 3; ++form) {
        snprintf(path[form], sizeof path[form], "%s/test_cli_options.%ld.page%d", build_dir(),
                 (long)getpid(), form);
    }
    static char text[3][TEST_OUT_CAP];
    for (size_t c = 0; c < n; ++c) {
        for (int form = 0; form < 3; ++form) {
            render(cmds[c], form, path[form]);
            read_into(path[form], text[form], sizeof text[form]);
            assert_true(strlen(text[form]) < sizeof text[form] - 1);
        }
        if (groff) {
            static char w[4096];
            char warn[600];
            snprintf(warn, sizeof warn, "%s.warn", path[1]);
            assert_int_equal(sh("groff -man -Tutf8 -ww -z '%s' 2> '%s'", path[1], warn), 0);
            read_into(warn, w, sizeof w);
            remove(warn);
            if (w[0] != '\0') {
                fail_msg("pmopt %s: groff: %s", cmds[c]->name, w);
            }
        }
        for (size_t i = 0; i < cmds[c]->n_options; ++i) {
            const char *name = cmds[c]->options[i].name;
            char m[128];
            man_name(name, m, sizeof m);
            if (strstr(text[0], name) == NULL || strstr(text[1], m) == NULL ||
                strstr(text[2], name) == NULL) {
                fail_msg("pmopt %s: %s missing from a page", cmds[c]->name, name);
            }
        }
        /* the help fits 79 columns */
        const char *line = text[0];
        while (*line != '\0') {
            const char *nl = strchr(line, '\n');
            size_t len = nl != NULL ? (size_t)(nl - line) : strlen(line);
            if (len > 79) {
                fail_msg("pmopt %s --help: a line of %zu columns: '%.*s'", cmds[c]->name, len,
                         (int)len, line);
            }
            line += len + (nl != NULL);
        }
        char head[64];
        snprintf(head, sizeof head, "usage: pmopt %s ", cmds[c]->name);
        assert_true(strncmp(text[0], head, strlen(head)) == 0);
    }
    for (int form = 0; form < 3; ++form) {
        remove(path[form]);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(values_are_what_their_text_says),
        cmocka_unit_test(refusals_are_one_line_of_the_documented_form),
        cmocka_unit_test(every_table_is_well_formed),
        cmocka_unit_test(budget_ranges_are_the_config_keys),
        cmocka_unit_test(pages_name_every_option),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
