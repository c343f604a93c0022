/*
 * multisim.c -- the multi-set controller's closed loop (multisim.h).  The
 * per-sample bookkeeping is sim.c's, operation for operation, so that the
 * results agree bit for bit with sim_run whenever the set does not change.
 */
#include "multisim.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "aging.h"
#include "pm_meta.h"
#include "pmo_util.h"
#include "sim_internal.h"
#include "units.h"

static inline double min2(double a, double b)
{
    return b < a ? b : a;
}

static inline double max2(double a, double b)
{
    return b > a ? b : a;
}

double *msim_speeds(const cycle *cyc, const veh_demand *load)
{
    double *v = malloc((load->n > 0 ? load->n : 1) * sizeof *v);
    for (size_t k = 0; v != NULL && k < load->n; ++k) {
        v[k] = cycle_speed_mps(cyc, (double)k * load->ts_s);
    }
    return v;
}

pmo_status msim_run(const sim_setup *setup, const pm_multi_params *mp, const double *v_mps,
                    double soc_bat_init, double soc_sc_init, plant_fidelity fidelity,
                    sim_workspace *ws, sim_result *res, msim_extra *ex, pmo_err *err)
{
    double t0_ms = (pmo_now_s() * 1e3);
    memset(res, 0, sizeof *res);
    if (ex != NULL) {
        memset(ex, 0, sizeof *ex);
    }
    const veh_demand *load = setup->load;
    const plant_params *plant = setup->plant;
    pm_multi_state *mst = malloc(sizeof *mst);
    if (mst == NULL) {
        sim_result_set_nan(res);
        return pmo_fail(err, PMO_ERR_NOMEM, "multi-set closed loop: out of memory");
    }
    uint32_t bad_set = 0;
    size_t bad = 0;
    pm_status ps = pm_multi_init(mst, mp, &bad_set, &bad);
    if (ps != PM_OK || !(soc_bat_init >= 0.0 && soc_bat_init <= 1.0) ||
        !(soc_sc_init >= 0.0 && soc_sc_init <= 1.0)) {
        const pm_field_desc *fd = bad_set < PM_MULTI_MAX_SETS ? pm_field(bad) : NULL;
        free(mst);
        sim_result_set_nan(res);
        if (ps == PM_OK) {
            return pmo_fail(err, PMO_ERR_RANGE, "initial SoCs %g, %g (expected fractions 0 .. 1)",
                            soc_bat_init, soc_sc_init);
        }
        return pmo_fail(err, PMO_ERR_RANGE, "multi-set %s %u, field %s: %s",
                        bad_set < PM_MULTI_MAX_SETS ? "class" : "recognizer",
                        bad_set < PM_MULTI_MAX_SETS ? (unsigned)bad_set + 1u : 0u,
                        fd != NULL ? fd->name : "?", pm_status_str(ps));
    }
    double soc_bat = soc_bat_init;
    double soc_sc = soc_sc_init;
    pmo_status st = plant_driver_reset(&ws->drv, plant, fidelity, soc_bat, soc_sc, load->ts_s,
                                       !setup->skip_energy_detail, err);
    if (st != PMO_OK) {
        free(mst);
        sim_result_set_nan(res);
        return st;
    }
    sim_start s0;
    sim_start_take(setup, ws, t0_ms, &s0);
    const double i_fc_limit_A = 0.99 * plant->fc.i_max_A;
    res->soc_bat_min = res->soc_bat_max = soc_bat;
    res->soc_sc_min = res->soc_sc_max = soc_sc;
    res->i_fc_min_A = INFINITY;
    res->i_fc_max_A = -INFINITY;
    double i_fc_prev_A = 0.0;
    double bus_dev_max = 0.0;
    double i_bat_sq_As2 = 0.0;
    for (size_t k = 0; k < load->n; ++k) {
        double t_s = (double)k * load->ts_s;
        double dt_s = min2(load->ts_s, load->duration_s - t_s);
        pm_inputs in = {load->i_board_A[k], soc_bat, soc_sc};
        pm_outputs out;
        if (pm_multi_step(mst, mp, &in, v_mps[k], &out) != PM_OK) {
            free(mst);
            sim_result_set_nan(res);
            return pmo_fail(err, PMO_ERR_NONFINITE,
                            "controller: non-finite input at t_s=%g (soc_bat=%g soc_sc=%g v=%g)",
                            t_s, soc_bat, soc_sc, v_mps[k]);
        }
        if (ex != NULL) {
            ex->set_samples[mst->rec.active] += 1;
        }
        plant_request req = {out.i_fc_A, out.i_bat_A, out.i_sc_A};
        plant_sample o;
        st = plant_driver_step(&ws->drv, &req, dt_s, &o, err);
        if (st != PMO_OK) {
            free(mst);
            sim_result_set_nan(res);
            res->wall_ms = (pmo_now_s() * 1e3) - t0_ms;
            return st;
        }
        soc_bat = o.soc_bat;
        soc_sc = o.soc_sc;
        double p_load_W = load->p_bus_W[k];
        res->e_demand_J += p_load_W * dt_s;
        res->e_load_J += o.p_bus_W * dt_s;
        if (p_load_W > 0.0 && o.p_bus_W < p_load_W) {
            res->e_unmet_J += (p_load_W - o.p_bus_W) * dt_s;
        }
        res->soc_bat_min = min2(res->soc_bat_min, soc_bat);
        res->soc_bat_max = max2(res->soc_bat_max, soc_bat);
        res->soc_sc_min = min2(res->soc_sc_min, soc_sc);
        res->soc_sc_max = max2(res->soc_sc_max, soc_sc);
        bus_dev_max = max2(bus_dev_max, o.bus_dev_frac);
        res->i_bat_max_A = max2(res->i_bat_max_A, fabs(o.i_bat_src_A));
        i_bat_sq_As2 += o.i_bat_src_A * o.i_bat_src_A * dt_s;
        res->di_fc_max_Aps = max2(res->di_fc_max_Aps, fabs(o.i_fc_src_A - i_fc_prev_A) / dt_s);
        i_fc_prev_A = o.i_fc_src_A;
        res->i_fc_min_A = min2(res->i_fc_min_A, o.i_fc_src_A);
        res->i_fc_max_A = max2(res->i_fc_max_A, o.i_fc_src_A);
        if (o.i_fc_src_A >= i_fc_limit_A) {
            res->fc_time_at_max_s += dt_s;
        }
        if (setup->aging) {
            fc_aging_step(&s0.fca, o.p_fc_W, dt_s);
            bat_aging_step(&s0.bta, o.i_bat_src_A, dt_s);
        }
        if (out.mode >= 1 && out.mode <= PM_N_MODES) {
            res->mode_samples[out.mode - 1] += 1;
        }
    }
    if (ex != NULL) {
        ex->set_switches = mst->rec.n_switches;
        ex->decisions = mst->rec.n_decisions;
    }
    res->samples = load->n;
    res->i_bat_rms_A = load->duration_s > 0.0 ? sqrt(i_bat_sq_As2 / load->duration_s) : 0.0;
    res->mode_switches = mst->ctrl.n_switches;
    free(mst);
    sim_finish(setup, &s0, ws, fidelity, bus_dev_max, soc_bat_init, soc_sc_init, soc_bat, soc_sc,
               res);
    return PMO_OK;
}

typedef struct msim_cb_run {
    const sim_setup *setup;
    const pm_multi_params *mp;
    const double *v_mps;
    plant_fidelity fidelity;
    sim_workspace *ws;
} msim_cb_run;

static pmo_status msim_cb_one(void *user, double soc_bat_init, double soc_sc_init,
                              sim_result *r, pmo_err *err)
{
    const msim_cb_run *c = user;
    return msim_run(c->setup, c->mp, c->v_mps, soc_bat_init, soc_sc_init, c->fidelity, c->ws, r,
                    NULL, err);
}

pmo_status msim_charge_balance(const sim_setup *setup, const pm_multi_params *mp,
                               const double *v_mps, plant_fidelity fidelity, sim_workspace *ws,
                               charge_balance *out, pmo_err *err)
{
    msim_cb_run c = {setup, mp, v_mps, fidelity, ws};
    return charge_balance_measure(setup->plant, msim_cb_one, &c, out, err);
}
