/*
 * test_benchmark.c -- campaign_dp and campaign_ecms (campaign/workflows/benchmark.h)
 * called as a library, on tests/data/cfg_small.ini (130 s cycle, 0.05 s).
 *
 * 1. Bad input comes back as PMO_ERR_PARSE / PMO_ERR_ARG with one line that
 *    names the file and line ("FILE:LINE: ...") or the option ("--set: ...",
 *    "--soc-bat-init: ...", "--stage-s: ...", "--grid-bat ...",
 *    "--decision-s: ..."), and the output directory is not created.
 * 2. A problem no policy can meet (a load spike) is PMO_ERR_INFEASIBLE with
 *    "infeasible: ... t_s=20", and an ECMS target out of reach is
 *    PMO_ERR_INFEASIBLE with the closest factor in the outcome; neither
 *    writes anything.
 * 3. A DP and an ECMS run: the outcome's report is DIR/dp.txt (ecms.txt)
 *    byte for byte, its numbers are the outcome's fields, the overrides are
 *    listed as set= lines, the convergence study refines towards the
 *    requested grid, and ECMS ends within its tolerance of the target.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "benchmark.h"
#include "test_util.h"
#include "units.h"

static char g_tmp[600];

static int setup(void **state)
{
    (void)state;
    if (scratch_dir_create(g_tmp, sizeof g_tmp, "test_benchmark") != 0) {
        return -1;
    }
    char path[800];
    snprintf(path, sizeof path, "%s/spike.csv", g_tmp);
    FILE *fp = fopen(path, "w");
    if (fp == NULL) {
        return -1;
    }
    /* 0 -> 45 m/s at 15 m/s^2 (the steepest a cycle may hold): beyond what the
     * three converters carry from the stage at 20 s on */
    fputs("time_s,speed_mps\n0,0\n20,0\n23,45\n40,45\n60,0\n", fp);
    return fclose(fp) == 0 ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    return scratch_dir_remove(g_tmp);
}

/* A small DP: 9 x 11 grid, 9 battery levels, 5 s stages. */
static void dp_request_small(benchmark_dp_request *rq, const char *out_dir)
{
    benchmark_inputs_init(&rq->in);
    rq->in.config_path = "tests/data/cfg_small.ini";
    rq->in.out_dir = out_dir;
    dp_options_default(&rq->opt);
    rq->opt.n_soc_bat = 9;
    rq->opt.n_soc_sc = 11;
    rq->opt.controls.n_i_bat = 9;
    rq->opt.stage_s = 5.0;
    rq->opt.threads = 1;
}

static void ecms_request_small(benchmark_ecms_request *rq, const char *out_dir)
{
    benchmark_inputs_init(&rq->in);
    rq->in.config_path = "tests/data/cfg_small.ini";
    rq->in.out_dir = out_dir;
    ecms_options_default(&rq->opt);
}

/* err->msg is one line starting with 'prefix' and holding 'needle'. */
static void check_message(const pmo_err *err, const char *prefix, const char *needle)
{
    if (strncmp(err->msg, prefix, strlen(prefix)) != 0 || strstr(err->msg, needle) == NULL ||
        strchr(err->msg, '\n') != NULL) {
        fail_msg("message '%s' (expected '%s...%s...')", err->msg, prefix, needle);
    }
}

static void bad_input_writes_nothing(void **state)
{
    (void)state;
    static benchmark_dp_outcome dout;
    static benchmark_ecms_outcome eout;
    char dir[800];
    snprintf(dir, sizeof dir, "%s/bad", g_tmp);
    const char *bad_set[] = {"battery.capacity_Ah=abc"};
    static const struct {
        const char *config;
        int what;            /* 0 as is, 1 --set, 2 SoC, 3 stage, 4 memory, 5 cycle */
        pmo_status want;
        const char *prefix, *needle;
    } cases[] = {
        {"tests/data/bad_cfg_neg_capacity.ini", 0, PMO_ERR_PARSE,
         "tests/data/bad_cfg_neg_capacity.ini:22: ", "capacity_Ah = -13.7 out of range"},
        {"tests/data/absent.ini", 0, PMO_ERR_PARSE, "tests/data/absent.ini:0: ", "cannot open"},
        {"tests/data/cfg_small.ini", 1, PMO_ERR_PARSE, "--set: battery.capacity_Ah=abc: ",
         "not a number"},
        {"tests/data/cfg_small.ini", 2, PMO_ERR_ARG, "--soc-bat-init: 0.99 ", "SoC window"},
        {"tests/data/cfg_small.ini", 3, PMO_ERR_ARG, "--stage-s: 7 ", "does not divide"},
        {"tests/data/cfg_small.ini", 4, PMO_ERR_ARG, "--grid-bat 2001 --grid-sc 2001: ",
         "MiB cap"},
        {"tests/data/cfg_small.ini", 5, PMO_ERR_PARSE, "tests/data/bad_cycle_inf.csv:3: ",
         "not finite"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; ++k) {
        benchmark_dp_request rq;
        dp_request_small(&rq, dir);
        rq.in.config_path = cases[k].config;
        if (cases[k].what == 1) {
            rq.in.sets = bad_set;
            rq.in.n_sets = 1;
        } else if (cases[k].what == 2) {
            rq.in.soc_bat_init = 0.99;
        } else if (cases[k].what == 3) {
            rq.opt.stage_s = 7.0;
        } else if (cases[k].what == 4) {
            rq.opt.n_soc_bat = 2001;
            rq.opt.n_soc_sc = 2001;
            rq.opt.stage_s = 0.05;
        } else if (cases[k].what == 5) {
            rq.in.cycle_path = "tests/data/bad_cycle_inf.csv";
        }
        pmo_err err;
        pmo_err_clear(&err);
        pmo_status st = campaign_dp(&rq, &dout, &err);
        if (st != cases[k].want) {
            fail_msg("dp case %zu: status %d (want %d): %s", k, (int)st, (int)cases[k].want,
                     err.msg);
        }
        check_message(&err, cases[k].prefix, cases[k].needle);
        assert_false(exists(dir));
        /* the same inputs through ECMS (its own options are fine) */
        if (cases[k].what <= 2 || cases[k].what == 5) {
            benchmark_ecms_request eq;
            ecms_request_small(&eq, dir);
            eq.in = rq.in;
            pmo_err_clear(&err);
            assert_int_equal(campaign_ecms(&eq, &eout, &err), cases[k].want);
            check_message(&err, cases[k].prefix, cases[k].needle);
            assert_false(exists(dir));
        }
    }
    benchmark_ecms_request eq;
    ecms_request_small(&eq, dir);
    eq.opt.decision_s = 0.07;
    pmo_err err;
    pmo_err_clear(&err);
    assert_int_equal(campaign_ecms(&eq, &eout, &err), PMO_ERR_ARG);
    check_message(&err, "--decision-s: 0.07 ", "multiple of the 0.05 s sample time");
    assert_false(exists(dir));
}

static void infeasible_writes_nothing(void **state)
{
    (void)state;
    static benchmark_dp_outcome dout;
    static benchmark_ecms_outcome eout;
    char dir[800], cyc[800];
    snprintf(dir, sizeof dir, "%s/infeasible", g_tmp);
    snprintf(cyc, sizeof cyc, "%s/spike.csv", g_tmp);
    benchmark_dp_request rq;
    dp_request_small(&rq, dir);
    rq.in.config_path = "configs/reference.ini";
    rq.in.cycle_path = cyc;
    rq.opt.stage_s = 1.0;
    pmo_err err;
    pmo_err_clear(&err);
    assert_int_equal(campaign_dp(&rq, &dout, &err), PMO_ERR_INFEASIBLE);
    check_message(&err, "infeasible: ", "t_s=20");
    assert_false(exists(dir));

    /* 5 MJ out of the storages of a 130 s cycle: no factor gets there */
    benchmark_ecms_request eq;
    ecms_request_small(&eq, dir);
    eq.in.de_store_kJ = -5000.0;
    pmo_err_clear(&err);
    assert_int_equal(campaign_ecms(&eq, &eout, &err), PMO_ERR_INFEASIBLE);
    check_message(&err, "no equivalence factor ends within 2 kJ", "target of -5000.000 kJ");
    assert_false(eout.res.converged);
    assert_true(eout.res.iterations >= 2);
    assert_false(exists(dir));
}

/* The report file is the outcome's text, byte for byte. */
static void report_is_file(const char *dir, const char *name, const char *report)
{
    char path[900];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    size_t len = 0;
    char *text = read_text(path, &len);
    assert_non_null(text);
    assert_int_equal(len, strlen(report));
    assert_string_equal(text, report);
    free(text);
}

static void dp_and_ecms_runs(void **state)
{
    (void)state;
    static benchmark_dp_outcome dout;
    static benchmark_ecms_outcome eout;
    char dir[800];
    snprintf(dir, sizeof dir, "%s/dp", g_tmp);
    benchmark_dp_request rq;
    dp_request_small(&rq, dir);
    const char *sets[] = {"supercap.r2_module_Ohm=1e9"};
    rq.in.sets = sets;
    rq.in.n_sets = 1;
    pmo_err err;
    pmo_err_clear(&err);
    if (campaign_dp(&rq, &dout, &err) != PMO_OK) {
        fail_msg("campaign_dp: %s", err.msg);
    }
    report_is_file(dir, "dp.txt", dout.report);
    assert_non_null(strstr(dout.report, "config_hash="));
    assert_non_null(strstr(dout.report, "\nset=supercap.r2_module_Ohm=1e9\ncycle="));
    assert_non_null(strstr(dout.report, "grid=9x11\n"));
    assert_true(fabs(value_of(dout.report, "h2_g") - dout.h2_kg * 1e3) < 1e-6);
    assert_true(fabs(value_of(dout.report, "fast_j_fc_kJ") - dout.fast.j_fc_J / PMO_J_PER_KJ) <
                1e-6);
    assert_true(fabs(dout.e_total_J - (dout.j_fc_J - dout.de_store_J)) < 1.0);
    assert_int_equal(dout.threads, 1);
    /* coarse to fine, ending at the requested grid */
    for (size_t l = 0; l + 1 < BENCHMARK_DP_LEVELS; ++l) {
        assert_true(dout.levels[l].n_soc_bat <= dout.levels[l + 1].n_soc_bat);
        assert_true(dout.levels[l].n_soc_sc <= dout.levels[l + 1].n_soc_sc);
    }
    assert_int_equal(dout.levels[BENCHMARK_DP_LEVELS - 1].n_soc_bat, 9);
    assert_int_equal(dout.levels[BENCHMARK_DP_LEVELS - 1].n_soc_sc, 11);
    assert_true(dout.levels[BENCHMARK_DP_LEVELS - 1].cost_J == dout.cost_J);
    const char *files[] = {"trace.csv", "policy.csv", "cost_to_go.csv", "convergence.csv",
                           "dp.gp"};
    for (size_t f = 0; f < sizeof files / sizeof files[0]; ++f) {
        char p[900];
        snprintf(p, sizeof p, "%s/%s", dir, files[f]);
        if (!exists(p)) {
            fail_msg("%s missing", p);
        }
    }

    snprintf(dir, sizeof dir, "%s/ecms", g_tmp);
    benchmark_ecms_request eq;
    ecms_request_small(&eq, dir);
    pmo_err_clear(&err);
    if (campaign_ecms(&eq, &eout, &err) != PMO_OK) {
        fail_msg("campaign_ecms: %s", err.msg);
    }
    report_is_file(dir, "ecms.txt", eout.report);
    assert_null(strstr(eout.report, "set="));
    assert_true(eout.res.converged);
    assert_true(fabs(eout.res.run.de_store_J - eout.prob.de_store_target_J) <=
                eq.opt.de_store_tol_J);
    assert_true(fabs(value_of(eout.report, "s") - eout.res.s) <= 1e-8 * fabs(eout.res.s));
    assert_true(fabs(value_of(eout.report, "dyn_j_fc_kJ") - eout.dyn.j_fc_J / PMO_J_PER_KJ) <
                1e-6);
    char p[900];
    snprintf(p, sizeof p, "%s/trace.csv", dir);
    assert_true(exists(p));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(bad_input_writes_nothing),
        cmocka_unit_test(infeasible_writes_nothing),
        cmocka_unit_test(dp_and_ecms_runs),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
