/*
 * test_cli_pick.c -- 'pmopt pick' through the program: whole runs go through $PMOPT (default
 * build/pmopt) in RUN directories written under $BUILD: the parameter file
 * read back with pmopt_params_read equals the row's variables bit for bit
 * (values that need 17 digits), the same pick gives the same bytes, and bad
 * input exits 2 with one line on stderr and writes nothing.
 */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "front_io.h"
#include "params_io.h"
#include "pick.h"
#include "pm.h"
#include "test_util.h"

#define CAP 8192

static struct {
    char dir[512];
    char pmopt[512];
} ctx;

typedef struct result {
    int rc;
    char out[CAP];
    char err[CAP];
} result;

/* Runs "$PMOPT pick ARGS" and captures the exit status, stdout and stderr. */
static void pick(result *r, const char *fmt, ...)
{
    char args[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(args, sizeof args, fmt, ap);
    va_end(ap);
    int st = sh("%s pick %s >'%s/stdout' 2>'%s/stderr'", ctx.pmopt, args, ctx.dir, ctx.dir);
    assert_true(st >= 0);
    r->rc = st;
    char path[700];
    snprintf(path, sizeof path, "%s/stdout", ctx.dir);
    read_into(path, r->out, sizeof r->out);
    snprintf(path, sizeof path, "%s/stderr", ctx.dir);
    read_into(path, r->err, sizeof r->err);
}

/* ---- whole runs through $PMOPT ---- */

typedef struct run_row {
    size_t row;
    double f1, f2, dyn1, dyn2;
    double x[DESIGN_N_VEC];
} run_row;

typedef struct run_opts {
    const char *omit; /* header column to leave out */
    size_t bad_row;   /* this row gets b_min > b_max (SIZE_MAX: none) */
    bool short_line;  /* the second data row loses its last field */
} run_opts;

/* Variables of row k: the non-optimal set, each moved k + 1 + i % 3 ulps
 * toward zero, so that most need all 17 significant digits. */
static void row_vars(size_t k, double x[DESIGN_N_VEC])
{
    design p;
    design_nonoptimal(&p);
    design_to_vector(&p, x);
    for (size_t i = 0; i < DESIGN_N_VEC; ++i) {
        for (size_t s = 0; s < k + 1 + i % 3; ++s) {
            x[i] = nextafter(x[i], 0.0);
        }
    }
}

static void write_front(const char *path, const run_row *rows, size_t n, const run_opts *o)
{
    FILE *fp = fopen(path, "w");
    assert_non_null(fp);
    fprintf(fp, "row");
    for (size_t i = 0; i < DESIGN_N_VEC; ++i) {
        if (o->omit == NULL || strcmp(o->omit, design_field_name(i)) != 0) {
            fprintf(fp, ",%s", design_field_name(i));
        }
    }
    static const char *const tail[] = {"f1_j_fc_kJ", "f2_penalty", "g_unmet_J", "dyn_f1_j_fc_kJ",
                                       "dyn_f2_penalty"};
    for (size_t c = 0; c < 5; ++c) {
        if (o->omit == NULL || strcmp(o->omit, tail[c]) != 0) {
            fprintf(fp, ",%s", tail[c]);
        }
    }
    fprintf(fp, "\n");
    for (size_t r = 0; r < n; ++r) {
        fprintf(fp, "%zu", rows[r].row);
        for (size_t i = 0; i < DESIGN_N_VEC; ++i) {
            if (o->omit == NULL || strcmp(o->omit, design_field_name(i)) != 0) {
                double v = rows[r].x[i];
                if (rows[r].row == o->bad_row && strcmp(design_field_name(i), "b_min") == 0) {
                    v = 0.99;
                }
                fprintf(fp, ",%.17g", v);
            }
        }
        double vals[5] = {rows[r].f1, rows[r].f2, -1.0, rows[r].dyn1, rows[r].dyn2};
        size_t last = o->short_line && r == 1 ? 4 : 5;
        for (size_t c = 0; c < last; ++c) {
            if (o->omit == NULL || strcmp(o->omit, tail[c]) != 0) {
                if (isnan(vals[c])) {
                    fprintf(fp, ",nan");
                } else {
                    fprintf(fp, ",%.17g", vals[c]);
                }
            }
        }
        fprintf(fp, "\n");
    }
    assert_int_equal(fclose(fp), 0);
}

static const char *const manifest_full = "[run]\n"
                                         "config = reference\n"
                                         "config_hash = 000000000123abcd\n"
                                         "seed = 7\n"
                                         "threads = 2\n"
                                         "pmopt_version = 0.1.0\n"
                                         "evaluations = 10000\n"
                                         "failures = 0\n"
                                         "wall_s = 31.5\n"
                                         "f1 = f1_j_fc_kJ\n"
                                         "a_key_of_the_future = 42\n"
                                         "  continued\n"
                                         "hv_ref = 1.5, 2\n"
                                         "\n"
                                         "[settings]\n"
                                         "ts_s = 0.02\n"
                                         "i_deadband_A = 0.75\n"
                                         "i_hyst_A = 0.25\n"
                                         "soc_hyst = 0.005\n"
                                         "\n"
                                         "[config_copy]\n"
                                         "whatever = [x] ; 1\n"
                                         "no equals sign here\n";

/* The run of the round-trip tests: 5 rows (file order != row order); the
 * hand front's objectives, so knee = 30, weights=0.8,0.2 = 20, min f1 = 10. */
static run_row run_rows[5];

static void make_run(const char *name, const char *manifest, const run_opts *o)
{
    static const double f[5][4] = {
        {3600, 0.01, NAN, NAN},     {3000, 0.1, 3012.5, 0.125},   {3100, 0.05, NAN, NAN},
        {4000, 0, 4011.25, 0.0625}, {3300, 0.02, 3310.5, 0.0375},
    };
    static const size_t rows[5] = {40, 10, 20, 50, 30};
    for (size_t r = 0; r < 5; ++r) {
        run_rows[r].row = rows[r];
        run_rows[r].f1 = f[r][0];
        run_rows[r].f2 = f[r][1];
        run_rows[r].dyn1 = f[r][2];
        run_rows[r].dyn2 = f[r][3];
        row_vars(r, run_rows[r].x);
    }
    assert_int_equal(sh("rm -rf '%s/%s' && mkdir -p '%s/%s'", ctx.dir, name, ctx.dir, name), 0);
    char path[700];
    if (manifest != NULL) {
        snprintf(path, sizeof path, "%s/%s/manifest.ini", ctx.dir, name);
        write_text(path, manifest);
    }
    if (o != NULL) {
        snprintf(path, sizeof path, "%s/%s/front.csv", ctx.dir, name);
        write_front(path, run_rows, 5, o);
    }
}

static const run_row *run_row_of(size_t row)
{
    for (size_t r = 0; r < 5; ++r) {
        if (run_rows[r].row == row) {
            return &run_rows[r];
        }
    }
    return NULL;
}

static void read_back(const char *path, pmopt_params_file *pf)
{
    pmo_err err;
    pmo_err_clear(&err);
    if (pmopt_params_read(path, NULL, pf, &err) != PMO_OK) {
        fail_msg("%s", err.msg);
    }
}

static void picked_file_is_the_row_bit_for_bit(void **state)
{
    (void)state;
    const run_opts o = {NULL, SIZE_MAX, false};
    make_run("r1", manifest_full, &o);
    /* the test values need 17 digits: %.16g does not read back for most */
    size_t need17 = 0;
    for (size_t i = 0; i < DESIGN_N_VEC; ++i) {
        char b[40];
        snprintf(b, sizeof b, "%.16g", run_rows[4].x[i]);
        need17 += strtod(b, NULL) != run_rows[4].x[i];
    }
    assert_true(need17 >= DESIGN_N_VEC / 2);

    static result r;
    pick(&r, "'%s/r1' --by knee", ctx.dir);
    assert_int_equal(r.rc, 0);
    assert_string_equal(r.err, "");
    char expect[2048];
    snprintf(expect, sizeof expect,
             "row=30\nby=knee\nf1_j_fc_kJ=3300\nf2_penalty=0.02\ndyn_f1_j_fc_kJ=3310.5\n"
             "dyn_f2_penalty=0.0375\nstraight_r2=0.702965\nout=%s/r1/picked.ini\n",
             ctx.dir);
    /* straight_r2: R^2 of the least-squares line f2 on f1 through the five
     * rows (3600, 0.01), (3000, 0.1), (3100, 0.05), (4000, 0), (3300, 0.02),
     * worked out by hand: 0.702965, below 0.99, so no warning */
    assert_string_equal(r.out, expect);
    char path[700];
    snprintf(path, sizeof path, "%s/r1/picked.ini", ctx.dir);
    pmopt_params_file pf;
    read_back(path, &pf);
    double x[DESIGN_N_VEC];
    design_to_vector(&pf.design, x);
    assert_memory_equal(x, run_row_of(30)->x, sizeof x);
    /* the run's fixed settings from manifest.ini [settings] */
    assert_true(pf.design.ctrl.ts_s == 0.02 && pf.design.ctrl.i_deadband_A == 0.75 &&
                pf.design.ctrl.i_hyst_A == 0.25 && pf.design.ctrl.soc_hyst == 0.005);
    snprintf(expect, sizeof expect,
             "run=%s/r1 row=30 by=knee f1_j_fc_kJ=3300 f2_penalty=0.02 config=reference "
             "config_hash=000000000123abcd seed=7 dyn_f1_j_fc_kJ=3310.5 dyn_f2_penalty=0.0375",
             ctx.dir);
    if (strlen(expect) <= 180) {
        assert_string_equal(pf.provenance, expect);
    } else { /* a long $BUILD: params_io cuts the line, the head stays */
        assert_true(strncmp(pf.provenance, expect, 120) == 0);
    }

    /* picking again: the same bytes */
    static char first[65536], second[65536];
    read_into(path, first, sizeof first);
    pick(&r, "'%s/r1' --by knee", ctx.dir);
    assert_int_equal(r.rc, 0);
    read_into(path, second, sizeof second);
    assert_string_equal(first, second);

    /* the paper's cases 2 and 3, to --out files */
    pick(&r, "'%s/r1' --by weights=0.8,0.2 --out '%s/r1/case2.ini'", ctx.dir, ctx.dir);
    assert_int_equal(r.rc, 0);
    assert_non_null(strstr(r.out, "row=20\n"));
    snprintf(path, sizeof path, "%s/r1/case2.ini", ctx.dir);
    read_back(path, &pf);
    design_to_vector(&pf.design, x);
    assert_memory_equal(x, run_row_of(20)->x, sizeof x);
    assert_non_null(strstr(pf.provenance, "row=20 by=weights=0.8,0.2 f1_j_fc_kJ=3100 "));
    assert_null(strstr(pf.provenance, "dyn_")); /* row 20 was not re-simulated */
    pick(&r, "'%s/r1' --by=weights=1,0 --out='%s/r1/case3.ini'", ctx.dir, ctx.dir);
    assert_int_equal(r.rc, 0);
    assert_non_null(strstr(r.out, "row=10\nby=weights=1,0\nf1_j_fc_kJ=3000\n"));
    snprintf(path, sizeof path, "%s/r1/case3.ini", ctx.dir);
    read_back(path, &pf);
    design_to_vector(&pf.design, x);
    assert_memory_equal(x, run_row_of(10)->x, sizeof x);
    /* epsilon and index */
    pick(&r, "'%s/r1' --by epsilon=0.019 --out '%s/r1/e.ini'", ctx.dir, ctx.dir);
    assert_int_equal(r.rc, 0);
    assert_non_null(strstr(r.out, "row=40\n"));
    pick(&r, "'%s/r1' --by index=50 --out '%s/r1/i.ini'", ctx.dir, ctx.dir);
    assert_int_equal(r.rc, 0);
    assert_non_null(strstr(r.out, "row=50\n"));
    snprintf(path, sizeof path, "%s/r1/i.ini", ctx.dir);
    read_back(path, &pf);
    design_to_vector(&pf.design, x);
    assert_memory_equal(x, run_row_of(50)->x, sizeof x);
}

static void settings_default_to_the_nonoptimal_set(void **state)
{
    (void)state;
    const run_opts o = {NULL, SIZE_MAX, false};
    make_run("r2", "[run]\nconfig = small\n", &o);
    static result r;
    pick(&r, "'%s/r2' --by index=40", ctx.dir);
    assert_int_equal(r.rc, 0);
    char path[700];
    snprintf(path, sizeof path, "%s/r2/picked.ini", ctx.dir);
    pmopt_params_file pf;
    read_back(path, &pf);
    pm_params ref;
    pm_params_nonoptimal(&ref);
    assert_true(pf.design.ctrl.ts_s == ref.ts_s && pf.design.ctrl.i_deadband_A == ref.i_deadband_A &&
                pf.design.ctrl.i_hyst_A == ref.i_hyst_A && pf.design.ctrl.soc_hyst == ref.soc_hyst);
    double x[DESIGN_N_VEC];
    design_to_vector(&pf.design, x);
    assert_memory_equal(x, run_row_of(40)->x, sizeof x);
    char expect[1024];
    snprintf(expect, sizeof expect,
             "run=%s/r2 row=40 by=index=40 f1_j_fc_kJ=3600 f2_penalty=0.01 config=small", ctx.dir);
    if (strlen(expect) <= 180) {
        assert_string_equal(pf.provenance, expect);
    }
}

/* Expects exit 2, one line on stderr starting with 'head' (after the
 * directory prefix '@' = ctx.dir), and no file at 'absent' (if non-NULL). */
static void expect_bad(const result *r, const char *head, const char *absent)
{
    if (r->rc != 2) {
        fail_msg("exit %d, stderr '%s' (expected exit 2 and '%s...')", r->rc, r->err, head);
    }
    if (!one_line_shape(r->err, "pmopt pick: ")) {
        fail_msg("message shape: '%s'", r->err);
    }
    char h[1024];
    if (head[0] == '@') {
        snprintf(h, sizeof h, "%s%s", ctx.dir, head + 1);
    } else {
        snprintf(h, sizeof h, "%s", head);
    }
    if (strncmp(r->err, h, strlen(h)) != 0) {
        fail_msg("stderr '%s' (expected '%s...')", r->err, h);
    }
    assert_string_equal(r->out, "");
    if (absent != NULL) {
        char p[700];
        snprintf(p, sizeof p, "%s/%s", ctx.dir, absent);
        if (exists(p)) {
            fail_msg("%s was written", p);
        }
    }
}

static void bad_runs_exit_2_and_write_nothing(void **state)
{
    (void)state;
    static result r;
    const run_opts ok = {NULL, SIZE_MAX, false};

    pick(&r, "'%s/none' --by knee", ctx.dir);
    expect_bad(&r, "@/none/manifest.ini:0: cannot open", "none");

    make_run("b1", NULL, &ok); /* front, no manifest */
    pick(&r, "'%s/b1' --by knee", ctx.dir);
    expect_bad(&r, "@/b1/manifest.ini:0: cannot open", "b1/picked.ini");

    make_run("b2", manifest_full, NULL); /* manifest, no front */
    pick(&r, "'%s/b2' --by knee --out '%s/b2/x.ini'", ctx.dir, ctx.dir);
    expect_bad(&r, "@/b2/front.csv:0: cannot open", "b2/x.ini");

    static const struct {
        const char *manifest;
        const char *head;
    } bad_man[] = {
        {"[run\nconfig = x\n", "@/b3/manifest.ini:1: "},
        {"[run]\nconfig = x\n[settings]\nts = 0.01\n", "@/b3/manifest.ini:4: "},
        {"[run]\nseed = 1\n", "@/b3/manifest.ini:1: "},
        {"[settings]\nts_s = 0.01\n", "@/b3/manifest.ini:1: "},
        {"[run]\nconfig = x\n[settings]\ni_deadband_A = 0.5\ni_hyst_A = 0.75\n",
         "@/b3/manifest.ini:5: [settings] i_hyst_A"},
        {"[run]\nconfig = x\n[settings]\nts_s = abc\n", "@/b3/manifest.ini:4: "},
        {"", "@/b3/manifest.ini:1: "},
    };
    for (size_t i = 0; i < sizeof bad_man / sizeof bad_man[0]; ++i) {
        make_run("b3", bad_man[i].manifest, &ok);
        pick(&r, "'%s/b3' --by knee", ctx.dir);
        expect_bad(&r, bad_man[i].head, "b3/picked.ini");
    }

    /* soc_hyst too wide for the row's windows: a property of the row */
    make_run("b3", "[run]\nconfig = x\n[settings]\nsoc_hyst = 0.2\n", &ok);
    pick(&r, "'%s/b3' --by index=40", ctx.dir);
    expect_bad(&r, "@/b3/front.csv:2: row 40: soc_hyst (settings, from manifest.ini",
               "b3/picked.ini");

    run_opts o = ok;
    o.short_line = true; /* wrong column count on line 3 */
    make_run("b4", manifest_full, &o);
    pick(&r, "'%s/b4' --by knee", ctx.dir);
    expect_bad(&r, "@/b4/front.csv:3: ", "b4/picked.ini");

    static const struct {
        const char *omit;
        const char *head;
    } omit[] = {
        {"f1_j_fc_kJ", "@/b5/front.csv:1: no f1_<what> column"},
        {"f2_penalty", "@/b5/front.csv:1: no f2_<what> column"},
        {"soc_sc_init", "@/b5/front.csv:1: no column 'soc_sc_init'"},
        {"drive_both_low.i_fcin_A", "@/b5/front.csv:1: no column 'drive_both_low.i_fcin_A'"},
    };
    for (size_t i = 0; i < sizeof omit / sizeof omit[0]; ++i) {
        o = ok;
        o.omit = omit[i].omit;
        make_run("b5", manifest_full, &o);
        pick(&r, "'%s/b5' --by knee", ctx.dir);
        expect_bad(&r, omit[i].head, "b5/picked.ini");
    }

    /* empty front, empty file */
    make_run("b6", manifest_full, &ok);
    char path[700];
    snprintf(path, sizeof path, "%s/b6/front.csv", ctx.dir);
    assert_int_equal(sh("head -n 1 '%s' > '%s.h' && mv '%s.h' '%s'", path, path, path, path), 0);
    pick(&r, "'%s/b6' --by knee", ctx.dir);
    expect_bad(&r, "@/b6/front.csv:1: the front has no rows", "b6/picked.ini");
    write_text(path, "");
    pick(&r, "'%s/b6' --by knee", ctx.dir);
    expect_bad(&r, "@/b6/front.csv:1: ", "b6/picked.ini");

    /* a row that pm_params_validate rejects, on its own line */
    o = ok;
    o.bad_row = 20; /* third data row: line 4 */
    make_run("b7", manifest_full, &o);
    pick(&r, "'%s/b7' --by index=20", ctx.dir);
    expect_bad(&r, "@/b7/front.csv:4: row 20: b_max", "b7/picked.ini");
    pick(&r, "'%s/b7' --by index=30", ctx.dir); /* the other rows are fine */
    assert_int_equal(r.rc, 0);

    /* --by that does not parse or selects nothing */
    make_run("b8", manifest_full, &ok);
    static const struct {
        const char *args;
        const char *head;
    } bad_by[] = {
        {"--by weights=a,b", "pmopt pick: --by 'weights=a,b': weight 1 'a' is not a number"},
        {"--by epsilon=", "pmopt pick: --by 'epsilon=': F2MAX '' is not a number"},
        {"--by index=-1", "pmopt pick: --by 'index=-1': K '-1' is not a row number"},
        {"--by bogus", "pmopt pick: --by 'bogus': unknown rule"},
        {"--by weights=0,0", "pmopt pick: --by 'weights=0,0': the weights sum to 0"},
        {"--by weights=1,2,3", "pmopt pick: --by 'weights=1,2,3': 3 weights for 2 objectives"},
        {"--by epsilon=-1", "pmopt pick: --by 'epsilon=-1' selects nothing"},
        {"--by epsilon=-0.001", "pmopt pick: --by 'epsilon=-0.001' selects nothing"},
        {"--by index=999", "pmopt pick: --by 'index=999' selects nothing"},
        {"", "pmopt pick: --by RULE is required"},
        {"--by", "pmopt pick: --by needs RULE"},
        {"--by knee --frobnicate", "pmopt pick: unknown option '--frobnicate'"},
        {"--by knee --by index=1", "pmopt pick: --by given twice"},
        {"--by knee extra", "pmopt pick: unexpected argument 'extra' (more than one RUN)"},
    };
    for (size_t i = 0; i < sizeof bad_by / sizeof bad_by[0]; ++i) {
        pick(&r, "'%s/b8' %s", ctx.dir, bad_by[i].args);
        expect_bad(&r, bad_by[i].head, "b8/picked.ini");
        pick(&r, "'%s/b8' %s --out '%s/b8/o.ini'", ctx.dir, bad_by[i].args, ctx.dir);
        assert_int_equal(r.rc, 2);
        snprintf(path, sizeof path, "%s/b8/o.ini", ctx.dir);
        assert_false(exists(path));
    }
    pick(&r, "--by knee");
    expect_bad(&r, "pmopt pick: missing RUN, the run directory", NULL);
    /* --out onto the run's own files is refused, the front is unchanged */
    static char before[65536], after[65536];
    snprintf(path, sizeof path, "%s/b8/front.csv", ctx.dir);
    read_into(path, before, sizeof before);
    pick(&r, "'%s/b8' --by knee --out '%s/b8/front.csv'", ctx.dir, ctx.dir);
    expect_bad(&r, "pmopt pick: --out", "b8/picked.ini");
    read_into(path, after, sizeof after);
    assert_string_equal(before, after);
    /* an unwritable --out: exit 2, nothing left behind */
    pick(&r, "'%s/b8' --by knee --out '%s/b8/no/such/dir/p.ini'", ctx.dir, ctx.dir);
    expect_bad(&r, "@/b8/no/such/dir/p.ini:0: cannot write", "b8/no");
}

/*
 * tests/data/pick_run: a 3-objective run (f1_h2_g, f2_penalty,
 * f3_i_bat_rms_A; rows listed 3,0,5,1,4,2).  Reference values by an
 * independent Python script (normalise, hyperplane through the extremes by
 * Cramer's rule, distances):
 *   row  fn1     fn2     fn3     d below the plane   0.5,0.3,0.2-sum
 *   0    0       1       0.6154   0                  0.4231
 *   1    0.75    0.1071  0.7692   0.13522            0.5610
 *   2    0.625   0.6429  0        0                  0.5054
 *   3    0.3     0.3571  0.3077   0.34740            0.3187
 *   4    1       0       1        0                  0.7000
 *   5    0.45    0.8214  0.1538  -0.05321            0.5022
 * extremes rows 0, 4, 2; n = (0.73755, 0.83849, 0.26245).  Knee = row 3;
 * weights=1,0,0 = row 0 (min f1 = 100 g); weights=0.5,0.3,0.2 = row 3;
 * epsilon=0.12 -> rows 1, 3, 4 qualify, min f1 = row 3 (112 g).  The
 * expected knee file is tests/data/pick_run_knee.ini (bytes).
 */
static void fixture_run_with_three_objectives(void **state)
{
    (void)state;
    static result r;
    pick(&r, "tests/data/pick_run --by knee --out '%s/k.ini'", ctx.dir);
    assert_int_equal(r.rc, 0);
    assert_non_null(strstr(r.out, "row=3\nby=knee\nf1_h2_g=112\nf2_penalty=0.12\n"
                                  "f3_i_bat_rms_A=16\ndyn_f1_h2_g=113.5\n"));
    static char got[65536], want[65536];
    char path[700];
    snprintf(path, sizeof path, "%s/k.ini", ctx.dir);
    read_into(path, got, sizeof got);
    read_into("tests/data/pick_run_knee.ini", want, sizeof want);
    assert_true(want[0] != '\0');
    assert_string_equal(got, want);
    /* the file is the fixture's row 3, bit for bit, with its settings */
    pmopt_front *fr = calloc(1, sizeof *fr);
    assert_non_null(fr);
    pmo_err err;
    assert_int_equal(pmopt_front_read("tests/data/pick_run/front.csv", fr, &err), PMO_OK);
    size_t var_col[DESIGN_N_VEC];
    assert_int_equal(pmopt_pick_find_vars(fr, "f", var_col, &err), PMO_OK);
    size_t line = 0;
    for (size_t k = 0; k < fr->n_rows; ++k) {
        if (pmopt_front_at(fr, k, 0) == 3.0) {
            line = k;
        }
    }
    double x[DESIGN_N_VEC], want_x[DESIGN_N_VEC];
    for (size_t i = 0; i < DESIGN_N_VEC; ++i) {
        want_x[i] = pmopt_front_at(fr, line, var_col[i]);
    }
    pmopt_front_free(fr);
    free(fr);
    pmopt_params_file pf;
    read_back(path, &pf);
    design_to_vector(&pf.design, x);
    assert_memory_equal(x, want_x, sizeof x);
    assert_true(pf.design.ctrl.ts_s == 0.01 && pf.design.ctrl.i_deadband_A == 0.5 &&
                pf.design.ctrl.i_hyst_A == 0.2 && pf.design.ctrl.soc_hyst == 0.002);
    /* codegen reads it */
    assert_int_equal(sh("%s codegen '%s' --out '%s/k.h' >/dev/null", ctx.pmopt, path, ctx.dir), 0);
    pick(&r, "tests/data/pick_run --by weights=1,0,0 --out '%s/w.ini'", ctx.dir);
    assert_int_equal(r.rc, 0);
    assert_non_null(strstr(r.out, "row=0\n"));
    pick(&r, "tests/data/pick_run --by weights=0.5,0.3,0.2 --out '%s/w.ini'", ctx.dir);
    assert_non_null(strstr(r.out, "row=3\n"));
    pick(&r, "tests/data/pick_run --by epsilon=0.12 --out '%s/w.ini'", ctx.dir);
    assert_non_null(strstr(r.out, "row=3\n"));
    /* three objectives need three weights; nothing is written */
    pick(&r, "tests/data/pick_run --by weights=0.8,0.2 --out '%s/w2.ini'", ctx.dir);
    expect_bad(&r, "pmopt pick: --by 'weights=0.8,0.2': 2 weights for 3 objectives", "w2.ini");
    assert_false(exists("tests/data/pick_run/picked.ini"));
}

static void help_names_the_priority_cases(void **state)
{
    (void)state;
    static result r;
    pick(&r, "--help");
    assert_int_equal(r.rc, 0);
    assert_non_null(strstr(r.out, "Case 1"));
    assert_non_null(strstr(r.out, "--by knee"));
    assert_non_null(strstr(r.out, "--by weights=0.8,0.2"));
    assert_non_null(strstr(r.out, "--by weights=1,0"));
}

static int setup(void **state)
{
    (void)state;
    const char *b = getenv("BUILD");
    snprintf(ctx.dir, sizeof ctx.dir, "%s/tpick%ld", b != NULL ? b : "build", (long)getpid());
    const char *p = getenv("PMOPT");
    snprintf(ctx.pmopt, sizeof ctx.pmopt, "%s", p != NULL && p[0] != '\0' ? p : "build/pmopt");
    return sh("rm -rf '%s' && mkdir -p '%s'", ctx.dir, ctx.dir);
}

static int teardown(void **state)
{
    (void)state;
    if (getenv("PICK_KEEP") == NULL) {
        sh("rm -rf '%s'", ctx.dir);
    }
    return 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(picked_file_is_the_row_bit_for_bit),
        cmocka_unit_test(settings_default_to_the_nonoptimal_set),
        cmocka_unit_test(bad_runs_exit_2_and_write_nothing),
        cmocka_unit_test(fixture_run_with_three_objectives),
        cmocka_unit_test(help_names_the_priority_cases),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
