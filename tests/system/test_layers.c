/*
 * test_layers.c -- the dependency direction of the library, three ways:
 *   - the rooms of campaign/ (config -> runfiles -> sim -> report ->
 *     workflows, bottom to top): with a room's include path (the
 *     Makefile's INC_campaign_<room>) every header of its own room and of
 *     the rooms below it compiles, and every header of a room above it is
 *     not found -- an include from report/ into workflows/ (optimize.h) is
 *     a compile error;
 *   - the include graph of the sources of every layer (a module is foo.c
 *     with foo.h and foo_internal.h; an edge where a file of one module
 *     includes a header of another) has no circle;
 *   - the symbol graph of the library's objects (an edge where an object
 *     uses a symbol another defines, nm of $BUILD/libpmopt.a) has no circle:
 *     a report that calls back into its workflow is one.
 * The circles are found as the strongly connected components of Tarjan's
 * algorithm (R. Tarjan, "Depth-first search and linear graph algorithms",
 * SIAM J. Comput. 1(2), 1972), checked first on a graph with a known
 * circle.  The layers and include paths are the Makefile's (make
 * print-LAYERS, print-INC_...).
 */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include <dirent.h>
#include <stdio.h>

#include "test_util.h"

#define MAX_NODES 512
#define MAX_NAME 160
#define MAX_LAYERS 32

/* ---- a directed graph and its circles ---- */

typedef struct graph {
    size_t n;
    char name[MAX_NODES][MAX_NAME];
    bool edge[MAX_NODES][MAX_NODES];
    /* Tarjan's state */
    size_t index[MAX_NODES], low[MAX_NODES], stack[MAX_NODES], sp, next;
    bool visited[MAX_NODES], on_stack[MAX_NODES];
    size_t n_circles;
    char first_circle[4096];
} graph;

/* The node named 'name' (added when new). */
static size_t node_of(graph *g, const char *name)
{
    for (size_t i = 0; i < g->n; ++i) {
        if (strcmp(g->name[i], name) == 0) {
            return i;
        }
    }
    assert_true(g->n < MAX_NODES && strlen(name) < MAX_NAME);
    snprintf(g->name[g->n], MAX_NAME, "%s", name);
    return g->n++;
}

static void add_edge(graph *g, const char *from, const char *to)
{
    size_t a = node_of(g, from), b = node_of(g, to);
    if (a != b) {
        g->edge[a][b] = true;
    }
}

static void strong_connect(graph *g, size_t v)
{
    g->visited[v] = true;
    g->index[v] = g->low[v] = g->next++;
    g->stack[g->sp++] = v;
    g->on_stack[v] = true;
    for (size_t w = 0; w < g->n; ++w) {
        if (!g->edge[v][w]) {
            continue;
        }
        if (!g->visited[w]) {
            strong_connect(g, w);
            g->low[v] = g->low[w] < g->low[v] ? g->low[w] : g->low[v];
        } else if (g->on_stack[w]) {
            g->low[v] = g->index[w] < g->low[v] ? g->index[w] : g->low[v];
        }
    }
    if (g->low[v] != g->index[v]) {
        return;
    }
    /* v is the root of a component: pop it */
    size_t size = 0;
    char text[4096] = "";
    size_t len = 0;
    size_t w;
    do {
        w = g->stack[--g->sp];
        g->on_stack[w] = false;
        ++size;
        int k = snprintf(text + len, sizeof text - len, "%s%s", len > 0 ? " <-> " : "",
                         g->name[w]);
        if (k > 0 && (size_t)k < sizeof text - len) {
            len += (size_t)k;
        }
    } while (w != v);
    if (size > 1) {
        if (g->n_circles == 0) {
            snprintf(g->first_circle, sizeof g->first_circle, "%s", text);
        }
        ++g->n_circles;
    }
}

/* The number of circles (components of more than one node). */
static size_t circles(graph *g)
{
    g->sp = g->next = g->n_circles = 0;
    memset(g->visited, 0, sizeof g->visited);
    memset(g->on_stack, 0, sizeof g->on_stack);
    for (size_t v = 0; v < g->n; ++v) {
        if (!g->visited[v]) {
            strong_connect(g, v);
        }
    }
    return g->n_circles;
}

/* ---- the Makefile's layers ---- */

/* The value of the Makefile's variable VAR into buf (one line). */
static void make_var(const char *var, char *buf, size_t cap)
{
    char path[512];
    snprintf(path, sizeof path, "%s/test_layers.var", build_dir());
    assert_int_equal(sh("env -u MAKEFLAGS -u MAKELEVEL -u MFLAGS make -s --no-print-directory "
                        "print-%s > '%s'",
                        var, path),
                     0);
    read_into(path, buf, cap);
    buf[strcspn(buf, "\n")] = '\0';
    assert_true(buf[0] != '\0');
}

/* The Makefile's LAYERS, bottom to top, into layers[] (pointing into
 * text[2048]); their count. */
static size_t layers_of(char text[2048], char *layers[MAX_LAYERS])
{
    make_var("LAYERS", text, 2048);
    size_t n = 0;
    for (char *w = strtok(text, " "); w != NULL; w = strtok(NULL, " ")) {
        assert_true(n < MAX_LAYERS);
        layers[n++] = w;
    }
    return n;
}

/* The names of the .h files of directory 'dir' into names[cap]; their
 * count. */
static size_t headers_of(const char *dir, char names[][MAX_NAME], size_t cap)
{
    DIR *d = opendir(dir);
    assert_non_null(d);
    size_t n = 0;
    for (struct dirent *e = readdir(d); e != NULL; e = readdir(d)) {
        size_t l = strlen(e->d_name);
        if (l > 2 && strcmp(e->d_name + l - 2, ".h") == 0) {
            assert_true(n < cap && l < MAX_NAME);
            snprintf(names[n++], MAX_NAME, "%.*s", MAX_NAME - 1, e->d_name);
        }
    }
    closedir(d);
    return n;
}

/* 0 when a translation unit of 'text' compiles (syntax only, or with
 * 'preprocess' the preprocessor alone) with 'flags'; the compiler's
 * messages into $BUILD/test_layers.err. */
static int compile(const char *flags, const char *text, bool preprocess)
{
    char src[512], err[512];
    snprintf(src, sizeof src, "%s/test_layers.c", build_dir());
    snprintf(err, sizeof err, "%s/test_layers.err", build_dir());
    write_text(src, text);
    return sh("cc -std=c11 %s %s '%s' -o /dev/null 2> '%s'", preprocess ? "-E" : "-fsyntax-only",
              flags, src, err);
}

static bool last_error_says_not_found(void)
{
    char path[512], msg[8192];
    snprintf(path, sizeof path, "%s/test_layers.err", build_dir());
    read_into(path, msg, sizeof msg);
    return strstr(msg, "No such file or directory") != NULL;
}

/* ---- the tests ---- */

/* The circle finder on graphs whose answer is known. */
static void circle_finder(void **state)
{
    (void)state;
    graph *g = calloc(1, sizeof *g);
    assert_non_null(g);
    add_edge(g, "workflow", "report");
    add_edge(g, "report", "sim");
    add_edge(g, "workflow", "sim");
    add_edge(g, "sim", "config");
    assert_int_equal(circles(g), 0);
    add_edge(g, "report", "workflow"); /* a report calling back into its workflow */
    assert_int_equal(circles(g), 1);
    assert_non_null(strstr(g->first_circle, "report"));
    assert_non_null(strstr(g->first_circle, "workflow"));
    assert_null(strstr(g->first_circle, "sim"));
    add_edge(g, "config", "sim"); /* a second, separate one */
    assert_int_equal(circles(g), 2);
    free(g);
}

/* Each room of campaign/ sees its own headers and those below, and no
 * header above. */
static void rooms_see_only_below(void **state)
{
    (void)state;
    char layers_text[2048];
    char *layers[MAX_LAYERS];
    size_t n_layers = layers_of(layers_text, layers);
    const char *rooms[MAX_LAYERS];
    size_t n_rooms = 0;
    for (size_t i = 0; i < n_layers; ++i) {
        if (strncmp(layers[i], "campaign/", 9) == 0) {
            rooms[n_rooms++] = layers[i];
        }
    }
    assert_int_equal(n_rooms, 5);
    assert_string_equal(rooms[0], "campaign/config");
    assert_string_equal(rooms[3], "campaign/report");
    assert_string_equal(rooms[4], "campaign/workflows");
    static char hdr[MAX_LAYERS][64][MAX_NAME];
    size_t n_hdr[MAX_LAYERS];
    for (size_t j = 0; j < n_rooms; ++j) {
        n_hdr[j] = headers_of(rooms[j], hdr[j], 64);
        assert_true(n_hdr[j] > 0);
    }
    size_t n_ok = 0, n_refused = 0;
    for (size_t i = 0; i < n_rooms; ++i) {
        char var[128], flags[2048];
        snprintf(var, sizeof var, "INC_%s", rooms[i]);
        var[strlen("INC_campaign")] = '_';
        make_var(var, flags, sizeof flags);
        for (size_t j = 0; j < n_rooms; ++j) {
            if (j <= i) {
                /* all of room j's headers in one unit: they compile */
                char text[8192] = "";
                size_t len = 0;
                for (size_t k = 0; k < n_hdr[j]; ++k) {
                    len += (size_t)snprintf(text + len, sizeof text - len, "#include \"%s\"\n",
                                            hdr[j][k]);
                }
                if (compile(flags, text, false) != 0) {
                    sh("cat '%s/test_layers.err'", build_dir());
                    fail_msg("%s cannot include the headers of %s", rooms[i], rooms[j]);
                }
                n_ok += n_hdr[j];
                continue;
            }
            for (size_t k = 0; k < n_hdr[j]; ++k) {
                char text[256];
                snprintf(text, sizeof text, "#include \"%s\"\n", hdr[j][k]);
                if (compile(flags, text, true) == 0 || !last_error_says_not_found()) {
                    fail_msg("%s includes %s/%s (expected: not found, a room above)", rooms[i],
                             rooms[j], hdr[j][k]);
                }
                ++n_refused;
            }
        }
    }
    /* the case in point: a report reaching into its workflow */
    char flags[2048];
    make_var("INC_campaign_report", flags, sizeof flags);
    assert_int_not_equal(compile(flags, "#include \"optimize.h\"\n", true), 0);
    assert_true(last_error_says_not_found());
    assert_int_equal(compile(flags, "#include \"front.h\"\n#include \"optimize_report.h\"\n",
                             false),
                     0);
    printf("rooms: %zu includes seen, %zu refused\n", n_ok, n_refused);
}

/* The module of a file name: foo.c, foo.h and foo_internal.h are foo. */
static void module_of(const char *dir, const char *file, char *out, size_t cap)
{
    char base[MAX_NAME];
    snprintf(base, sizeof base, "%s", file);
    char *dot = strrchr(base, '.');
    if (dot != NULL) {
        *dot = '\0';
    }
    size_t l = strlen(base);
    if (l > 9 && strcmp(base + l - 9, "_internal") == 0) {
        base[l - 9] = '\0';
    }
    snprintf(out, cap, "%s/%s", dir, base);
}

static void include_graph_has_no_circle(void **state)
{
    (void)state;
    char layers_text[2048];
    char *layers[MAX_LAYERS];
    size_t n_layers = layers_of(layers_text, layers);
    /* every header's module, by its name (names are unique over the layers) */
    static char hname[MAX_NODES][MAX_NAME], hmod[MAX_NODES][MAX_NAME];
    size_t n_h = 0;
    for (size_t i = 0; i < n_layers; ++i) {
        char names[128][MAX_NAME];
        size_t n = headers_of(layers[i], names, 128);
        for (size_t k = 0; k < n; ++k) {
            for (size_t q = 0; q < n_h; ++q) {
                if (strcmp(hname[q], names[k]) == 0) {
                    fail_msg("%s/%s and %s: one name in two layers", layers[i], names[k],
                             hmod[q]);
                }
            }
            assert_true(n_h < MAX_NODES);
            snprintf(hname[n_h], MAX_NAME, "%s", names[k]);
            module_of(layers[i], names[k], hmod[n_h], MAX_NAME);
            ++n_h;
        }
    }
    graph *g = calloc(1, sizeof *g);
    assert_non_null(g);
    size_t n_files = 0, n_edges = 0;
    for (size_t i = 0; i < n_layers; ++i) {
        DIR *d = opendir(layers[i]);
        assert_non_null(d);
        for (struct dirent *e = readdir(d); e != NULL; e = readdir(d)) {
            size_t l = strlen(e->d_name);
            if (l < 3 || (strcmp(e->d_name + l - 2, ".c") != 0 &&
                          strcmp(e->d_name + l - 2, ".h") != 0)) {
                continue;
            }
            char path[600], from[MAX_NAME * 2];
            snprintf(path, sizeof path, "%s/%s", layers[i], e->d_name);
            module_of(layers[i], e->d_name, from, sizeof from);
            (void)node_of(g, from);
            char *text = read_text(path, NULL);
            assert_non_null(text);
            ++n_files;
            for (char *p = text; (p = strstr(p, "#include \"")) != NULL;) {
                p += strlen("#include \"");
                char inc[MAX_NAME];
                size_t k = 0;
                while (p[k] != '"' && p[k] != '\0' && k + 1 < sizeof inc) {
                    inc[k] = p[k];
                    ++k;
                }
                inc[k] = '\0';
                const char *slash = strrchr(inc, '/');
                const char *name = slash != NULL ? slash + 1 : inc;
                for (size_t q = 0; q < n_h; ++q) {
                    if (strcmp(hname[q], name) == 0 && strcmp(hmod[q], from) != 0) {
                        add_edge(g, from, hmod[q]);
                        ++n_edges;
                    }
                }
            }
            free(text);
        }
        closedir(d);
    }
    size_t n = circles(g);
    if (n > 0) {
        fail_msg("%zu circle(s) in the include graph, the first: %s", n, g->first_circle);
    }
    printf("include graph: %zu files, %zu modules, %zu includes between modules, no circle\n",
           n_files, g->n, n_edges);
    assert_true(n_files > 100 && n_edges > 100);
    free(g);
}

/* A symbol of an object of the library: defined there, or used (U). */
typedef struct sym {
    char member[MAX_NAME];
    char name[MAX_NAME];
    bool defined;
} sym;

static int sym_cmp(const void *a, const void *b)
{
    return strcmp(((const sym *)a)->name, ((const sym *)b)->name);
}

/* One line of 'nm -A LIB': "LIB:MEMBER.o:ADDR TYPE NAME" or
 * "LIB:MEMBER.o:  U NAME"; false for another line or another type. */
static bool parse_nm_line(const char *line, sym *out)
{
    const char *a = strchr(line, ':');
    const char *b = a != NULL ? strchr(a + 1, ':') : NULL;
    if (b == NULL) {
        return false;
    }
    char copy[512], *fields[3], *save = NULL;
    size_t nf = 0;
    snprintf(copy, sizeof copy, "%s", b + 1);
    for (char *w = strtok_r(copy, " ", &save); w != NULL && nf < 3;
         w = strtok_r(NULL, " ", &save)) {
        fields[nf++] = w;
    }
    if (nf < 2) {
        return false;
    }
    char type = fields[nf - 2][0];
    out->defined = strchr("TDBRCVW", type) != NULL;
    if (!out->defined && type != 'U') {
        return false;
    }
    snprintf(out->member, MAX_NAME, "%.*s", (int)(b - a - 1), a + 1);
    snprintf(out->name, MAX_NAME, "%s", fields[nf - 1]);
    return true;
}

static void symbol_graph_has_no_circle(void **state)
{
    (void)state;
    char nm_path[512];
    snprintf(nm_path, sizeof nm_path, "%s/test_layers.nm", build_dir());
    assert_int_equal(sh("nm -A '%s/libpmopt.a' > '%s' 2>/dev/null", build_dir(), nm_path), 0);
    char *text = read_text(nm_path, NULL);
    assert_non_null(text);
    size_t cap = 1 << 14, n = 0, n_def = 0;
    sym *s = malloc(cap * sizeof *s);
    assert_non_null(s);
    graph *g = calloc(1, sizeof *g);
    assert_non_null(g);
    for (char *line = strtok(text, "\n"); line != NULL; line = strtok(NULL, "\n")) {
        if (n == cap) {
            cap *= 2;
            sym *bigger = realloc(s, cap * sizeof *s);
            assert_non_null(bigger);
            s = bigger;
        }
        if (parse_nm_line(line, &s[n])) {
            (void)node_of(g, s[n].member);
            n_def += s[n].defined;
            ++n;
        }
    }
    free(text);
    /* the definitions sorted by name, for the uses to find them */
    sym *defs = malloc((n_def > 0 ? n_def : 1) * sizeof *defs);
    assert_non_null(defs);
    for (size_t i = 0, k = 0; i < n; ++i) {
        if (s[i].defined) {
            defs[k++] = s[i];
        }
    }
    qsort(defs, n_def, sizeof *defs, sym_cmp);
    size_t n_edges = 0;
    for (size_t i = 0; i < n; ++i) {
        const sym *d = s[i].defined ? NULL : bsearch(&s[i], defs, n_def, sizeof *defs, sym_cmp);
        if (d != NULL && strcmp(d->member, s[i].member) != 0) {
            add_edge(g, s[i].member, d->member);
            ++n_edges;
        }
    }
    size_t nc = circles(g);
    if (nc > 0) {
        fail_msg("%zu circle(s) among the library's objects, the first: %s", nc, g->first_circle);
    }
    printf("symbol graph: %zu objects, %zu uses between them, no circle\n", g->n, n_edges);
    assert_true(g->n > 50 && n_edges > 100);
    free(defs);
    free(g);
    free(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(circle_finder),
        cmocka_unit_test(rooms_see_only_below),
        cmocka_unit_test(include_graph_has_no_circle),
        cmocka_unit_test(symbol_graph_has_no_circle),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
