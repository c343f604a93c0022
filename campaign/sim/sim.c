/*
 * sim.c -- the closed loop (see sim.h): controller step, plant step under
 * zero-order hold, summary statistics.  The run is a pure function of its
 * inputs; only 'wall_ms' depends on the machine.
 */
#include "sim.h"
#include "sim_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "aging.h"
#include "pmo_util.h"
#include "units.h"

void sim_workspace_init(sim_workspace *ws)
{
    memset(ws, 0, sizeof *ws);
    plant_driver_init(&ws->drv);
}

void sim_workspace_free(sim_workspace *ws)
{
    if (ws != NULL) {
        plant_driver_free(&ws->drv);
    }
}

/* fmin/fmax without the libm call (the inputs here are never NaN). */
static inline double min2(double a, double b)
{
    return b < a ? b : a;
}

static inline double max2(double a, double b)
{
    return b > a ? b : a;
}

sim_workspace *sim_workspace_array_new(size_t n)
{
    /* aligned_alloc wants a size that is a multiple of the alignment: the
     * struct's alignment makes its size one */
    sim_workspace *ws = aligned_alloc(SIM_CACHE_LINE, (n > 0 ? n : 1) * sizeof *ws);
    for (size_t i = 0; ws != NULL && i < n; ++i) {
        sim_workspace_init(&ws[i]);
    }
    return ws;
}

void sim_workspace_array_free(sim_workspace *ws, size_t n)
{
    for (size_t i = 0; ws != NULL && i < n; ++i) {
        sim_workspace_free(&ws[i]);
    }
    free(ws);
}


void sim_result_set_nan(sim_result *res)
{
    double wall_ms = res->wall_ms;
    memset(res, 0, sizeof *res);
    double *fields[] = {&res->j_fc_J,         &res->h2_kg,           &res->fuel_J,
                        &res->de_store_J,     &res->de_bat_J,        &res->de_sc_J,
                        &res->e_terminal_J,   &res->e_loss_bat_J,
                        &res->e_loss_sc_J,    &res->e_loss_sc_series_J, &res->e_loss_sc_leak_J,
                        &res->fc_degradation_pct, &res->fc_load_cycles,
                        &res->fc_starts,      &res->fc_t_idle_s,     &res->fc_t_high_s,
                        &res->bat_wear_pct,   &res->bat_throughput_Ah, &res->bat_c_rate,
                        &res->dsoc_bat,
                        &res->dsoc_sc,        &res->penalty,         &res->e_bat_J,
                        &res->e_sc_J,         &res->e_total_J,       &res->e_load_J,
                        &res->e_demand_J,     &res->e_unmet_J,       &res->e_loss_dcdc_J,
                        &res->e_loss_storage_J, &res->e_bat_store_J, &res->e_sc_store_J,
                        &res->soc_bat_min,    &res->soc_bat_max,     &res->soc_sc_min,
                        &res->soc_sc_max,     &res->bus_dev_max_frac, &res->i_bat_max_A, &res->i_bat_rms_A,
                        &res->di_fc_max_Aps,  &res->fc_time_at_max_s, &res->i_fc_min_A,
                        &res->i_fc_max_A};
    for (size_t i = 0; i < sizeof fields / sizeof fields[0]; ++i) {
        *fields[i] = NAN;
    }
    res->wall_ms = wall_ms;
}

void sim_start_take(const sim_setup *setup, const sim_workspace *ws, double t0_ms, sim_start *s)
{
    const plant_params *plant = setup->plant;
    s->t0_ms = t0_ms;
    plant_driver_totals(&ws->drv, &s->tot0);
    s->e_store0_J = plant_stored_energy_J(plant, &s->tot0.bat, &s->tot0.sc);
    fc_aging_init(&s->fca, (double)plant->fc.n_fc * plant->fc.p_rated_W);
    bat_aging_init(&s->bta, plant->bat.capacity_As / PMO_AS_PER_AH);
}

void sim_finish(const sim_setup *setup, const sim_start *s, sim_workspace *ws,
                plant_fidelity fidelity, double bus_dev_max, double soc_bat_init,
                double soc_sc_init, double soc_bat, double soc_sc, sim_result *res)
{
    const plant_params *plant = setup->plant;
    res->dsoc_bat = soc_bat - soc_bat_init;
    res->dsoc_sc = soc_sc - soc_sc_init;
    res->penalty = setup->alpha * fabs(res->dsoc_bat) + setup->beta * fabs(res->dsoc_sc);
    plant_totals tot;
    plant_driver_totals(&ws->drv, &tot);
    res->j_fc_J = tot.j_fc_J;
    res->h2_kg = tot.h2_kg;
    res->e_bat_J = tot.e_bat_J;
    res->e_sc_J = tot.e_sc_J;
    res->e_loss_dcdc_J = tot.e_loss_dcdc_J;
    res->e_loss_storage_J = tot.e_loss_storage_J;
    res->e_loss_sc_series_J = tot.e_loss_sc_series_J;
    res->e_loss_sc_leak_J = tot.e_loss_sc_leak_J;
    res->e_bat_store_J = tot.e_bat_store_J;
    res->e_sc_store_J = tot.e_sc_store_J;
    res->bus_dev_max_frac = fidelity == PLANT_FIDELITY_DYNAMIC ? bus_dev_max : NAN;
    res->cvode_steps = tot.cvode_steps;
    res->cvode_rhs = tot.cvode_rhs;
    res->fuel_J = res->h2_kg * PMO_H2_LHV_JPKG;
    double e_bat_end_J = bat_stored_energy_J(&plant->bat, tot.bat.soc);
    double e_sc_end_J = sc_energy_J(&plant->sc, &tot.sc);
    double e_bat0_J = bat_stored_energy_J(&plant->bat, s->tot0.bat.soc);
    res->de_store_J = e_bat_end_J + e_sc_end_J - s->e_store0_J;
    res->de_bat_J = e_bat_end_J - e_bat0_J;
    res->de_sc_J = e_sc_end_J - (s->e_store0_J - e_bat0_J);
    res->e_total_J = res->j_fc_J - res->de_store_J;
    res->e_terminal_J = res->j_fc_J + res->e_bat_J + res->e_sc_J;
    res->e_loss_bat_J = (e_bat0_J - e_bat_end_J) - res->e_bat_J;
    res->e_loss_sc_J = (s->e_store0_J - e_bat0_J - e_sc_end_J) - res->e_sc_J;
    if (setup->aging) {
        res->fc_degradation_pct = fc_aging_degradation_pct(&s->fca);
        res->fc_load_cycles = fc_aging_load_cycles(&s->fca);
        res->fc_starts = s->fca.starts;
        res->fc_t_idle_s = s->fca.t_idle_s;
        res->fc_t_high_s = s->fca.t_high_s;
        res->bat_wear_pct = bat_aging_wear_pct(&s->bta);
        res->bat_throughput_Ah = s->bta.throughput_As / PMO_AS_PER_AH;
        res->bat_c_rate = bat_aging_c_rate(&s->bta);
    } else {
        res->fc_degradation_pct = res->fc_load_cycles = res->fc_starts = NAN;
        res->fc_t_idle_s = res->fc_t_high_s = NAN;
        res->bat_wear_pct = res->bat_throughput_Ah = res->bat_c_rate = NAN;
    }
    if (!isfinite(res->i_fc_min_A)) {
        res->i_fc_min_A = res->i_fc_max_A = 0.0;
    }
    res->wall_ms = (pmo_now_s() * 1e3) - s->t0_ms;
}

pmo_status sim_run(const sim_setup *setup, const design *d, plant_fidelity fidelity,
                   sim_workspace *ws, sim_sample_fn on_sample, void *user, sim_result *res,
                   pmo_err *err)
{
    double t0_ms = (pmo_now_s() * 1e3);
    memset(res, 0, sizeof *res);
    const veh_demand *load = setup->load;
    const plant_params *plant = setup->plant;
    const pm_params *pp = &d->ctrl;
    pm_state pst;
    size_t bad = 0;
    pm_status ps = design_validate(d, &bad);
    if (ps == PM_OK) {
        ps = pm_init(&pst, pp, NULL);
    }
    if (ps != PM_OK) {
        design_field_desc fd;
        bool known = design_field(bad, &fd);
        sim_result_set_nan(res);
        return pmo_fail(err, PMO_ERR_RANGE, "controller parameter %s: %s",
                        known ? fd.name : "?", pm_status_str(ps));
    }
    double soc_bat = d->soc_bat_init;
    double soc_sc = d->soc_sc_init;
    pmo_status st = plant_driver_reset(&ws->drv, plant, fidelity, soc_bat, soc_sc, load->ts_s,
                                       !setup->skip_energy_detail, err);
    if (st != PMO_OK) {
        sim_result_set_nan(res);
        return st;
    }

    sim_start s0;
    sim_start_take(setup, ws, t0_ms, &s0);
    const double i_fc_limit_A = 0.99 * plant->fc.i_max_A;
    /* the sums in locals (in registers, not stored through 'res' every
     * sample); the same operations in the same order as before */
    const bool detail = !setup->skip_energy_detail;
    double soc_bat_min = soc_bat, soc_bat_max = soc_bat;
    double soc_sc_min = soc_sc, soc_sc_max = soc_sc;
    double i_fc_min_A = INFINITY, i_fc_max_A = -INFINITY;
    double e_demand_J = 0.0, e_load_J = 0.0, e_unmet_J = 0.0;
    double i_bat_max_A = 0.0, di_fc_max_Aps = 0.0, fc_time_at_max_s = 0.0;
    double i_fc_prev_A = 0.0;
    double bus_dev_max = 0.0;
    double i_bat_sq_As2 = 0.0;
    size_t mode_samples[PM_N_MODES] = {0};
    for (size_t k = 0; k < load->n; ++k) {
        double t_s = (double)k * load->ts_s;
        double dt_s = min2(load->ts_s, load->duration_s - t_s);
        pm_inputs in = {load->i_board_A[k], soc_bat, soc_sc};
        pm_outputs out;
        if (pm_step(&pst, pp, &in, &out) != PM_OK) {
            sim_result_set_nan(res);
            return pmo_fail(err, PMO_ERR_NONFINITE,
                            "controller: non-finite input at t_s=%g (soc_bat=%g soc_sc=%g)", t_s,
                            soc_bat, soc_sc);
        }
        plant_request req = {out.i_fc_A, out.i_bat_A, out.i_sc_A};
        plant_sample o;
        st = plant_driver_step(&ws->drv, &req, dt_s, &o, err);
        if (st != PMO_OK) {
            sim_result_set_nan(res);
            res->wall_ms = (pmo_now_s() * 1e3) - t0_ms;
            return st;
        }
        soc_bat = o.soc_bat;
        soc_sc = o.soc_sc;
        if (setup->soc_guard && !(soc_bat >= 0.0 && soc_bat <= 1.0 && soc_sc >= 0.0 &&
                                  soc_sc <= 1.0)) {
            bool bat = !(soc_bat >= 0.0 && soc_bat <= 1.0);
            sim_result_set_nan(res);
            res->wall_ms = (pmo_now_s() * 1e3) - t0_ms;
            return pmo_fail(err, PMO_ERR_RANGE,
                            "plant: %s = %.6g left [0, 1] at t_s=%g (expected a storage that "
                            "holds the load: check its [%s] capacity)",
                            bat ? "soc_bat" : "soc_sc", bat ? soc_bat : soc_sc, t_s + dt_s,
                            bat ? "battery" : "supercap");
        }
        double p_load_W = load->p_bus_W[k];
        if (p_load_W > 0.0 && o.p_bus_W < p_load_W) {
            e_unmet_J += (p_load_W - o.p_bus_W) * dt_s;
        }
        soc_bat_min = min2(soc_bat_min, soc_bat);
        soc_bat_max = max2(soc_bat_max, soc_bat);
        soc_sc_min = min2(soc_sc_min, soc_sc);
        soc_sc_max = max2(soc_sc_max, soc_sc);
        i_bat_sq_As2 += o.i_bat_src_A * o.i_bat_src_A * dt_s;
        i_fc_min_A = min2(i_fc_min_A, o.i_fc_src_A);
        i_fc_max_A = max2(i_fc_max_A, o.i_fc_src_A);
        if (detail) {
            /* what only a report reads */
            e_demand_J += p_load_W * dt_s;
            e_load_J += o.p_bus_W * dt_s;
            bus_dev_max = max2(bus_dev_max, o.bus_dev_frac);
            i_bat_max_A = max2(i_bat_max_A, fabs(o.i_bat_src_A));
            di_fc_max_Aps = max2(di_fc_max_Aps, fabs(o.i_fc_src_A - i_fc_prev_A) / dt_s);
            i_fc_prev_A = o.i_fc_src_A;
            if (o.i_fc_src_A >= i_fc_limit_A) {
                fc_time_at_max_s += dt_s;
            }
        }
        if (setup->aging) {
            fc_aging_step(&s0.fca, o.p_fc_W, dt_s);
            bat_aging_step(&s0.bta, o.i_bat_src_A, dt_s);
        }
        if (out.mode >= 1 && out.mode <= PM_N_MODES) {
            mode_samples[out.mode - 1] += 1;
        }
        if (on_sample != NULL) {
            sim_sample s = {.t_s = t_s,
                            .i_board_A = in.i_board_A,
                            .soc_bat_in = in.soc_bat,
                            .soc_sc_in = in.soc_sc,
                            .bat_saturated = out.bat_saturated,
                            .i_fc_A = req.i_fc_A,
                            .i_bat_A = req.i_bat_A,
                            .i_sc_A = req.i_sc_A,
                            .soc_bat = soc_bat,
                            .soc_sc = soc_sc,
                            .u_bus_V = o.u_bus_min_V,
                            .p_fc_W = o.p_fc_W,
                            .i_fc_src_A = o.i_fc_src_A,
                            .i_bat_src_A = o.i_bat_src_A,
                            .i_sc_src_A = o.i_sc_src_A,
                            .mode = (int)out.mode};
            on_sample(&s, user);
        }
    }
    res->soc_bat_min = soc_bat_min;
    res->soc_bat_max = soc_bat_max;
    res->soc_sc_min = soc_sc_min;
    res->soc_sc_max = soc_sc_max;
    res->i_fc_min_A = i_fc_min_A;
    res->i_fc_max_A = i_fc_max_A;
    res->e_unmet_J = e_unmet_J;
    res->e_demand_J = detail ? e_demand_J : NAN;
    res->e_load_J = detail ? e_load_J : NAN;
    res->i_bat_max_A = detail ? i_bat_max_A : NAN;
    res->di_fc_max_Aps = detail ? di_fc_max_Aps : NAN;
    res->fc_time_at_max_s = detail ? fc_time_at_max_s : NAN;
    memcpy(res->mode_samples, mode_samples, sizeof mode_samples);
    res->samples = load->n;
    res->i_bat_rms_A = load->duration_s > 0.0 ? sqrt(i_bat_sq_As2 / load->duration_s) : 0.0;
    res->mode_switches = pst.n_switches;
    sim_finish(setup, &s0, ws, fidelity, detail ? bus_dev_max : NAN, d->soc_bat_init,
               d->soc_sc_init, soc_bat, soc_sc, res);
    return PMO_OK;
}
