/*
 * test_mat.c -- '--format mat' (campaign/mat_io.h): simulate (with its
 * controller trace), dp, ecms, emulate, evaluate and optimize (the front
 * and the convergence) write a MAT file beside each CSV, and Debian's
 * scipy (scipy.io.loadmat, an independent reader of the format) reads
 * every value of it equal to the CSV's, with the column names, units and
 * source (tests/mat_compare.py).  Bad input: --format xml, a ragged CSV
 * (one line naming its line, nothing written), a column that clashes with
 * another.  Skipped with a line when python3-scipy is not installed.
 */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mat_io.h"
#include "test_util.h"

#define CYCLE "tests/data/cycle_small_mps.csv"

static char g_dir[512];
static const char *g_python = "python3";

/* Debian's interpreter, where python3-scipy installs. */
static bool have_scipy(void)
{
    if (sh("/usr/bin/python3 -c 'import scipy.io' > /dev/null 2>&1") == 0) {
        g_python = "/usr/bin/python3";
        return true;
    }
    return sh("python3 -c 'import scipy.io' > /dev/null 2>&1") == 0;
}

static int setup(void **state)
{
    (void)state;
    return scratch_dir_create(g_dir, sizeof g_dir, "test_mat");
}

static int teardown(void **state)
{
    (void)state;
    return scratch_dir_remove(g_dir);
}

/* DIR/NAME.mat against DIR/NAME.csv with scipy. */
static void compare(const char *dir, const char *name)
{
    char csv[1200], mat[1200];
    snprintf(csv, sizeof csv, "%s/%s.csv", dir, name);
    snprintf(mat, sizeof mat, "%s/%s.mat", dir, name);
    assert_true(exists(mat));
    if (sh("%s tests/mat_compare.py '%s' '%s'", g_python, csv, mat) != 0) {
        fail_msg("%s differs from %s", mat, csv);
    }
}

/* Runs 'pmopt ARGS --out DIR --format mat' (DIR under the scratch directory). */
static void run_mat(const char *args, const char *sub, char *dir, size_t n)
{
    snprintf(dir, n, "%s/%s", g_dir, sub);
    assert_int_equal(sh("'%s' %s --out '%s' --format mat > '%s.out' 2> '%s.err'", pmopt(), args,
                        dir, dir, dir),
                     0);
}

static void every_command_writes_mat_equal_to_its_csv(void **state)
{
    (void)state;
    if (!have_scipy()) {
        printf("test_mat: skipped: python3-scipy cannot be imported (expected the Debian package "
               "from 'make deps')\n");
        skip();
    }
    char dir[1024];
    run_mat("simulate configs/reference.ini --controller-trace", "simulate", dir, sizeof dir);
    compare(dir, "trace");
    compare(dir, "controller");
    run_mat("dp configs/reference.ini --cycle " CYCLE " --grid-bat 9 --grid-sc 11 "
            "--controls-bat 9 --stage-s 1",
            "dp", dir, sizeof dir);
    compare(dir, "trace");
    compare(dir, "policy");
    compare(dir, "cost_to_go");
    compare(dir, "convergence");
    run_mat("ecms configs/reference.ini --cycle " CYCLE, "ecms", dir, sizeof dir);
    compare(dir, "trace");
    run_mat("emulate configs/reference.ini --cycle " CYCLE " --speed 50 --quiet", "emulate", dir,
            sizeof dir);
    compare(dir, "emulation");
    run_mat("evaluate configs/reference.ini --params configs/nonoptimal.ini --cycles " CYCLE
            " --no-dp",
            "evaluate", dir, sizeof dir);
    compare(dir, "evaluate");
    compare(dir, "gap");
    run_mat("optimize configs/reference.ini --cycle " CYCLE " --pop 8 --generations 1 --quiet",
            "optimize", dir, sizeof dir);
    compare(dir, "front");       /* the mode rows become structs: drive_normal.i_fcin_A */
    compare(dir, "convergence");
}

static void bad_input_is_one_line_and_writes_nothing(void **state)
{
    (void)state;
    static run_result r;
    char args[2048], out[1200];
    snprintf(out, sizeof out, "%s/bad", g_dir);
    snprintf(args, sizeof args, "simulate configs/reference.ini --out %s --format xml", out);
    run_pmopt_in(g_dir, "", args, &r);
    assert_int_equal(r.rc, 2);
    assert_int_equal(count_lines(r.err), 1);
    assert_non_null(strstr(r.err, "--format: 'xml' (expected csv or mat)"));
    assert_false(exists(out));
    run_pmopt_in(g_dir, "", "simulate configs/reference.ini --format mat", &r);
    assert_int_equal(r.rc, 2);
    assert_non_null(strstr(r.err, "--format mat needs --out DIR"));

    /* a trace with other columns in a row than in its header */
    char csv[1200], mat[1200];
    snprintf(csv, sizeof csv, "%s/ragged.csv", g_dir);
    snprintf(mat, sizeof mat, "%s/ragged.mat", g_dir);
    write_text(csv, "t_s,i_A\n0,1\n0.01,2,3\n");
    pmo_err err;
    pmo_err_clear(&err);
    assert_int_equal(mat_write_from_csv(csv, mat, &err), PMO_ERR_PARSE);
    assert_null(strchr(err.msg, '\n'));
    assert_non_null(strstr(err.msg, "ragged.csv:3: 3 fields (expected 2, as the header has)"));
    assert_false(exists(mat));
    /* two columns that give one variable, and a reserved name */
    write_text(csv, "a.b,a\n1,2\n");
    assert_int_equal(mat_write_from_csv(csv, mat, &err), PMO_ERR_PARSE);
    assert_non_null(strstr(err.msg, "give the same MAT variable"));
    write_text(csv, "units\n1\n");
    assert_int_equal(mat_write_from_csv(csv, mat, &err), PMO_ERR_PARSE);
    assert_false(exists(mat));
    assert_int_equal(sh("ls '%s' | grep -q tmp && exit 1 || exit 0", g_dir), 0);
}

static void units_follow_the_suffixes(void **state)
{
    (void)state;
    static const struct {
        const char *col, *unit;
    } cases[] = {{"t_s", "s"},           {"v_mps", "m/s"},      {"i_board_A", "A"},
                 {"ratelimit_fc_Aps", "A/s"}, {"u_bus_V", "V"}, {"p_fc_W", "W"},
                 {"fuel_kJ", "kJ"},       {"h2_g", "g"},         {"soc_bat", "1"},
                 {"drive_normal.i_fcin_A", "A"}, {"mode", ""},  {"b_min", ""}};
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; ++k) {
        assert_string_equal(mat_unit_of(cases[k].col), cases[k].unit);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(units_follow_the_suffixes),
        cmocka_unit_test(every_command_writes_mat_equal_to_its_csv),
        cmocka_unit_test(bad_input_is_one_line_and_writes_nothing),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
