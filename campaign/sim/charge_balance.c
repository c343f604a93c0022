/*
 * charge_balance.c -- the J1711-style regression of fuel on the stored
 * energy's change (charge_balance.h).
 */
#include "charge_balance.h"

#include <math.h>
#include <string.h>

#include "pmo_util.h"
#include "units.h"

const char *cb_quantity_name(cb_quantity q)
{
    switch (q) {
    case CB_FUEL_KJ:
        return "fuel_kJ";
    case CB_H2_G:
        return "h2_g";
    case CB_J_FC_KJ:
        return "j_fc_kJ";
    default:
        return "?";
    }
}

double cb_quantity_of(const sim_result *r, cb_quantity q)
{
    switch (q) {
    case CB_FUEL_KJ:
        return r->fuel_J / PMO_J_PER_KJ;
    case CB_H2_G:
        return r->h2_kg * 1e3;
    case CB_J_FC_KJ:
        return r->j_fc_J / PMO_J_PER_KJ;
    default:
        return NAN;
    }
}

double cb_sustain(const cb_fit *f, double y, double de_store_kJ)
{
    return y - f->slope * de_store_kJ;
}

double cb_sustain_each(const cb_fit_each *f, double y, double de_bat_kJ, double de_sc_kJ)
{
    return y - f->slope_bat * de_bat_kJ - f->slope_sc * de_sc_kJ;
}

bool charge_balance_fit(charge_balance *cb)
{
    double x[CB_MAX_POINTS], xb[CB_MAX_POINTS], xs[CB_MAX_POINTS], y[CB_MAX_POINTS];
    cb->have_each = cb->n >= 3;
    for (size_t q = 0; q < CB_N_QUANTITIES; ++q) {
        for (size_t i = 0; i < cb->n; ++i) {
            x[i] = cb->pts[i].de_store_kJ;
            xb[i] = cb->pts[i].de_bat_kJ;
            xs[i] = cb->pts[i].de_sc_kJ;
            y[i] = cb->pts[i].y[q];
        }
        cb_fit *f = &cb->fit[q];
        if (cb->n < 2 || !pmo_linear_fit(x, y, cb->n, &f->slope, &f->intercept, &f->r2)) {
            cb->have_each = false;
            return false;
        }
        double c[3], r2 = NAN;
        cb_fit_each *fe = &cb->fit_each[q];
        if (cb->have_each && pmo_linear_fit2(xb, xs, y, cb->n, c, &r2)) {
            *fe = (cb_fit_each){c[0], c[1], c[2], r2};
        } else {
            cb->have_each = false;
            *fe = (cb_fit_each){NAN, NAN, NAN, NAN};
        }
    }
    return true;
}

pmo_status charge_balance_measure(const plant_params *p, cb_run_fn run, void *user,
                                  charge_balance *out, pmo_err *err)
{
    static const double soc_b[CB_N_SOC_BAT] = CB_SOC_BAT_FRAC;
    static const double soc_s[CB_N_SOC_SC] = CB_SOC_SC_FRAC;
    memset(out, 0, sizeof *out);
    for (size_t i = 0; i < CB_N_SOC_BAT; ++i) {
        for (size_t j = 0; j < CB_N_SOC_SC; ++j) {
            if (soc_b[i] < p->bat.soc_min_frac || soc_b[i] > p->bat.soc_max_frac ||
                soc_s[j] < p->sc.soc_min_frac || soc_s[j] > p->sc.soc_max_frac) {
                continue;
            }
            sim_result r;
            pmo_err e;
            pmo_err_clear(&e);
            pmo_status st = run(user, soc_b[i], soc_s[j], &r, &e);
            if (st != PMO_OK) {
                return pmo_fail(err, st, "charge balance at soc_bat %.2f, soc_sc %.2f: %s",
                                soc_b[i], soc_s[j], e.msg);
            }
            cb_point *pt = &out->pts[out->n++];
            pt->soc_bat_init = soc_b[i];
            pt->soc_sc_init = soc_s[j];
            pt->de_store_kJ = r.de_store_J / PMO_J_PER_KJ;
            pt->de_bat_kJ = r.de_bat_J / PMO_J_PER_KJ;
            pt->de_sc_kJ = r.de_sc_J / PMO_J_PER_KJ;
            for (size_t q = 0; q < CB_N_QUANTITIES; ++q) {
                pt->y[q] = cb_quantity_of(&r, (cb_quantity)q);
            }
        }
    }
    if (out->n < 3) {
        return pmo_fail(err, PMO_ERR_RANGE,
                        "charge balance: %zu of the %d initial-SoC points lie inside the "
                        "storages' windows (expected at least 3)",
                        out->n, CB_MAX_POINTS);
    }
    if (!charge_balance_fit(out)) {
        return pmo_fail(err, PMO_ERR_RANGE,
                        "charge balance: the stored-energy change is the same at every point "
                        "(expected runs that end differently charged)");
    }
    return PMO_OK;
}

typedef struct cb_design_run {
    const sim_setup *setup;
    const design *d;
    plant_fidelity fidelity;
    sim_workspace *ws;
} cb_design_run;

static pmo_status cb_run_design(void *user, double soc_bat_init, double soc_sc_init,
                                sim_result *r, pmo_err *err)
{
    const cb_design_run *c = user;
    design dd = *c->d;
    dd.soc_bat_init = soc_bat_init;
    dd.soc_sc_init = soc_sc_init;
    return sim_run(c->setup, &dd, c->fidelity, c->ws, NULL, NULL, r, err);
}

pmo_status charge_balance_run(const sim_setup *setup, const design *d, plant_fidelity fidelity,
                              sim_workspace *ws, charge_balance *out, pmo_err *err)
{
    cb_design_run c = {setup, d, fidelity, ws};
    return charge_balance_measure(setup->plant, cb_run_design, &c, out, err);
}
