/*
 * cli_doc.c -- the renderings of a command's option table
 * (cli_options.h): 'pmopt CMD --help' (filled to 79 columns), a man(7)
 * page of section 1 and a Markdown page, all three from the same walk over
 * the table: synopsis, description, arguments, options (each with its
 * range, choices and default, as the parser checks them), output, exit
 * status.  No date is written, so the same program gives the same bytes.
 */
#include <inttypes.h>
#include <string.h>

#include "cli_doc.h"
#include "pmo_version.h"

#define DOC_WIDTH 79
#define DOC_TAG_COLUMN 24 /* where an entry's text starts in the help */

typedef enum doc_style { DOC_HELP, DOC_MAN, DOC_MARKDOWN } doc_style;

typedef struct doc {
    FILE *fp;
    doc_style style;
} doc;

/* ---- text ---- */

/* Writes s[0, n) escaped for the style; 'line_start' says whether it
 * begins an output line (roff treats a leading '.' or '\'' as a request). */
static void put_text(const doc *d, const char *s, size_t n, bool line_start)
{
    for (size_t i = 0; i < n; ++i) {
        char c = s[i];
        if (d->style == DOC_MAN) {
            if (line_start && i == 0 && (c == '.' || c == '\'')) {
                fputs("\\&", d->fp);
            }
            if (c == '\\') {
                fputs("\\e", d->fp);
            } else if (c == '-') {
                fputs("\\-", d->fp);
            } else {
                fputc(c, d->fp);
            }
        } else if (d->style == DOC_MARKDOWN && strchr("\\`*[]<>|", c) != NULL) {
            fputc('\\', d->fp);
            fputc(c, d->fp);
        } else {
            fputc(c, d->fp);
        }
    }
}

static void put_str(const doc *d, const char *s, bool line_start)
{
    put_text(d, s, strlen(s), line_start);
}

/* Writes the word w[0, n) at column '*col' of the help, on a new line
 * after 'indent' blanks when it would pass DOC_WIDTH (a word is never
 * split: a synopsis word "[--cycle FILE.csv]" is one). */
static void fill_word(FILE *fp, const char *w, size_t n, size_t *col, size_t indent)
{
    if (*col > indent && *col + 1 + n > DOC_WIDTH) {
        fprintf(fp, "\n%*s", (int)indent, "");
        *col = indent;
    } else if (*col > indent) {
        fputc(' ', fp);
        *col += 1;
    } else if (*col < indent) {
        fprintf(fp, "%*s", (int)(indent - *col), "");
        *col = indent;
    }
    fwrite(w, 1, n, fp);
    *col += n;
}

/* The words of s[0, n) (split at blanks and newlines) through fill_word:
 * the help's filling (roff and Markdown fill by themselves). */
static void fill(FILE *fp, const char *s, size_t n, size_t *col, size_t indent)
{
    size_t i = 0;
    while (i < n) {
        while (i < n && (s[i] == ' ' || s[i] == '\n')) {
            ++i;
        }
        size_t j = i;
        while (j < n && s[j] != ' ' && s[j] != '\n') {
            ++j;
        }
        if (j > i) {
            fill_word(fp, s + i, j - i, col, indent);
        }
        i = j;
    }
}

/* true when every line of the paragraph starts with two blanks: kept as
 * it is. */
static bool preformatted(const char *s, size_t n)
{
    return n >= 2 && s[0] == ' ' && s[1] == ' ';
}

static void put_preformatted(const doc *d, const char *s, size_t n, size_t indent)
{
    if (d->style == DOC_MAN) {
        fputs(".PP\n.nf\n", d->fp);
    } else if (d->style == DOC_MARKDOWN) {
        fputs("```\n", d->fp);
    }
    size_t i = 0;
    while (i < n) {
        const char *nl = memchr(s + i, '\n', n - i);
        size_t end = nl != NULL ? (size_t)(nl - s) : n;
        if (d->style == DOC_HELP) {
            fprintf(d->fp, "%*s", (int)indent, "");
            fwrite(s + i, 1, end - i, d->fp);
        } else if (d->style == DOC_MAN) {
            put_text(d, s + i, end - i, true);
        } else {
            fwrite(s + i, 1, end - i, d->fp);
        }
        fputc('\n', d->fp);
        i = end + 1;
    }
    if (d->style == DOC_MAN) {
        fputs(".fi\n", d->fp);
    } else if (d->style == DOC_MARKDOWN) {
        fputs("```\n", d->fp);
    }
}

/* The paragraphs of 'text' (blank-line separated), each preceded by an
 * empty line in the help and Markdown (but the first one of an indented
 * section of the help, which follows its heading). */
static void put_paragraphs(const doc *d, const char *text, size_t indent)
{
    const char *p = text;
    bool first = true;
    while (*p != '\0') {
        bool blank = d->style != DOC_MAN && !(first && indent > 0);
        first = false;
        const char *end = strstr(p, "\n\n");
        size_t n = end != NULL ? (size_t)(end - p) : strlen(p);
        if (blank) {
            fputc('\n', d->fp);
        }
        if (preformatted(p, n)) {
            put_preformatted(d, p, n, indent);
        } else if (d->style == DOC_HELP) {
            size_t col = 0;
            fill(d->fp, p, n, &col, indent);
            fputc('\n', d->fp);
        } else {
            if (d->style == DOC_MAN) {
                fputs(".PP\n", d->fp);
            }
            for (size_t i = 0; i < n; ++i) {
                put_text(d, p[i] == '\n' ? " " : p + i, 1, i == 0);
            }
            fputc('\n', d->fp);
        }
        p = end != NULL ? end + 2 : p + n;
    }
}

static void put_heading(const doc *d, const char *title)
{
    if (d->style == DOC_HELP) {
        fprintf(d->fp, "\n%s:\n", title);
    } else if (d->style == DOC_MAN) {
        fputs(".SH ", d->fp);
        for (const char *c = title; *c != '\0'; ++c) {
            fputc(*c >= 'a' && *c <= 'z' ? *c - 'a' + 'A' : *c, d->fp);
        }
        fputc('\n', d->fp);
    } else {
        fprintf(d->fp, "\n## %s\n", title);
    }
}

/* ---- one entry ---- */

/* The default of 'o' as text, "" when none is shown. */
static void default_text(const pmopt_cli_option *o, const void *defaults, char *buf, size_t cap)
{
    buf[0] = '\0';
    if (o->default_text != NULL) {
        snprintf(buf, cap, "%s", o->default_text);
        return;
    }
    if (o->config_key != NULL) {
        const char *dot = strchr(o->config_key, '.');
        if (dot != NULL) {
            snprintf(buf, cap, "[%.*s] %s of CONFIG", (int)(dot - o->config_key), o->config_key,
                     dot + 1);
        }
        return;
    }
    if ((o->flags & PMOPT_OPT_DEFAULT) == 0u || defaults == NULL) {
        return;
    }
    const void *f = (const char *)defaults + o->offset;
    switch (o->type) {
    case PMOPT_OPT_SIZE:
        snprintf(buf, cap, "%zu", *(const size_t *)f);
        break;
    case PMOPT_OPT_INT:
        snprintf(buf, cap, "%" PRIu64, *(const uint64_t *)f);
        break;
    case PMOPT_OPT_DOUBLE:
        snprintf(buf, cap, "%g", *(const double *)f / (o->scale != 0.0 ? o->scale : 1.0));
        break;
    case PMOPT_OPT_RANGE:
        snprintf(buf, cap, "%g:%g", ((const double *)f)[0], ((const double *)f)[1]);
        break;
    case PMOPT_OPT_STRING:
    case PMOPT_OPT_PATH:
    case PMOPT_OPT_ENUM:
        if (*(const char *const *)f != NULL) {
            snprintf(buf, cap, "%s", *(const char *const *)f);
        }
        break;
    case PMOPT_OPT_FLAG:
    case PMOPT_OPT_FLAG_OFF:
    case PMOPT_OPT_LIST:
        break;
    }
}

/* Appends "; what" (or "what" when 'buf' is empty). */
static void note(char *buf, size_t cap, const char *what)
{
    size_t used = strlen(buf);
    if (what[0] != '\0' && used < cap) {
        snprintf(buf + used, cap - used, "%s%s", used > 0 ? "; " : "", what);
    }
}

/* What the parser checks of 'o', as one parenthesis' content: range or
 * choices, how often, required, default. */
static void notes_of(const pmopt_cli_option *o, const void *defaults, char *buf, size_t cap)
{
    pmopt_cli_option_view v;
    pmopt_cli_view(o, &v);
    char part[600];
    buf[0] = '\0';
    if (o->type == PMOPT_OPT_SIZE || o->type == PMOPT_OPT_INT) {
        snprintf(part, sizeof part, "%s%" PRIu64 " .. %" PRIu64,
                 (o->flags & PMOPT_OPT_EVEN) != 0u  ? "even, "
                 : (o->flags & PMOPT_OPT_ODD) != 0u ? "odd, "
                                                    : "",
                 v.min, v.max);
        note(buf, cap, part);
    } else if (o->type == PMOPT_OPT_DOUBLE || o->type == PMOPT_OPT_RANGE) {
        snprintf(part, sizeof part, "%s%g .. %g", o->type == PMOPT_OPT_RANGE ? "A < B, each " : "",
                 v.lo, v.hi);
        note(buf, cap, part);
    } else if (o->type == PMOPT_OPT_ENUM) {
        pmopt_cli_choice_text(o, part, sizeof part);
        note(buf, cap, part);
    }
    if (o->type == PMOPT_OPT_LIST || (o->flags & PMOPT_OPT_REPEAT) != 0u) {
        snprintf(part, sizeof part, "%s, at most %zu",
                 pmopt_cli_is_option(o) && o->type != PMOPT_OPT_LIST ? "repeatable"
                                                                      : "one or more",
                 v.count_max);
        note(buf, cap, part);
    } else if (!pmopt_cli_is_option(o) && (o->flags & PMOPT_OPT_REQUIRED) == 0u) {
        note(buf, cap, "optional");
    }
    if (pmopt_cli_is_option(o) && (o->flags & PMOPT_OPT_REQUIRED) != 0u) {
        note(buf, cap, "required");
    }
    if ((o->flags & PMOPT_OPT_ONCE) != 0u) {
        note(buf, cap, "at most once");
    }
    char dflt[400];
    default_text(o, defaults, dflt, sizeof dflt);
    if (dflt[0] != '\0') {
        snprintf(part, sizeof part, "default %s", dflt);
        note(buf, cap, part);
    }
}

/* true when the entry takes several words in one go: a list option, a
 * repeated positional. */
static bool takes_many(const pmopt_cli_option *o)
{
    return o->type == PMOPT_OPT_LIST ||
           (!pmopt_cli_is_option(o) && (o->flags & PMOPT_OPT_REPEAT) != 0u);
}

/* "--grid-bat N", "--cycles CYCLE.csv...", "CONFIG", "CYCLE.csv...". */
static void tag_of(const pmopt_cli_option *o, char *buf, size_t cap)
{
    char arg[160];
    pmopt_cli_arg_text(o, arg, sizeof arg);
    snprintf(buf, cap, "%s%s%s%s", o->name, arg[0] != '\0' ? " " : "", arg,
             takes_many(o) ? "..." : "");
}

static void put_entry(const doc *d, const pmopt_cli_option *o, const void *defaults)
{
    pmopt_cli_option_view v;
    pmopt_cli_view(o, &v);
    char tag[200], notes[1200];
    tag_of(o, tag, sizeof tag);
    notes_of(o, defaults, notes, sizeof notes);
    if (d->style == DOC_HELP) {
        size_t col = 2 + strlen(tag);
        fprintf(d->fp, "  %s", tag);
        if (col + 2 > DOC_TAG_COLUMN) {
            fprintf(d->fp, "\n%*s", DOC_TAG_COLUMN, "");
        } else {
            fprintf(d->fp, "%*s", (int)(DOC_TAG_COLUMN - col), "");
        }
        col = DOC_TAG_COLUMN;
        fill(d->fp, v.help, strlen(v.help), &col, DOC_TAG_COLUMN);
        if (notes[0] != '\0') {
            char paren[1300];
            snprintf(paren, sizeof paren, "(%s)", notes);
            fill(d->fp, paren, strlen(paren), &col, DOC_TAG_COLUMN);
        }
        fputc('\n', d->fp);
        return;
    }
    if (d->style == DOC_MAN) {
        fputs(pmopt_cli_is_option(o) ? ".TP\n\\fB" : ".TP\n\\fI", d->fp);
        put_str(d, o->name, false);
        fputs("\\fR", d->fp);
        char arg[160];
        pmopt_cli_arg_text(o, arg, sizeof arg);
        if (arg[0] != '\0') {
            fputs(" \\fI", d->fp);
            put_str(d, arg, false);
            fputs("\\fR", d->fp);
        }
        if (takes_many(o)) {
            fputs("...", d->fp);
        }
        fputc('\n', d->fp);
    } else {
        fprintf(d->fp, "- `%s`: ", tag);
    }
    put_str(d, v.help, true);
    if (notes[0] != '\0') {
        fputs(" (", d->fp);
        put_str(d, notes, false);
        fputc(')', d->fp);
    }
    fputc('\n', d->fp);
}

/* ---- synopsis ---- */

/* The synopsis' word for 'o': "CONFIG", "[CONFIG]", "CYCLE.csv...",
 * "--out DIR", "[--grid-bat N]", "[--set SECTION.KEY=VALUE]...",
 * "--params FILE [--params FILE]...". */
static void synopsis_word(const pmopt_cli_option *o, char *buf, size_t cap)
{
    char tag[200];
    bool opt = pmopt_cli_is_option(o);
    bool required = (o->flags & PMOPT_OPT_REQUIRED) != 0u;
    bool repeat = opt && (o->flags & PMOPT_OPT_REPEAT) != 0u;
    tag_of(o, tag, sizeof tag);
    if (repeat && required) {
        snprintf(buf, cap, "%s [%s]...", tag, tag);
    } else {
        snprintf(buf, cap, "%s%s%s%s", required ? "" : "[", tag, required ? "" : "]",
                 repeat ? "..." : "");
    }
}

static void put_synopsis(const doc *d, const pmopt_cli_command *cmd)
{
    char word[420];
    if (d->style == DOC_MAN) {
        fprintf(d->fp, ".SH SYNOPSIS\n\\fBpmopt %s\\fR", cmd->name);
        for (size_t i = 0; i < cmd->n_options; ++i) {
            synopsis_word(&cmd->options[i], word, sizeof word);
            fputc(' ', d->fp);
            put_str(d, word, false);
        }
        fputc('\n', d->fp);
        return;
    }
    if (d->style == DOC_MARKDOWN) {
        fputs("\n## Synopsis\n\n```\n", d->fp);
    }
    size_t col = 0;
    const char *lead = d->style == DOC_HELP ? "usage: pmopt " : "pmopt ";
    fprintf(d->fp, "%s%s", lead, cmd->name);
    size_t indent = strlen(lead) + strlen(cmd->name) + 1;
    col = indent - 1;
    for (size_t i = 0; i < cmd->n_options; ++i) {
        synopsis_word(&cmd->options[i], word, sizeof word);
        fill_word(d->fp, word, strlen(word), &col, indent);
    }
    fputc('\n', d->fp);
    if (d->style == DOC_MARKDOWN) {
        fputs("```\n", d->fp);
    }
}

/* ---- the page ---- */

static void put_entries(const doc *d, const pmopt_cli_command *cmd, const void *defaults,
                        bool options)
{
    bool any = false;
    for (size_t i = 0; i < cmd->n_options; ++i) {
        any = any || pmopt_cli_is_option(&cmd->options[i]) == options;
    }
    if (!any) {
        return;
    }
    put_heading(d, options ? "Options" : "Arguments");
    if (d->style == DOC_MARKDOWN) {
        fputc('\n', d->fp);
    }
    for (size_t i = 0; i < cmd->n_options; ++i) {
        if (pmopt_cli_is_option(&cmd->options[i]) == options) {
            put_entry(d, &cmd->options[i], defaults);
        }
    }
}

static bool put_page(const doc *d, const pmopt_cli_command *cmd, const void *defaults)
{
    if (d->style == DOC_MAN) {
        fprintf(d->fp, ".TH \"PMOPT-");
        for (const char *c = cmd->name; *c != '\0'; ++c) {
            fputc(*c >= 'a' && *c <= 'z' ? *c - 'a' + 'A' : *c, d->fp);
        }
        fprintf(d->fp, "\" 1 \"\" \"pmopt %s\" \"pmopt manual\"\n.SH NAME\npmopt\\-",
                PMOPT_VERSION);
        put_str(d, cmd->name, false);
        fputs(" \\- ", d->fp);
        put_str(d, cmd->summary, false);
        fputc('\n', d->fp);
    } else if (d->style == DOC_MARKDOWN) {
        fprintf(d->fp, "# pmopt %s\n\n", cmd->name);
        put_str(d, cmd->summary, true);
        fputc('\n', d->fp);
    }
    put_synopsis(d, cmd);
    if (d->style != DOC_HELP) {
        put_heading(d, "Description");
    }
    put_paragraphs(d, cmd->description, 0);
    put_entries(d, cmd, defaults, false);
    put_entries(d, cmd, defaults, true);
    if (cmd->output != NULL) {
        put_heading(d, "Output");
        put_paragraphs(d, cmd->output, d->style == DOC_HELP ? 2 : 0);
    }
    put_heading(d, "Exit status");
    put_paragraphs(d, cmd->exit_status, d->style == DOC_HELP ? 2 : 0);
    if (d->style == DOC_MAN) {
        fputs(".SH SEE ALSO\n\\fBpmopt\\fR(1)\n", d->fp);
    }
    return fflush(d->fp) == 0 && !ferror(d->fp);
}

bool pmopt_cli_help(FILE *fp, const pmopt_cli_command *cmd, const void *defaults)
{
    doc d = {fp, DOC_HELP};
    return put_page(&d, cmd, defaults);
}

bool pmopt_cli_man(FILE *fp, const pmopt_cli_command *cmd, const void *defaults)
{
    doc d = {fp, DOC_MAN};
    return put_page(&d, cmd, defaults);
}

bool pmopt_cli_markdown(FILE *fp, const pmopt_cli_command *cmd, const void *defaults)
{
    doc d = {fp, DOC_MARKDOWN};
    return put_page(&d, cmd, defaults);
}

/* ---- the program ---- */

static const char program_text[] =
    "Power management design for a fuel-cell / battery / supercapacitor vehicle after Moulik & "
    "Soeffker, Energies 2016: the plant and its closed loop, the offline NSGA-II tuning of the "
    "online controller, the choice of a Pareto point and the C header the embedded controller "
    "compiles.\n\n"
    "'pmopt COMMAND --help' describes each command; 'pmopt help --man COMMAND' and 'pmopt help "
    "--markdown COMMAND' write its manual page (roff) and its Markdown page.";

static const char program_exit[] = "0 success, 1 a check or a run failed, 2 bad input (one line "
                                   "on stderr: 'FILE:LINE: what is wrong (what was expected)', "
                                   "'--option: ...' or 'pmopt COMMAND: ...'; nothing written).";

static bool put_program(const doc *d, const pmopt_cli_command *const *cmds, size_t n)
{
    if (d->style == DOC_HELP) {
        fputs("usage: pmopt COMMAND [ARGS...]\n"
              "       pmopt COMMAND --help\n"
              "       pmopt --version\n",
              d->fp);
    } else if (d->style == DOC_MAN) {
        fprintf(d->fp, ".TH \"PMOPT\" 1 \"\" \"pmopt %s\" \"pmopt manual\"\n.SH NAME\npmopt "
                       "\\- power management design for a three-source hybrid vehicle\n"
                       ".SH SYNOPSIS\n\\fBpmopt\\fR \\fICOMMAND\\fR [\\fIARGS\\fR...]\n",
                PMOPT_VERSION);
    } else {
        fputs("# pmopt\n\n## Synopsis\n\n```\npmopt COMMAND [ARGS...]\npmopt COMMAND "
              "--help\npmopt --version\n```\n",
              d->fp);
    }
    if (d->style != DOC_HELP) {
        put_heading(d, "Description");
    }
    put_paragraphs(d, program_text, 0);
    put_heading(d, "Commands");
    if (d->style == DOC_MARKDOWN) {
        fputc('\n', d->fp);
    }
    for (size_t i = 0; i < n; ++i) {
        if (d->style == DOC_HELP) {
            size_t col = 2 + strlen(cmds[i]->name);
            fprintf(d->fp, "  %-12s", cmds[i]->name);
            col = col < 14 ? 14 : col;
            fputc(' ', d->fp);
            col += 1;
            fill(d->fp, cmds[i]->summary, strlen(cmds[i]->summary), &col, 15);
            fputc('\n', d->fp);
        } else if (d->style == DOC_MAN) {
            fprintf(d->fp, ".TP\n\\fBpmopt %s\\fR\n", cmds[i]->name);
            put_str(d, cmds[i]->summary, true);
            fprintf(d->fp, " (\\fBpmopt\\-%s\\fR(1))\n", cmds[i]->name);
        } else {
            fprintf(d->fp, "- [`pmopt %s`](pmopt-%s.md): ", cmds[i]->name, cmds[i]->name);
            put_str(d, cmds[i]->summary, false);
            fputc('\n', d->fp);
        }
    }
    put_heading(d, "Exit status");
    put_paragraphs(d, program_exit, d->style == DOC_HELP ? 2 : 0);
    return fflush(d->fp) == 0 && !ferror(d->fp);
}

bool pmopt_cli_program_help(FILE *fp, const pmopt_cli_command *const *cmds, size_t n)
{
    doc d = {fp, DOC_HELP};
    return put_program(&d, cmds, n);
}

bool pmopt_cli_program_man(FILE *fp, const pmopt_cli_command *const *cmds, size_t n)
{
    doc d = {fp, DOC_MAN};
    return put_program(&d, cmds, n);
}

bool pmopt_cli_program_markdown(FILE *fp, const pmopt_cli_command *const *cmds, size_t n)
{
    doc d = {fp, DOC_MARKDOWN};
    return put_program(&d, cmds, n);
}
