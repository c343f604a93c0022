/*
 * test_pick.c -- choosing a Pareto point ('pmopt pick', campaign/runfiles/pick.h).
 *
 * References are independent of the code: the knee of f2 = 1 - sqrt(f1) on
 * [0, 1] is where sqrt(f1) - f1 (proportional to the distance below the
 * chord f1 + f2 = 1) is largest, d/ds (s - s^2) = 0 at s = sqrt(f1) = 1/2,
 * f1 = 1/4; the weighted sums, epsilon constraints, nearest-to-utopia
 * fallbacks and the 3-objective hyperplane are computed by hand in the
 * comments next to each case.  Whole runs through the program are in
 * tests/system/test_cli_pick.c.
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

static void parse_front(const char *text, pmopt_front *fr)
{
    pmo_err err;
    pmo_err_clear(&err);
    if (pmopt_front_parse(text, strlen(text), "t.csv", fr, &err) != PMO_OK) {
        fail_msg("%s", err.msg);
    }
}

/* The 'row' value chosen by 'by' on the objective-only front 'text'. */
static size_t select_row(const char *text, const char *by)
{
    pmopt_front *fr = calloc(1, sizeof *fr);
    assert_non_null(fr);
    parse_front(text, fr);
    pmo_err err;
    pmo_err_clear(&err);
    pmopt_pick_objectives obj;
    if (pmopt_pick_find_objectives(fr, "t.csv", &obj, &err) != PMO_OK) {
        fail_msg("%s", err.msg);
    }
    pmopt_pick_expr ex;
    if (pmopt_pick_parse(by, &ex, &err) != PMO_OK) {
        fail_msg("%s", err.msg);
    }
    size_t idx = 0;
    if (pmopt_pick_select(fr, &obj, &ex, &idx, &err) != PMO_OK) {
        fail_msg("%s: %s", by, err.msg);
    }
    size_t row = (size_t)pmopt_front_at(fr, idx, 0);
    pmopt_front_free(fr);
    free(fr);
    return row;
}

/* The status of selecting with 'by' (expected to fail), message in 'err'. */
static pmo_status select_fails(const char *text, const char *by, pmo_err *err)
{
    pmopt_front *fr = calloc(1, sizeof *fr);
    assert_non_null(fr);
    parse_front(text, fr);
    pmopt_pick_objectives obj;
    pmo_status st = pmopt_pick_find_objectives(fr, "t.csv", &obj, err);
    if (st == PMO_OK) {
        pmopt_pick_expr ex;
        st = pmopt_pick_parse(by, &ex, err);
        size_t idx = 0;
        if (st == PMO_OK) {
            st = pmopt_pick_select(fr, &obj, &ex, &idx, err);
        }
    }
    pmopt_front_free(fr);
    free(fr);
    return st;
}

/* ---- --by expressions ---- */

static void parse_accepts_the_four_rules(void **state)
{
    (void)state;
    pmopt_pick_expr ex;
    pmo_err err;
    assert_int_equal(pmopt_pick_parse("knee", &ex, &err), PMO_OK);
    assert_int_equal(ex.rule, PMOPT_PICK_KNEE);
    assert_string_equal(ex.text, "knee");
    assert_int_equal(pmopt_pick_parse("weights=0.8,0.2", &ex, &err), PMO_OK);
    assert_int_equal(ex.rule, PMOPT_PICK_WEIGHTS);
    assert_int_equal(ex.n_weights, 2);
    assert_true(ex.weights[0] == 0.8 && ex.weights[1] == 0.2);
    assert_string_equal(ex.text, "weights=0.8,0.2");
    assert_int_equal(pmopt_pick_parse("weights=4, 1 ,0", &ex, &err), PMO_OK);
    assert_int_equal(ex.n_weights, 3);
    assert_string_equal(ex.text, "weights=4,1,0");
    assert_int_equal(pmopt_pick_parse("epsilon=0.02", &ex, &err), PMO_OK);
    assert_int_equal(ex.rule, PMOPT_PICK_EPSILON);
    assert_true(ex.f2_max == 0.02);
    assert_string_equal(ex.text, "epsilon=0.02");
    assert_int_equal(pmopt_pick_parse("epsilon=1e-3", &ex, &err), PMO_OK);
    assert_string_equal(ex.text, "epsilon=0.001");
    assert_int_equal(pmopt_pick_parse("index=12", &ex, &err), PMO_OK);
    assert_int_equal(ex.rule, PMOPT_PICK_INDEX);
    assert_int_equal(ex.index, 12);
    assert_int_equal(pmopt_pick_parse("index=0", &ex, &err), PMO_OK);
    assert_int_equal(ex.index, 0);
}

static void parse_rejects_bad_expressions(void **state)
{
    (void)state;
    static const char *const bad[] = {
        "",
        "bogus",
        "knee2",
        "Knee",
        "weights=",
        "weights=a,b",
        "weights=1",
        "weights=1,",
        "weights=,1",
        "weights=1,2,3,4",
        "weights=-1,2",
        "weights=0,0",
        "weights=nan,1",
        "weights=inf,1",
        "weights=1;2",
        "epsilon=",
        "epsilon=x",
        "epsilon=nan",
        "epsilon=1e999",
        "index=",
        "index=-1",
        "index=1.5",
        "index=x",
        "index=1 ",
        "index=99999999999999999999",
        "index=1000000001",
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
        pmopt_pick_expr ex;
        pmo_err err;
        pmo_err_clear(&err);
        pmo_status st = pmopt_pick_parse(bad[i], &ex, &err);
        if (st != PMO_ERR_ARG) {
            fail_msg("'%s' accepted (status %d)", bad[i], (int)st);
        }
        char head[200];
        snprintf(head, sizeof head, "--by '%s'", bad[i]);
        assert_true(strncmp(err.msg, head, strlen(head)) == 0);
        assert_null(strchr(err.msg, '\n'));
    }
}

/* ---- knee ---- */

/* f2 = c2 * (1 - sqrt(u)), f1 = c0 + c1 * u, u = k / n; rows listed in
 * reverse order (so the file order is not the row order). */
static char *sqrt_front(size_t n, double c0, double c1, double c2, bool sample_sqrt)
{
    char *t = malloc(64 * (n + 2));
    assert_non_null(t);
    size_t w = (size_t)sprintf(t, "row,f1_j_fc_kJ,f2_penalty\n");
    for (size_t j = 0; j <= n; ++j) {
        size_t k = n - j;
        double s = sample_sqrt ? (double)k / (double)n : sqrt((double)k / (double)n);
        double u = sample_sqrt ? s * s : (double)k / (double)n;
        w += (size_t)sprintf(t + w, "%zu,%.17g,%.17g\n", k, c0 + c1 * u, c2 * (1.0 - s));
    }
    return t;
}

static void knee_of_sqrt_front_is_at_a_quarter(void **state)
{
    (void)state;
    /* f1 = k/100: the closed form f1 = 1/4 is row 25 */
    char *t = sqrt_front(100, 0.0, 1.0, 1.0, false);
    assert_int_equal(select_row(t, "knee"), 25);
    /* nearest to utopia would be elsewhere: min of u + (1 - sqrt u)^2 is at
     * s^3 ... = 4s^3 - 2(1 - s) = 0, s = 0.5898, u = 0.348: row 35 */
    free(t);
    /* objectives in their own units (kJ, penalty): normalisation removes
     * the scales, the knee stays at f1 = 3000 + 2000/4 */
    t = sqrt_front(100, 3000.0, 2000.0, 0.04, false);
    assert_int_equal(select_row(t, "knee"), 25);
    free(t);
    /* sampled in s = sqrt(f1) = k/20: the knee s = 1/2 is row 10 */
    t = sqrt_front(20, 3512.5, 700.0, 0.1, true);
    assert_int_equal(select_row(t, "knee"), 10);
    free(t);
}

static void knee_falls_back_to_the_utopia_point(void **state)
{
    (void)state;
    /* two rows, both at distance 1 from (0,0): the lower row number */
    assert_int_equal(select_row("row,f1_h2_g,f2_penalty\n5,1,0.5\n3,2,0.25\n", "knee"), 3);
    /* straight front: all on the chord; nearest (0,0) is the middle k = 2
     * (u^2 + (1-u)^2 smallest at u = 1/2) */
    assert_int_equal(select_row("row,f1_h2_g,f2_penalty\n0,0,1\n1,0.25,0.75\n2,0.5,0.5\n"
                                "3,0.75,0.25\n4,1,0\n",
                                "knee"),
                     2);
    /* concave f2 = 1 - f1^2 at f1 = k/4, all above the chord: d^2 = k^2/16 +
     * (1 - k^2/16)^2 = 1, 0.941, 0.8125, 0.754, 1 -> k = 3 */
    assert_int_equal(select_row("row,f1_h2_g,f2_penalty\n0,0,1\n1,0.25,0.9375\n2,0.5,0.75\n"
                                "3,0.75,0.4375\n4,1,0\n",
                                "knee"),
                     3);
    /* constant f2: degenerate, nearest utopia = the smallest f1 */
    assert_int_equal(select_row("row,f1_h2_g,f2_penalty\n0,3,0.1\n1,1,0.1\n2,2,0.1\n", "knee"), 1);
}

static void knee_with_three_objectives(void **state)
{
    (void)state;
    /* extremes A(0,1,1) B(1,0,1) C(1,1,0): plane n = (1/2,1/2,1/2), n.f = 1.
     * P(.3,.3,.3): n.f = .45, d = .55/|n|; Q(.5,.5,.2): n.f = .6, d = .4/|n|;
     * R(.1,.6,.6): n.f = .65 -> the knee is P (row 4) */
    const char *t = "row,f1_j_fc_kJ,f2_penalty,f3_i_bat_rms_A\n"
                    "0,0,1,1\n1,1,0,1\n2,1,1,0\n3,0.5,0.5,0.2\n4,0.3,0.3,0.3\n5,0.1,0.6,0.6\n";
    assert_int_equal(select_row(t, "knee"), 4);
    /* weights over three objectives: 1,0,0 -> min f1 (row 0); 0,0,1 -> row
     * 2; 1,1,1 -> sums 2, 2, 2, 1.2, 0.9, 1.3 -> row 4 */
    assert_int_equal(select_row(t, "weights=1,0,0"), 0);
    assert_int_equal(select_row(t, "weights=0,0,1"), 2);
    assert_int_equal(select_row(t, "weights=1,1,1"), 4);
    pmo_err err;
    assert_int_equal(select_fails(t, "weights=1,1", &err), PMO_ERR_ARG);
    assert_non_null(strstr(err.msg, "2 weights for 3 objectives"));
}

/* ---- weights, epsilon, index on a hand front ---- */

/* f1 kJ and f2; normalised fn1 = (f1-3000)/1000 = 0 .1 .3 .6 1 and fn2 =
 * f2/0.1 = 1 .5 .2 .1 0 for rows 10 20 30 40 50 (listed out of order). */
static const char *const hand_front = "row,f1_j_fc_kJ,f2_penalty\n"
                                      "40,3600,0.01\n"
                                      "10,3000,0.1\n"
                                      "20,3100,0.05\n"
                                      "50,4000,0\n"
                                      "30,3300,0.02\n";

static void weights_epsilon_index_on_a_hand_front(void **state)
{
    (void)state;
    /* knee: 1 - fn1 - fn2 = 0 .4 .5 .3 0 -> row 30 */
    assert_int_equal(select_row(hand_front, "knee"), 30);
    /* 0.8 fn1 + 0.2 fn2 = .2 .18 .28 .5 .8 -> row 20 (Case 2) */
    assert_int_equal(select_row(hand_front, "weights=0.8,0.2"), 20);
    assert_int_equal(select_row(hand_front, "weights=4,1"), 20);
    /* Case 3: min f1 */
    assert_int_equal(select_row(hand_front, "weights=1,0"), 10);
    assert_int_equal(select_row(hand_front, "weights=0,1"), 50);
    /* 0.5 each: .5 .3 .25 .35 .5 -> row 30 */
    assert_int_equal(select_row(hand_front, "weights=0.5,0.5"), 30);
    /* epsilon: f2 <= F2MAX, then min f1 */
    assert_int_equal(select_row(hand_front, "epsilon=0.02"), 30);
    assert_int_equal(select_row(hand_front, "epsilon=0.019"), 40);
    assert_int_equal(select_row(hand_front, "epsilon=0.1"), 10);
    assert_int_equal(select_row(hand_front, "epsilon=1e9"), 10);
    assert_int_equal(select_row(hand_front, "epsilon=0"), 50);
    /* index: the 'row' column, not the position */
    assert_int_equal(select_row(hand_front, "index=40"), 40);
    assert_int_equal(select_row(hand_front, "index=30"), 30);
    pmo_err err;
    assert_int_equal(select_fails(hand_front, "epsilon=-1", &err), PMO_ERR_RANGE);
    assert_non_null(strstr(err.msg, "selects nothing"));
    assert_int_equal(select_fails(hand_front, "index=41", &err), PMO_ERR_RANGE);
    assert_non_null(strstr(err.msg, "selects nothing"));
    assert_int_equal(select_fails(hand_front, "index=0", &err), PMO_ERR_RANGE);
    assert_int_equal(select_fails(hand_front, "weights=1,1,1", &err), PMO_ERR_ARG);
}

/* The charge-sustaining rule on a hand-made front: the least f1 among the
 * rows with |de_store_kJ| <= TOL (f1_sustain_kJ is not an objective). */
static const char *const sus_front = "row,f1_fuel_kJ,f2_penalty,de_store_kJ,f1_sustain_kJ\n"
                                     "10,9000,0.5,-2000,12000\n"
                                     "20,10500,0.1,-300,11300\n"
                                     "30,11200,0.01,15,11160\n"
                                     "40,11300,0.005,-5,11310\n"
                                     "50,11900,0.001,0.5,11899\n";

static void sustaining_on_a_hand_front(void **state)
{
    (void)state;
    assert_int_equal(select_row(sus_front, "sustaining=20"), 30);
    assert_int_equal(select_row(sus_front, "sustaining=15"), 30);
    assert_int_equal(select_row(sus_front, "sustaining=10"), 40);
    assert_int_equal(select_row(sus_front, "sustaining=1"), 50);
    assert_int_equal(select_row(sus_front, "sustaining=1e9"), 10);
    pmo_err err;
    assert_int_equal(select_fails(sus_front, "sustaining=0.1", &err), PMO_ERR_RANGE);
    assert_non_null(strstr(err.msg, "smallest on the front is 0.5 kJ"));
    /* no tolerance yet (the run's default is resolved from its manifest) */
    assert_int_equal(select_fails(sus_front, "sustaining", &err), PMO_ERR_ARG);
    /* no de_store_kJ column */
    assert_int_equal(select_fails(hand_front, "sustaining=5", &err), PMO_ERR_ARG);
    assert_non_null(strstr(err.msg, "de_store_kJ"));
    /* the default from the manifest */
    pmopt_pick_expr ex;
    assert_int_equal(pmopt_pick_parse("sustaining", &ex, &err), PMO_OK);
    run_manifest man;
    run_manifest_init(&man);
    assert_int_equal(pmopt_pick_resolve(&ex, &man, "m.ini", &err), PMO_ERR_PARSE);
    assert_non_null(strstr(err.msg, "m.ini:1: no sustain_tol_kJ"));
    man.has_sustain_tol = true;
    man.sustain_tol_kJ = 12.0;
    assert_int_equal(pmopt_pick_resolve(&ex, &man, "m.ini", &err), PMO_OK);
    assert_true(ex.tol_kJ == 12.0);
    assert_string_equal(ex.text, "sustaining=12");
    /* parsing */
    assert_int_equal(pmopt_pick_parse("sustaining=19.5", &ex, &err), PMO_OK);
    assert_true(ex.rule == PMOPT_PICK_SUSTAINING && ex.tol_kJ == 19.5);
    static const char *const bad[] = {"sustaining=", "sustaining=0", "sustaining=-3",
                                      "sustaining=x", "sustaining=nan", "sustainingx"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
        assert_int_equal(pmopt_pick_parse(bad[i], &ex, &err), PMO_ERR_ARG);
    }
}

/* The straight-line measure: R^2 of f2 on f1 is 1 on a straight front and
 * below 0.99 on the convex hand front (the knee is then meaningful). */
static void straightness_of_fronts(void **state)
{
    (void)state;
    const char *line = "row,f1_j_fc_kJ,f2_penalty\n0,1,4\n1,2,3\n2,3,2\n3,4,1\n";
    const char *texts[2] = {line, hand_front};
    double r2[2];
    for (size_t i = 0; i < 2; ++i) {
        pmopt_front *fr = calloc(1, sizeof *fr);
        assert_non_null(fr);
        parse_front(texts[i], fr);
        pmopt_pick_objectives obj;
        pmo_err err;
        assert_int_equal(pmopt_pick_find_objectives(fr, "t.csv", &obj, &err), PMO_OK);
        r2[i] = pmopt_pick_straightness(fr, &obj);
        pmopt_front_free(fr);
        free(fr);
    }
    assert_true(fabs(r2[0] - 1.0) < 1e-12);
    assert_true(r2[1] < PMOPT_PICK_STRAIGHT_R2);
}

static void ties_go_to_the_lower_row(void **state)
{
    (void)state;
    /* equal weighted sums 0.5 for rows 9, 4, 6 */
    const char *w = "row,f1_j_fc_kJ,f2_penalty\n9,0,1\n6,0.5,0.5\n4,1,0\n";
    assert_int_equal(select_row(w, "weights=0.5,0.5"), 4);
    /* epsilon: rows 8 and 3 both f1 = 1 with f2 <= 0.5 */
    const char *e = "row,f1_j_fc_kJ,f2_penalty\n8,1,0.2\n5,2,0\n3,1,0.1\n";
    assert_int_equal(select_row(e, "epsilon=0.5"), 3);
    /* knee: (0.2,0.5) and (0.5,0.2) are equally far below f1 + f2 = 1 */
    const char *k = "row,f1_j_fc_kJ,f2_penalty\n0,0,1\n7,0.5,0.2\n2,0.2,0.5\n9,1,0\n";
    assert_int_equal(select_row(k, "knee"), 2);
    /* an extreme shared by two rows: the lower row is the extreme */
    const char *x = "row,f1_j_fc_kJ,f2_penalty\n6,0,1\n1,0,1\n3,0.2,0.3\n4,1,0\n";
    assert_int_equal(select_row(x, "weights=1,0"), 1);
    assert_int_equal(select_row(x, "knee"), 3);
}

static void objective_columns_and_rows_are_checked(void **state)
{
    (void)state;
    static const struct {
        const char *text;
        const char *expect;
    } bad[] = {
        {"row,f2_penalty\n0,1\n", "t.csv:1: no f1_<what> column"},
        {"row,f1_h2_g\n0,1\n", "t.csv:1: no f2_<what> column"},
        {"row,f1_h2_g,f2_soc,f2_penalty\n0,1,2,3\n", "t.csv:1: second f2"},
        {"row,f1_h2_g,f1_j_fc_kJ,f2_penalty\n0,1,2,3\n", "t.csv:1: second f1"},
        {"row,f1_a,f2_penalty,f3_b,f4_c\n0,1,2,3,4\n", "t.csv:1: objective column 'f4_c'"},
        {"row,f1_h2_g,f2_penalty\n", "t.csv:1: the front has no rows"},
        {"row,f1_h2_g,f2_penalty\n0,1,2\n1,nan,2\n", "t.csv:3: f1_h2_g is nan"},
        {"row,f1_h2_g,f2_penalty\n0.5,1,2\n", "t.csv:2: row 0.5"},
        {"row,f1_h2_g,f2_penalty\n-1,1,2\n", "t.csv:2: row -1"},
        {"row,f1_h2_g,f2_penalty\n4,1,2\n2,2,1\n4,3,0\n", "t.csv:4: row 4 repeats line 2"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
        pmo_err err;
        pmo_err_clear(&err);
        assert_int_equal(select_fails(bad[i].text, "knee", &err), PMO_ERR_PARSE);
        if (strncmp(err.msg, bad[i].expect, strlen(bad[i].expect)) != 0) {
            fail_msg("case %zu: '%s' (expected '%s...')", i, err.msg, bad[i].expect);
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(parse_accepts_the_four_rules),
        cmocka_unit_test(parse_rejects_bad_expressions),
        cmocka_unit_test(knee_of_sqrt_front_is_at_a_quarter),
        cmocka_unit_test(knee_falls_back_to_the_utopia_point),
        cmocka_unit_test(knee_with_three_objectives),
        cmocka_unit_test(weights_epsilon_index_on_a_hand_front),
        cmocka_unit_test(sustaining_on_a_hand_front),
        cmocka_unit_test(straightness_of_fronts),
        cmocka_unit_test(ties_go_to_the_lower_row),
        cmocka_unit_test(objective_columns_and_rows_are_checked),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
