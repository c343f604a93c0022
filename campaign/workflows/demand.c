/*
 * demand.c -- the cycle's bus load and its statistics (demand.h).
 */
#include "demand.h"

#include <stdio.h>
#include <string.h>

#include "verify_demand.h"

pmo_status campaign_demand(const demand_request *rq, demand_report *out, pmo_err *err)
{
    memset(out, 0, sizeof *out);
    pmo_status st = pmopt_config_load_set(rq->config_path, rq->sets, rq->n_sets, &out->cfg, err);
    if (st != PMO_OK) {
        return st;
    }
    cycle cyc;
    if ((st = pmopt_config_load_cycle(&out->cfg, rq->cycle_path, &cyc, err)) != PMO_OK) {
        return st;
    }
    double w0_s = rq->has_window ? rq->window_t0_s : NEDC_DEMAND_WINDOW_T0_S;
    double w1_s = rq->has_window ? rq->window_t1_s : NEDC_DEMAND_WINDOW_T1_S;
    double duration_s = cycle_duration_s(&cyc);
    if (!rq->has_window && duration_s < w1_s) {
        w0_s = 0.0;
        w1_s = duration_s;
    }
    if (w1_s > duration_s) {
        cycle_free(&cyc);
        return pmo_fail(err, PMO_ERR_ARG, "--window %g:%g ends after the cycle (%g s)", w0_s, w1_s,
                        duration_s);
    }
    snprintf(out->cycle_name, sizeof out->cycle_name, "%s", cyc.name);
    veh_demand d;
    st = veh_demand_create(&out->cfg.veh, &cyc, out->cfg.sim.ts_s, &d, err);
    cycle_free(&cyc);
    if (st != PMO_OK) {
        return pmo_as_input_error(st, err);
    }
    veh_demand_stats s;
    veh_demand_stats_compute(&d, &s);
    double window_J = 0.0;
    st = veh_demand_energy_window_J(&d, w0_s, w1_s, &window_J, err);
    veh_demand_free(&d);
    if (st != PMO_OK) {
        return pmo_as_input_error(st, err);
    }
    out->duration_s = s.duration_s;
    out->energy_net_J = s.energy_net_J;
    out->power_mean_W = s.power_mean_W;
    out->window_t0_s = w0_s;
    out->window_t1_s = w1_s;
    out->energy_window_J = window_J;
    out->power_peak_W = s.power_peak_W;
    out->energy_regen_J = s.energy_regen_J;
    out->power_fc_avg_W = s.power_mean_W / (NEDC_DEMAND_ETA_DCDC_FRAC * NEDC_DEMAND_ETA_FC_FRAC);
    return PMO_OK;
}
