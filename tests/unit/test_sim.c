/*
 * test_sim.c -- the closed loop (campaign/sim/sim.h) on the reference NEDC with the
 * non-optimal parameter set: energy balance of the fast fidelity (source
 * energy minus losses equals the load, computed independently), agreement of
 * the fast and dynamic fidelities (J_FC within 2 %, each dSoC within 0.5
 * percentage points), the non-optimal set meets the load and keeps both SoCs
 * inside their bounds, runs are bit-reproducible in any thread, and a plant
 * failure is reported, not crashed on.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <string.h>

#include "config.h"
#include "sim.h"

typedef struct fixture {
    pmopt_config cfg;
    cycle cyc;
    veh_demand load;
    design pp;
    sim_setup setup;
} fixture;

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
    design_nonoptimal(&fx.pp);
    fx.pp.ctrl.ts_s = fx.cfg.sim.ts_s;
    fx.setup = (sim_setup){.plant = &fx.cfg.plant, .load = &fx.load,
                           .alpha = fx.cfg.objective.alpha, .beta = fx.cfg.objective.beta,
                           .skip_energy_detail = false};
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

static void run_ok(const fixture *fx, plant_fidelity f, sim_result *res)
{
    sim_workspace ws;
    sim_workspace_init(&ws);
    pmo_err err;
    pmo_err_clear(&err);
    pmo_status st = sim_run(&fx->setup, &fx->pp, f, &ws, NULL, NULL, res, &err);
    sim_workspace_free(&ws);
    if (st != PMO_OK) {
        fail_msg("sim_run(%s): %s", plant_fidelity_name(f), err.msg);
    }
}

static void fast_energy_balance(void **state)
{
    const fixture *fx = *state;
    sim_result r;
    run_ok(fx, PLANT_FIDELITY_FAST, &r);
    /* fuel-cell energy + energy taken from the storages - all losses = load */
    double lhs_J = r.j_fc_J + r.e_bat_store_J + r.e_sc_store_J - r.e_loss_dcdc_J -
                   r.e_loss_storage_J;
    printf("fast balance: J_FC %.1f kJ + bat %.1f + sc %.1f - dcdc %.1f - storage %.1f = %.1f "
           "kJ, load %.1f kJ\n",
           r.j_fc_J / 1e3, r.e_bat_store_J / 1e3, r.e_sc_store_J / 1e3, r.e_loss_dcdc_J / 1e3,
           r.e_loss_storage_J / 1e3, lhs_J / 1e3, r.e_load_J / 1e3);
    assert_true(fabs(lhs_J - r.e_load_J) <= 0.005 * r.e_load_J);
    /* the load delivered is the demand of the backward vehicle */
    assert_true(fabs(r.e_load_J - r.e_demand_J) <= 1e-9 * r.e_demand_J);
    /* and it is the paper's NEDC energy (eq 3, 3821 kJ +- 1 %) */
    assert_true(fabs(r.e_demand_J - 3821e3) <= 0.01 * 3821e3);
}

static void nonoptimal_meets_load_within_bounds(void **state)
{
    const fixture *fx = *state;
    sim_result r;
    run_ok(fx, PLANT_FIDELITY_FAST, &r);
    const plant_params *pl = &fx->cfg.plant;
    printf("non-optimal: unmet %.3g kJ, soc_bat %.4f..%.4f, soc_sc %.4f..%.4f\n",
           r.e_unmet_J / 1e3, r.soc_bat_min, r.soc_bat_max, r.soc_sc_min, r.soc_sc_max);
    assert_true(r.e_unmet_J <= 1e-6);
    assert_true(r.soc_bat_min >= pl->bat.soc_min_frac && r.soc_bat_max <= pl->bat.soc_max_frac);
    assert_true(r.soc_sc_min >= pl->sc.soc_min_frac && r.soc_sc_max <= pl->sc.soc_max_frac);
    assert_true(r.i_fc_min_A >= 0.0 && r.i_fc_max_A <= pl->fc.i_max_A);
}

static void fast_and_dynamic_agree(void **state)
{
    const fixture *fx = *state;
    sim_result f, d;
    run_ok(fx, PLANT_FIDELITY_FAST, &f);
    run_ok(fx, PLANT_FIDELITY_DYNAMIC, &d);
    printf("fast: J_FC %.3f kJ dSoC_b %.5f dSoC_sc %.5f; dynamic: J_FC %.3f kJ dSoC_b %.5f "
           "dSoC_sc %.5f, bus deviation %.3g, %ld CVODE steps\n",
           f.j_fc_J / 1e3, f.dsoc_bat, f.dsoc_sc, d.j_fc_J / 1e3, d.dsoc_bat, d.dsoc_sc,
           d.bus_dev_max_frac, d.cvode_steps);
    assert_true(fabs(f.j_fc_J - d.j_fc_J) <= 0.02 * d.j_fc_J);
    assert_true(fabs(f.dsoc_bat - d.dsoc_bat) <= 0.005);
    assert_true(fabs(f.dsoc_sc - d.dsoc_sc) <= 0.005);
    /* dynamic balance at the terminals: sources - converter losses = bus energy
     * (the converters' stored energy is a few joules) */
    double lhs_J = d.j_fc_J + d.e_bat_J + d.e_sc_J - d.e_loss_dcdc_J;
    assert_true(fabs(lhs_J - d.e_load_J) <= 0.005 * d.e_load_J);
    assert_true(d.bus_dev_max_frac < 0.01);
}

static void reproducible_in_threads(void **state)
{
    const fixture *fx = *state;
    sim_result serial, par[2];
    run_ok(fx, PLANT_FIDELITY_FAST, &serial);
#pragma omp parallel for num_threads(2)
    for (int i = 0; i < 2; ++i) {
        sim_workspace ws;
        sim_workspace_init(&ws);
        pmo_err err;
        sim_run(&fx->setup, &fx->pp, PLANT_FIDELITY_FAST, &ws, NULL, NULL, &par[i], &err);
        sim_workspace_free(&ws);
    }
    for (int i = 0; i < 2; ++i) {
        assert_memory_equal(&par[i].j_fc_J, &serial.j_fc_J, sizeof serial.j_fc_J);
        assert_memory_equal(&par[i].dsoc_bat, &serial.dsoc_bat, sizeof serial.dsoc_bat);
        assert_memory_equal(&par[i].dsoc_sc, &serial.dsoc_sc, sizeof serial.dsoc_sc);
        assert_memory_equal(&par[i].e_unmet_J, &serial.e_unmet_J, sizeof serial.e_unmet_J);
    }
}

static void energy_detail_does_not_change_the_run(void **state)
{
    const fixture *fx = *state;
    sim_result full, lean;
    run_ok(fx, PLANT_FIDELITY_FAST, &full);
    fixture f2 = *fx;
    f2.setup.skip_energy_detail = true;
    run_ok(&f2, PLANT_FIDELITY_FAST, &lean);
    assert_memory_equal(&lean.j_fc_J, &full.j_fc_J, sizeof full.j_fc_J);
    assert_memory_equal(&lean.h2_kg, &full.h2_kg, sizeof full.h2_kg);
    assert_memory_equal(&lean.penalty, &full.penalty, sizeof full.penalty);
    assert_memory_equal(&lean.soc_sc_min, &full.soc_sc_min, sizeof full.soc_sc_min);
    assert_memory_equal(&lean.i_bat_rms_A, &full.i_bat_rms_A, sizeof full.i_bat_rms_A);
    assert_true(isnan(lean.e_loss_storage_J) && !isnan(full.e_loss_storage_J));
}

/* The storages' losses by two independent routes: the drop of their stored
 * energy (a state function of the end states) minus the energy at their
 * terminals, against the dissipation the fast plant sums sample by sample
 * (the battery's RC capacitors hold the small rest).  And the sources'
 * energy e_total = J_FC - dE_store covers the load and every loss. */
static void storage_losses_by_two_routes(void **state)
{
    const fixture *fx = *state;
    sim_result r;
    run_ok(fx, PLANT_FIDELITY_FAST, &r);
    double by_state_J = r.e_loss_bat_J + r.e_loss_sc_J;
    printf("storage losses: by stored energy %.3f kJ (bat %.3f, sc %.3f), summed %.3f kJ; "
           "dE_store %.3f kJ, e_total %.3f kJ, terminal (fig 25) %.3f kJ\n",
           by_state_J / 1e3, r.e_loss_bat_J / 1e3, r.e_loss_sc_J / 1e3,
           r.e_loss_storage_J / 1e3, r.de_store_J / 1e3, r.e_total_J / 1e3,
           r.e_terminal_J / 1e3);
    assert_true(r.e_loss_bat_J > 0.0 && r.e_loss_sc_J > 0.0);
    assert_true(fabs(by_state_J - r.e_loss_storage_J) <= 0.01 * r.e_loss_storage_J + 2e3);
    /* the stored energy the fast plant gave per sample is the same change */
    assert_true(fabs(-r.de_store_J - (r.e_bat_store_J + r.e_sc_store_J)) <=
                1e-6 * fabs(r.de_store_J) + 1.0);
    double covered_J = r.e_load_J + r.e_loss_dcdc_J + r.e_loss_bat_J + r.e_loss_sc_J;
    assert_true(fabs(r.e_total_J - covered_J) <= 1e-9 * r.e_total_J);
    assert_true(r.e_total_J > r.e_terminal_J);
    assert_true(fabs(r.fuel_J - r.h2_kg * 120e6) <= 1e-12 * r.fuel_J);
    size_t n = 0;
    for (size_t m = 0; m < PM_N_MODES; ++m) {
        n += r.mode_samples[m];
    }
    assert_int_equal(n, r.samples);
    /* aging counters only when asked for */
    assert_true(isnan(r.fc_degradation_pct) && isnan(r.bat_wear_pct));
    fixture fa = *fx;
    fa.setup.aging = true;
    sim_result ra;
    run_ok(&fa, PLANT_FIDELITY_FAST, &ra);
    assert_memory_equal(&ra.j_fc_J, &r.j_fc_J, sizeof r.j_fc_J);
    assert_true(ra.fc_degradation_pct > 0.0 && ra.bat_wear_pct > 0.0);
    assert_true(ra.bat_throughput_Ah > 0.0 && ra.fc_load_cycles > 0.0);
}

static void bad_params_and_plant_failure(void **state)
{
    const fixture *fx = *state;
    design bad = fx->pp;
    bad.ctrl.b_min = 0.9;
    bad.ctrl.b_max = 0.5;
    sim_workspace ws;
    sim_workspace_init(&ws);
    sim_result r;
    pmo_err err;
    assert_int_equal(sim_run(&fx->setup, &bad, PLANT_FIDELITY_FAST, &ws, NULL, NULL, &r, &err),
                     PMO_ERR_RANGE);
    assert_true(isnan(r.j_fc_J) && isnan(r.penalty));
    /* a solver that fails (NaN in the right-hand side from t = 3 s) */
    plant_params failing = fx->cfg.plant;
    failing.solver.test_rhs_nan_from_t_s = 3.0;
    sim_setup s2 = fx->setup;
    s2.plant = &failing;
    pmo_status st = sim_run(&s2, &fx->pp, PLANT_FIDELITY_DYNAMIC, &ws, NULL, NULL, &r, &err);
    assert_int_equal(st, PMO_ERR_SOLVER);
    assert_true(isnan(r.j_fc_J));
    sim_workspace_free(&ws);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(fast_energy_balance),
        cmocka_unit_test(nonoptimal_meets_load_within_bounds),
        cmocka_unit_test(reproducible_in_threads),
        cmocka_unit_test(storage_losses_by_two_routes),
        cmocka_unit_test(energy_detail_does_not_change_the_run),
        cmocka_unit_test(bad_params_and_plant_failure),
        cmocka_unit_test(fast_and_dynamic_agree),
    };
    return cmocka_run_group_tests(tests, setup_reference, teardown_reference);
}
