/*
 * test_ecms.c -- ECMS (baselines/ecms.h) and the DP bound against the other
 * controllers on the reference NEDC (configs/reference.ini), objective J_FC.
 *
 * 1. ECMS reaches its stored-energy target within its tolerance, for the
 *    charge-sustaining target and for -300 kJ; the factor found is the
 *    fuel cell's bus-energy price order (0.5 .. 3 J/J).
 * 2. The DP optimum is the bound: on its model it uses no more J_FC than
 *    ECMS (0.1 s decisions) at the same target, and no more than the
 *    rule-based controller's non-optimal set at that set's own stored-energy
 *    change (the DP is solved for that target).
 * 3. The DP policy replayed on the fast plant (RC networks and every loss
 *    included) stays within 0.5 % of the model's J_FC and 5 kJ of its
 *    stored-energy target, and the dynamic plant within 0.5 % of the fast
 *    one; ECMS on the dynamic plant likewise.
 * 4. 'pmopt ecms' through $PMOPT on tests/data/cfg_small.ini: stdout is
 *    DIR/ecms.txt followed by out=DIR, --set is listed as a set= line; a
 *    target out of reach exits 1 naming it and writes nothing; a decision
 *    period that is not a multiple of the sample time exits 2 with one line
 *    and writes nothing.
 * The rule-based closed loop (campaign/sim/sim.h) is used in one helper only.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "test_util.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "config.h"
#include "dp.h"
#include "ecms.h"
#include "sim.h"
#include "units.h"

typedef struct fixture {
    pmopt_config cfg;
    cycle cyc;
    veh_demand load;
    double soc_bat_init, soc_sc_init; /* the non-optimal set's */
    double rb_j_fc_J, rb_h2_kg, rb_de_store_J;
} fixture;

/* The rule-based controller's non-optimal set in closed loop on the fast
 * plant: its J_FC, hydrogen, stored-energy change and initial SoCs. */
static int rule_based_run(fixture *fx)
{
    design pp;
    design_nonoptimal(&pp);
    pp.ctrl.ts_s = fx->cfg.sim.ts_s;
    sim_setup setup = {.plant = &fx->cfg.plant, .load = &fx->load,
                       .alpha = fx->cfg.objective.alpha, .beta = fx->cfg.objective.beta};
    sim_workspace ws;
    sim_workspace_init(&ws);
    sim_result res;
    pmo_err err;
    if (sim_run(&setup, &pp, PLANT_FIDELITY_FAST, &ws, NULL, NULL, &res, &err) != PMO_OK) {
        fprintf(stderr, "rule-based run: %s\n", err.msg);
        return -1;
    }
    fx->rb_de_store_J = res.de_store_J;
    fx->rb_j_fc_J = res.j_fc_J;
    fx->rb_h2_kg = res.h2_kg;
    fx->soc_bat_init = pp.soc_bat_init;
    fx->soc_sc_init = pp.soc_sc_init;
    sim_workspace_free(&ws);
    return 0;
}

static int setup_reference(void **state)
{
    static fixture fx; /* test-process fixture, not library state */
    pmo_err err;
    if (pmopt_config_load("configs/reference.ini", &fx.cfg, &err) != PMO_OK ||
        pmopt_config_load_cycle(&fx.cfg, NULL, &fx.cyc, &err) != PMO_OK ||
        veh_demand_create(&fx.cfg.veh, &fx.cyc, fx.cfg.sim.ts_s, &fx.load, &err) != PMO_OK) {
        fprintf(stderr, "setup: %s\n", err.msg);
        return -1;
    }
    if (rule_based_run(&fx) != 0) {
        return -1;
    }
    *state = &fx;
    return 0;
}

static int teardown_reference(void **state)
{
    fixture *fx = *state;
    veh_demand_free(&fx->load);
    cycle_free(&fx->cyc);
    return 0;
}

static bl_problem problem(const fixture *fx, double target_J)
{
    bl_problem p = {&fx->cfg.plant, &fx->load, fx->soc_bat_init, fx->soc_sc_init,
                    BL_OBJECTIVE_J_FC, target_J};
    return p;
}

static void ecms_ok(const bl_problem *p, ecms_result *r)
{
    ecms_options o;
    ecms_options_default(&o);
    pmo_err err;
    if (ecms_solve(p, &o, r, &err) != PMO_OK) {
        fail_msg("ecms_solve: %s", err.msg);
    }
    printf("ecms target %.1f kJ: s %.5f after %zu runs, J_FC %.2f kJ, de_store %.3f kJ\n",
           p->de_store_target_J / 1e3, r->s, r->iterations, r->run.j_fc_J / 1e3,
           r->run.de_store_J / 1e3);
    assert_true(r->converged);
    assert_true(fabs(r->run.de_store_J - p->de_store_target_J) <= o.de_store_tol_J);
    assert_true(r->s > 0.5 && r->s < 3.0);
    assert_true(r->run.e_unmet_J < 1.0);
}

static void dp_ok(const bl_problem *p, size_t nb, size_t ns, dp_result *r)
{
    dp_options o;
    dp_options_default(&o);
    o.n_soc_bat = nb;
    o.n_soc_sc = ns;
    o.stage_s = 5.0;
    pmo_err err;
    if (dp_solve(p, &o, r, &err) != PMO_OK) {
        fail_msg("dp_solve: %s", err.msg);
    }
    printf("dp %zux%zu target %.1f kJ: J_FC %.2f kJ, de_store %.3f kJ, %.2f s\n", nb, ns,
           p->de_store_target_J / 1e3, r->j_fc_J / 1e3, r->de_store_J / 1e3, r->wall_s);
}

static void ecms_reaches_its_targets(void **state)
{
    const fixture *fx = *state;
    bl_problem p = problem(fx, 0.0);
    ecms_result r;
    ecms_ok(&p, &r);
    p.de_store_target_J = -300e3;
    ecms_result r2;
    ecms_ok(&p, &r2);
    /* drawing 300 kJ from the storages saves fuel-cell energy */
    assert_true(r2.run.j_fc_J < r.run.j_fc_J - 200e3);
}

static void dp_bounds_ecms_and_rule_based_and_replays(void **state)
{
    const fixture *fx = *state;
    bl_problem p = problem(fx, 0.0);
    ecms_result e;
    ecms_ok(&p, &e);
    dp_result d;
    dp_ok(&p, 81, 97, &d);
    assert_true(d.j_fc_J < e.run.j_fc_J);
    assert_true(fabs(d.de_store_J) < 5e3);

    /* the policy on the plants */
    bl_run_result fast, dyn, e_dyn;
    pmo_err err;
    assert_int_equal(dp_replay(&d, BL_PLANT_FAST, NULL, NULL, &fast, &err), PMO_OK);
    assert_int_equal(dp_replay(&d, BL_PLANT_DYNAMIC, NULL, NULL, &dyn, &err), PMO_OK);
    printf("dp replay: fast J_FC %.2f kJ de_store %.3f kJ; dynamic %.2f kJ %.3f kJ\n",
           fast.j_fc_J / 1e3, fast.de_store_J / 1e3, dyn.j_fc_J / 1e3, dyn.de_store_J / 1e3);
    assert_true(fabs(fast.j_fc_J - d.j_fc_J) < 0.005 * d.j_fc_J);
    assert_true(fabs(fast.de_store_J) < 5e3);
    assert_true(fast.e_unmet_J < 1.0);
    assert_true(fabs(dyn.j_fc_J - fast.j_fc_J) < 0.005 * fast.j_fc_J);
    ecms_options eo;
    ecms_options_default(&eo);
    assert_int_equal(ecms_simulate(&p, &eo, e.s, BL_PLANT_DYNAMIC, NULL, NULL, &e_dyn, &err),
                     PMO_OK);
    assert_true(fabs(e_dyn.j_fc_J - e.run.j_fc_J) < 0.005 * e.run.j_fc_J);
    dp_result_free(&d);

    /* the rule-based set at its own stored-energy change */
    p.de_store_target_J = fx->rb_de_store_J;
    dp_ok(&p, 61, 73, &d);
    printf("rule-based: J_FC %.2f kJ at de_store %.3f kJ\n", fx->rb_j_fc_J / 1e3,
           fx->rb_de_store_J / 1e3);
    assert_true(d.de_store_J >= fx->rb_de_store_J - 5e3);
    assert_true(d.j_fc_J < fx->rb_j_fc_J);
    dp_result_free(&d);
}

static void cli_outputs_and_failures(void **state)
{
    (void)state;
    char tmp[600];
    assert_int_equal(scratch_dir_create(tmp, sizeof tmp, "test_ecms"), 0);
    static run_result r;
    char args[2048], dir[800], path[900];
    snprintf(dir, sizeof dir, "%s/e1", tmp);
    snprintf(args, sizeof args,
             "ecms tests/data/cfg_small.ini --set supercap.r2_module_Ohm=1e9 --out %s", dir);
    run_pmopt_in(tmp, "", args, &r);
    if (r.rc != 0) {
        fail_msg("pmopt %s: rc %d: %s", args, r.rc, r.err);
    }
    snprintf(path, sizeof path, "%s/ecms.txt", dir);
    char *report = read_text(path, NULL);
    assert_non_null(report);
    char want[TEST_OUT_CAP];
    snprintf(want, sizeof want, "%sout=%s\n", report != NULL ? report : "", dir);
    assert_string_equal(r.out, want);
    assert_non_null(strstr(report, "\nset=supercap.r2_module_Ohm=1e9\ncycle="));
    assert_true(value_of(report, "converged") == 1.0);
    free(report);
    snprintf(path, sizeof path, "%s/trace.csv", dir);
    assert_true(exists(path));

    snprintf(dir, sizeof dir, "%s/e2", tmp);
    snprintf(args, sizeof args, "ecms tests/data/cfg_small.ini --de-store-kJ -5000 --out %s",
             dir);
    run_pmopt_in(tmp, "", args, &r);
    if (r.rc != 1 || r.out[0] != '\0' || count_lines(r.err) != 1 ||
        strncmp(r.err, "pmopt ecms: no equivalence factor", 33) != 0 || exists(dir)) {
        fail_msg("pmopt %s: rc %d, stdout '%s', stderr '%s'", args, r.rc, r.out, r.err);
    }
    snprintf(args, sizeof args, "ecms tests/data/cfg_small.ini --decision-s 0.07 --out %s", dir);
    run_pmopt_in(tmp, "", args, &r);
    if (r.rc != 2 || r.out[0] != '\0' || count_lines(r.err) != 1 ||
        strncmp(r.err, "--decision-s: 0.07 ", 19) != 0 || exists(dir)) {
        fail_msg("pmopt %s: rc %d, stdout '%s', stderr '%s'", args, r.rc, r.out, r.err);
    }
    assert_int_equal(scratch_dir_remove(tmp), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(ecms_reaches_its_targets),
        cmocka_unit_test(dp_bounds_ecms_and_rule_based_and_replays),
        cmocka_unit_test(cli_outputs_and_failures),
    };
    return cmocka_run_group_tests(tests, setup_reference, teardown_reference);
}
