/*
 * test_charge_balance.c -- the SAE J1711-style charge balance
 * (campaign/sim/charge_balance.h):
 *   - on synthetic points y = 4300 + 2.5 x the fit returns the intercept,
 *     slope and R^2 = 1 exactly; with noise +e / -e at each x the least
 *     squares line is unchanged and R^2 = 1 - n e^2 / SS_tot (closed form);
 *   - the fit on both parts recovers y = 11600 + 3 dE_bat + 2.5 dE_sc on a
 *     grid of parts, and is undefined when the parts move together;
 *   - on the reference NEDC the non-optimal set's 12 runs lie on a line
 *     (R^2 > 0.99), the fuel's slope is 120 kJ/g (hydrogen's lower heating
 *     value) times the hydrogen's, and the fuel's slope over J_FC's is a fuel
 *     cell system efficiency's reciprocal (the efficiency table spans 0.37 ..
 *     0.49 above 6 % load: 2.0 .. 2.9);
 *   - points outside the storages' windows are left out, and fewer than 3
 *     is an error.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "charge_balance.h"
#include "config.h"

static void synthetic_line_and_balanced_noise(void **state)
{
    (void)state;
    charge_balance cb;
    memset(&cb, 0, sizeof cb);
    const double xs[6] = {-900.0, -600.0, -300.0, 0.0, 150.0, 400.0};
    cb.n = 6;
    for (size_t i = 0; i < cb.n; ++i) {
        cb.pts[i].de_store_kJ = xs[i];
        for (size_t q = 0; q < CB_N_QUANTITIES; ++q) {
            cb.pts[i].y[q] = 4300.0 + 2.5 * xs[i];
        }
    }
    assert_true(charge_balance_fit(&cb));
    assert_true(fabs(cb.fit[CB_FUEL_KJ].intercept - 4300.0) < 1e-9);
    assert_true(fabs(cb.fit[CB_FUEL_KJ].slope - 2.5) < 1e-12);
    assert_true(fabs(cb.fit[CB_FUEL_KJ].r2 - 1.0) < 1e-12);
    /* the same x twice, y off by +e and -e: the line stays, R^2 drops */
    const double e = 40.0;
    cb.n = 12;
    double mean_y = 0.0;
    for (size_t i = 0; i < 12; ++i) {
        double x = xs[i / 2];
        cb.pts[i].de_store_kJ = x;
        cb.pts[i].y[CB_FUEL_KJ] = 4300.0 + 2.5 * x + (i % 2 == 0 ? e : -e);
        cb.pts[i].y[CB_H2_G] = cb.pts[i].y[CB_J_FC_KJ] = 1.0 + x;
        mean_y += cb.pts[i].y[CB_FUEL_KJ] / 12.0;
    }
    double ss_tot = 0.0;
    for (size_t i = 0; i < 12; ++i) {
        double d = cb.pts[i].y[CB_FUEL_KJ] - mean_y;
        ss_tot += d * d;
    }
    assert_true(charge_balance_fit(&cb));
    const cb_fit *f = &cb.fit[CB_FUEL_KJ];
    assert_true(fabs(f->intercept - 4300.0) < 1e-9);
    assert_true(fabs(f->slope - 2.5) < 1e-12);
    assert_true(fabs(f->r2 - (1.0 - 12.0 * e * e / ss_tot)) < 1e-12);
    assert_true(f->r2 < 1.0);
    /* the correction to zero change */
    assert_true(fabs(cb_sustain(f, 3550.0, -300.0) - 4300.0) < 1e-9);
    /* both parts: a 3 x 4 grid of (dE_bat, dE_sc) */
    cb.n = 12;
    for (size_t i = 0; i < 12; ++i) {
        double xb = -400.0 + 100.0 * (double)(i % 4), xc = -300.0 + 250.0 * (double)(i / 4);
        cb.pts[i].de_bat_kJ = xb;
        cb.pts[i].de_sc_kJ = xc;
        cb.pts[i].de_store_kJ = xb + xc;
        for (size_t q = 0; q < CB_N_QUANTITIES; ++q) {
            cb.pts[i].y[q] = 11600.0 + 3.0 * xb + 2.5 * xc;
        }
    }
    assert_true(charge_balance_fit(&cb));
    assert_true(cb.have_each);
    const cb_fit_each *fe = &cb.fit_each[CB_FUEL_KJ];
    assert_true(fabs(fe->intercept - 11600.0) < 1e-8);
    assert_true(fabs(fe->slope_bat - 3.0) < 1e-12 && fabs(fe->slope_sc - 2.5) < 1e-12);
    assert_true(fabs(fe->r2 - 1.0) < 1e-12);
    assert_true(fabs(cb_sustain_each(fe, 11000.0, -100.0, -120.0) - 11600.0) < 1e-9);
    /* the single slope sees one price for both: its fit is not exact */
    assert_true(cb.fit[CB_FUEL_KJ].r2 < 1.0);
    /* parts that move together: the fit on both is undefined, the single one is not */
    for (size_t i = 0; i < 12; ++i) {
        cb.pts[i].de_sc_kJ = 0.5 * cb.pts[i].de_bat_kJ;
        cb.pts[i].de_store_kJ = 1.5 * cb.pts[i].de_bat_kJ;
    }
    assert_true(charge_balance_fit(&cb));
    assert_false(cb.have_each);
    /* all points at one x: undefined */
    for (size_t i = 0; i < 12; ++i) {
        cb.pts[i].de_store_kJ = 7.0;
    }
    assert_false(charge_balance_fit(&cb));
}

typedef struct fixture {
    pmopt_config cfg;
    cycle cyc;
    veh_demand load;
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

static void nonoptimal_set_on_the_nedc(void **state)
{
    fixture *fx = *state;
    sim_setup setup = {.plant = &fx->cfg.plant, .load = &fx->load, .alpha = 1.0, .beta = 1.0,
                       .skip_energy_detail = true};
    design d;
    design_nonoptimal(&d);
    d.ctrl.ts_s = fx->cfg.sim.ts_s;
    sim_workspace ws;
    sim_workspace_init(&ws);
    charge_balance cb;
    pmo_err err;
    pmo_status st = charge_balance_run(&setup, &d, PLANT_FIDELITY_FAST, &ws, &cb, &err);
    if (st != PMO_OK) {
        fail_msg("%s", err.msg);
    }
    const cb_fit *fu = &cb.fit[CB_FUEL_KJ], *h2 = &cb.fit[CB_H2_G], *jf = &cb.fit[CB_J_FC_KJ];
    printf("non-optimal set: fuel = %.1f + %.4f dE kJ (R^2 %.4f), J_FC = %.1f + %.4f dE kJ "
           "(R^2 %.4f), %zu points\n",
           fu->intercept, fu->slope, fu->r2, jf->intercept, jf->slope, jf->r2, cb.n);
    assert_int_equal(cb.n, 12);
    assert_true(fu->r2 > 0.99 && h2->r2 > 0.99 && jf->r2 > 0.99);
    assert_true(fabs(fu->slope - 120.0 * h2->slope) <= 1e-9 * fu->slope);
    assert_true(fabs(fu->intercept - 120.0 * h2->intercept) <= 1e-9 * fu->intercept);
    double inv_eta = fu->slope / jf->slope;
    assert_true(inv_eta > 2.0 && inv_eta < 2.9);
    /* the fit on both parts: defined, at least as good (it nests the single
     * one), each part's price a fuel-per-stored-energy of the same range */
    const cb_fit_each *fe = &cb.fit_each[CB_FUEL_KJ];
    assert_true(cb.have_each);
    printf("both parts: fuel = %.1f + %.4f dE_bat + %.4f dE_sc kJ (R^2 %.4f)\n", fe->intercept,
           fe->slope_bat, fe->slope_sc, fe->r2);
    assert_true(fe->r2 >= fu->r2);
    assert_true(fe->slope_bat > 2.0 && fe->slope_bat < 4.0);
    assert_true(fe->slope_sc > 2.0 && fe->slope_sc < 4.0);
    for (size_t i = 0; i < cb.n; ++i) {
        assert_true(fabs(cb.pts[i].de_bat_kJ + cb.pts[i].de_sc_kJ - cb.pts[i].de_store_kJ) <
                    1e-9 * fabs(cb.pts[i].de_store_kJ) + 1e-9);
    }
    /* the points are the documented grid, each run's own change */
    assert_true(cb.pts[0].soc_bat_init == 0.45 && cb.pts[0].soc_sc_init == 0.5);
    assert_true(cb.pts[11].soc_bat_init == 0.75 && cb.pts[11].soc_sc_init == 0.8);
    /* a narrower battery window keeps only the points inside it */
    plant_params narrow = fx->cfg.plant;
    narrow.bat.soc_min_frac = 0.5;
    narrow.bat.soc_max_frac = 0.7;
    sim_setup s2 = setup;
    s2.plant = &narrow;
    d.soc_bat_init = 0.6;
    assert_int_equal(charge_balance_run(&s2, &d, PLANT_FIDELITY_FAST, &ws, &cb, &err), PMO_OK);
    assert_int_equal(cb.n, 6);
    narrow.bat.soc_min_frac = 0.58;
    narrow.bat.soc_max_frac = 0.62;
    assert_int_equal(charge_balance_run(&s2, &d, PLANT_FIDELITY_FAST, &ws, &cb, &err),
                     PMO_ERR_RANGE);
    assert_non_null(strstr(err.msg, "at least 3"));
    sim_workspace_free(&ws);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(synthetic_line_and_balanced_noise),
        cmocka_unit_test_setup_teardown(nonoptimal_set_on_the_nedc, setup_reference,
                                        teardown_reference),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
