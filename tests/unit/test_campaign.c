/*
 * test_campaign.c -- the campaign's variables, objectives and constraints
 * (campaign/sim/campaign.h): default bounds, a row key against a field key,
 * fixed variables, inverted bounds reported at their line, the graded
 * ordering constraint, objectives equal to a direct closed-loop run, the
 * third objective, the default bounds around the non-optimal set, the
 * sustaining formulation with fix_unvisited and the seeds, and the front
 * reader's NUL check.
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
#include <sys/wait.h>
#include <unistd.h>

#include "campaign.h"
#include "front_io.h"

static size_t field_index(const char *name)
{
    for (size_t k = 0; k < DESIGN_N_VEC; ++k) {
        design_field_desc fd;
        design_field(k, &fd);
        if (strcmp(fd.name, name) == 0) {
            return k;
        }
    }
    fail_msg("no field %s", name);
    return 0;
}

static void bounds_resolve(void **state)
{
    (void)state;
    static pmopt_config cfg;
    pmo_err err;
    assert_int_equal(pmopt_config_load("tests/data/campaign_bounds.ini", &cfg, &err), PMO_OK);
    campaign_vars v;
    assert_int_equal(campaign_vars_resolve(&cfg, &v, &err), PMO_OK);
    size_t k = field_index("drive_normal.powersplit");
    assert_true(v.lo[k] == 0.25 && v.hi[k] == 0.75 && !v.fixed[k]);
    k = field_index("brake_sc.powersplit");
    assert_true(v.lo[k] == 0.0 && v.hi[k] == 1.0);
    k = field_index("b_min");
    assert_true(v.fixed[k] && v.value[k] == 0.3);
    assert_int_equal(v.n_free, DESIGN_N_VEC - 3);
    /* the default fuel-cell bound is 1.25 x its maximum bus current: P_in = 4 x
     * 26 V x 46 A = 4784 W through the converter, whose efficiency falls
     * linearly from 0.98 at 70 % to 0.975 at 100 % of 4.8 kW: P = 4784 (0.98 -
     * (P/4800 - 0.7)/60) in closed form, over 500 V, rounded down to mA */
    k = field_index("drive_normal.i_fcin_A");
    double p_W = 4784.0 * (0.98 + 0.7 / 60.0) / (1.0 + 4784.0 / (4800.0 * 60.0));
    assert_true(v.lo[k] == 0.0);
    assert_true(fabs(v.hi[k] - 1.25 * p_W / 500.0) < 1.25e-3);
}

/* The default bounds hold the built-in non-optimal set (its i_fcin_A up to
 * 11 A, powersplit up to 3), so that it can seed the population as it is. */
static void default_bounds_hold_the_nonoptimal_set(void **state)
{
    (void)state;
    static pmopt_config cfg;
    pmo_err err;
    assert_int_equal(pmopt_config_load("configs/reference.ini", &cfg, &err), PMO_OK);
    campaign_vars v;
    assert_int_equal(campaign_vars_resolve(&cfg, &v, &err), PMO_OK);
    design d;
    design_nonoptimal(&d);
    double x[DESIGN_N_VEC];
    design_to_vector(&d, x);
    for (size_t k = 0; k < DESIGN_N_VEC; ++k) {
        if (x[k] < v.lo[k] || x[k] > v.hi[k]) {
            fail_msg("%s = %g outside %g .. %g", design_field_name(k), x[k], v.lo[k], v.hi[k]);
        }
    }
}

/* The sustaining formulation: the initial SoCs fixed at [sim]'s, an eighth
 * constraint |dE_store| - tol, f2 the fuel cell's degradation of the same
 * run; fix_unvisited fixes the six fields of every mode the seed never
 * enters; a seed outside the bounds is clamped. */
static void sustaining_formulation(void **state)
{
    (void)state;
    static pmopt_config cfg;
    pmo_err err;
    assert_int_equal(pmopt_config_load("configs/durability.ini", &cfg, &err), PMO_OK);
    cycle cyc;
    assert_int_equal(pmopt_config_load_cycle(&cfg, NULL, &cyc, &err), PMO_OK);
    campaign c;
    assert_int_equal(campaign_create(&c, &cfg, &cyc, 1, &err), PMO_OK);
    assert_int_equal(c.n_con, 8);
    assert_true(c.sustaining && c.sustain_tol_kJ == 19.0);
    assert_string_equal(campaign_obj_name(&c, 1), "f2_fc_degradation_pct");
    assert_string_equal(campaign_con_name(&c, 7), "g_sustain_kJ");
    size_t kb = DESIGN_F_SOC_BAT_INIT, ks = DESIGN_F_SOC_SC_INIT;
    assert_true(c.vars.fixed[kb] && c.vars.value[kb] == cfg.sim.soc_bat_init_frac);
    assert_true(c.vars.fixed[ks] && c.vars.value[ks] == cfg.sim.soc_sc_init_frac);
    assert_int_equal(c.vars.n_free, DESIGN_N_VEC - 2);
    design d;
    design_nonoptimal(&d);
    d.ctrl.ts_s = cfg.sim.ts_s;
    double x[DESIGN_N_VEC], f[CAMPAIGN_MAX_OBJ], g[CAMPAIGN_MAX_CON];
    assert_int_equal(campaign_seed(&c, &d, x), 0);
    assert_int_equal(campaign_eval(x, f, g, 0, &c), 0);
    sim_setup aging = c.setup;
    aging.aging = true;
    sim_result r;
    assert_int_equal(sim_run(&aging, &d, PLANT_FIDELITY_FAST, &c.ws[0], NULL, NULL, &r, &err),
                     PMO_OK);
    assert_memory_equal(&f[1], &r.fc_degradation_pct, sizeof f[1]);
    assert_true(fabs(g[7] - (fabs(r.de_store_J) / 1e3 - 19.0)) < 1e-9);
    assert_true(g[7] > 0.0); /* the non-optimal set drains its storages */
    /* fix_unvisited from the non-optimal set: it enters 5 of the 14 modes */
    bool fixed_modes[PM_N_MODES];
    size_t n_fixed = 0;
    assert_int_equal(campaign_fix_unvisited(&c, &d, fixed_modes, &n_fixed, &err), PMO_OK);
    size_t visited = 0;
    for (size_t m = 0; m < PM_N_MODES; ++m) {
        visited += r.mode_samples[m] > 0;
        assert_true(fixed_modes[m] == (r.mode_samples[m] == 0));
    }
    assert_int_equal(n_fixed, PM_N_MODES - visited);
    assert_int_equal(c.vars.n_free, DESIGN_N_VEC - 2 - PM_ROW_WIDTH * n_fixed);
    /* a seed outside the bounds is clamped into them */
    d.ctrl.b_min = 0.05;
    assert_int_equal(campaign_seed(&c, &d, x), 1);
    campaign_destroy(&c);
    cycle_free(&cyc);
    /* bounds for an initial SoC are refused in this formulation */
    cfg.bounds.n[DESIGN_F_SOC_BAT_INIT] = 2;
    cfg.bounds.v[DESIGN_F_SOC_BAT_INIT][0] = 0.4;
    cfg.bounds.v[DESIGN_F_SOC_BAT_INIT][1] = 0.8;
    campaign_vars v;
    assert_int_equal(campaign_vars_resolve(&cfg, &v, &err), PMO_ERR_PARSE);
    assert_non_null(strstr(err.msg, "plant state in the sustaining formulation"));
}

static void inverted_bounds_name_their_line(void **state)
{
    (void)state;
    static pmopt_config cfg;
    pmo_err err;
    assert_int_equal(pmopt_config_load("tests/data/campaign_bounds_inverted.ini", &cfg, &err),
                     PMO_OK);
    campaign_vars v;
    assert_int_equal(campaign_vars_resolve(&cfg, &v, &err), PMO_ERR_PARSE);
    assert_non_null(strstr(err.msg, "tests/data/campaign_bounds_inverted.ini:9: "));
    assert_non_null(strstr(err.msg, "b_max"));
}

static void objectives_and_constraints(void **state)
{
    (void)state;
    static pmopt_config cfg;
    pmo_err err;
    cycle cyc;
    assert_int_equal(pmopt_config_load("configs/reference.ini", &cfg, &err), PMO_OK);
    assert_int_equal(pmopt_config_load_cycle(&cfg, NULL, &cyc, &err), PMO_OK);
    campaign c;
    assert_int_equal(campaign_create(&c, &cfg, &cyc, 1, &err), PMO_OK);
    /* the non-optimal set as an NSGA-II vector (all variables are free here) */
    assert_int_equal(c.vars.n_free, DESIGN_N_VEC);
    design pp;
    design_nonoptimal(&pp);
    double x[DESIGN_N_VEC];
    design_to_vector(&pp, x);
    double f[CAMPAIGN_MAX_OBJ], g[CAMPAIGN_MAX_CON];
    assert_int_equal(campaign_eval(x, f, g, 0, &c), 0);
    sim_result r;
    assert_int_equal(sim_run(&c.setup, &pp, PLANT_FIDELITY_FAST, &c.ws[0], NULL, NULL, &r, &err),
                     PMO_OK);
    assert_memory_equal(&f[0], &(double){r.fuel_J / 1e3}, sizeof f[0]);
    assert_true(fabs(r.fuel_J - r.h2_kg * 120e6) <= 1e-9 * r.fuel_J);
    assert_int_equal(c.n_con, 7);
    assert_memory_equal(&f[1], &r.penalty, sizeof f[1]);
    assert_true(fabs(r.penalty - (fabs(r.dsoc_bat) + fabs(r.dsoc_sc))) < 1e-15);
    for (size_t k = 0; k < c.n_con; ++k) {
        assert_true(g[k] <= 0.0); /* the non-optimal set is feasible */
    }
    assert_true(fabs(g[1] - (0.15 - r.soc_bat_min)) < 1e-15);
    /* B_min above B_max: graded violation, not simulated */
    size_t kmin = field_index("b_min"), kmax = field_index("b_max");
    x[kmin] = 0.7;
    x[kmax] = 0.65;
    assert_int_equal(campaign_eval(x, f, g, 0, &c), 0);
    double h = pp.ctrl.soc_hyst;
    assert_true(fabs(g[5] - (2.0 * h + 1e-9 + 0.05)) < 1e-12);
    assert_true(f[0] > 1e29);
    campaign_destroy(&c);
    /* a third objective: the battery current's RMS */
    snprintf(cfg.optimize.f3, sizeof cfg.optimize.f3, "i_bat_rms");
    assert_int_equal(campaign_create(&c, &cfg, &cyc, 1, &err), PMO_OK);
    assert_int_equal(c.n_obj, 3);
    design_to_vector(&pp, x);
    assert_int_equal(campaign_eval(x, f, g, 0, &c), 0);
    assert_memory_equal(&f[2], &r.i_bat_rms_A, sizeof f[2]);
    assert_string_equal(campaign_obj_name(&c, 2), "f3_i_bat_rms_A");
    campaign_destroy(&c);
    cycle_free(&cyc);
}

static void front_reader_rejects_nul_bytes(void **state)
{
    (void)state;
    static const char text[] = "row,f1_j_fc_kJ\n0,11\0garbage\n";
    pmopt_front fr;
    pmo_err err;
    assert_int_equal(pmopt_front_parse(text, sizeof text - 1, "front.csv", &fr, &err),
                     PMO_ERR_PARSE);
    assert_string_equal(err.msg, "front.csv:2: NUL byte (expected text)");
    static const char ok[] = "row,f1_j_fc_kJ\n0,11\n1,nan\n";
    assert_int_equal(pmopt_front_parse(ok, sizeof ok - 1, "front.csv", &fr, &err), PMO_OK);
    assert_int_equal(fr.n_rows, 2);
    assert_true(pmopt_front_at(&fr, 0, 1) == 11.0 && isnan(pmopt_front_at(&fr, 1, 1)));
    pmopt_front_free(&fr);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(bounds_resolve),
        cmocka_unit_test(inverted_bounds_name_their_line),
        cmocka_unit_test(default_bounds_hold_the_nonoptimal_set),
        cmocka_unit_test(sustaining_formulation),
        cmocka_unit_test(objectives_and_constraints),
        cmocka_unit_test(front_reader_rejects_nul_bytes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
