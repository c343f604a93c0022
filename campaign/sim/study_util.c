/*
 * study_util.c -- the traced closed loop with its SoC statistics and its
 * energy account for 'pmopt sweep' and 'pmopt study' (study_util.h
 * documents the formats and formulas).
 */
#include "study_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pmo_io.h"
#include "pmo_util.h"
#include "units.h"

pmo_status study_env_init(study_env *env, const pmopt_config *cfg, const char *cycle_path,
                          pmo_err *err)
{
    memset(&env->cyc, 0, sizeof env->cyc);
    memset(&env->load, 0, sizeof env->load);
    env->cfg = *cfg;
    pmo_status st = pmopt_config_load_cycle(&env->cfg, cycle_path, &env->cyc, err);
    if (st != PMO_OK) {
        return st;
    }
    st = veh_demand_create(&env->cfg.veh, &env->cyc, env->cfg.sim.ts_s, &env->load, err);
    if (st != PMO_OK) {
        cycle_free(&env->cyc);
        return st;
    }
    /* the whole account (the loss split, the aging counters), as 'pmopt
     * simulate' prints it */
    env->setup = (sim_setup){.plant = &env->cfg.plant,
                             .load = &env->load,
                             .alpha = env->cfg.objective.alpha,
                             .beta = env->cfg.objective.beta,
                             .skip_energy_detail = false,
                             .aging = true,
                             .soc_guard = false};
    env->trace_every = (size_t)fmax(1.0, floor(0.1 / env->cfg.sim.ts_s + 0.5));
    return PMO_OK;
}

void study_env_destroy(study_env *env)
{
    if (env == NULL) {
        return;
    }
    veh_demand_free(&env->load);
    cycle_free(&env->cyc);
}

typedef struct trace_acc {
    FILE *fp;         /* NULL: statistics only */
    size_t every, k;
    double mean_sc, m2_sc;   /* Welford */
    double bat_min, bat_max;
} trace_acc;

static void trace_on_sample(const sim_sample *s, void *user)
{
    trace_acc *a = user;
    ++a->k;
    double d = s->soc_sc - a->mean_sc;
    a->mean_sc += d / (double)a->k;
    a->m2_sc += d * (s->soc_sc - a->mean_sc);
    a->bat_min = fmin(a->bat_min, s->soc_bat);
    a->bat_max = fmax(a->bat_max, s->soc_bat);
    if (a->fp != NULL && (a->k - 1) % a->every == 0) {
        fprintf(a->fp, "%.3f,%.9g,%.9g,%.6g,%.6g,%.6g,%.6g,%.6g,%d\n", s->t_s, s->soc_bat,
                s->soc_sc, s->p_fc_W / PMO_W_PER_KW, s->i_board_A, s->i_fc_A, s->i_bat_A,
                s->i_sc_A, s->mode);
    }
}

pmo_status study_simulate(const study_env *env, const design *d, const char *trace_path,
                          study_run *out, pmo_err *err)
{
    out->soc_sc_std = NAN;
    out->soc_bat_range = NAN;
    trace_acc acc = {NULL, env->trace_every, 0, 0.0, 0.0, INFINITY, -INFINITY};
    pmo_atomic_file f;
    if (trace_path != NULL) {
        pmo_status st = pmo_atomic_open(&f, trace_path, err);
        if (st != PMO_OK) {
            return st;
        }
        acc.fp = f.fp;
        fprintf(f.fp, "t_s,soc_bat,soc_sc,p_fc_kW,i_board_A,i_fc_A,i_bat_A,i_sc_A,mode\n");
    }
    sim_workspace ws;
    sim_workspace_init(&ws);
    pmo_status st = sim_run(&env->setup, d, PLANT_FIDELITY_FAST, &ws, trace_on_sample, &acc,
                            &out->res, err);
    sim_workspace_free(&ws);
    if (st != PMO_OK) {
        if (trace_path != NULL) {
            pmo_atomic_abort(&f);
        }
        return st;
    }
    if (acc.k > 0) {
        out->soc_sc_std = sqrt(acc.m2_sc / (double)acc.k);
        out->soc_bat_range = acc.bat_max - acc.bat_min;
    }
    if (trace_path != NULL) {
        return pmo_atomic_commit(&f, err);
    }
    return PMO_OK;
}

const char *study_energy_name(study_energy_item k)
{
#define STUDY_AS_TEXT(name, text) text,
    static const char *const names[STUDY_E_N] = {STUDY_ENERGY_LIST(STUDY_AS_TEXT)};
#undef STUDY_AS_TEXT
    return (size_t)k < STUDY_E_N ? names[k] : "?";
}

void study_energy_of(const sim_result *r, const cb_fit *fuel_fit, double v[STUDY_E_N])
{
    const double k = 1.0 / PMO_J_PER_KJ;
    v[STUDY_E_FUEL_KJ] = cb_quantity_of(r, CB_FUEL_KJ);
    v[STUDY_E_H2_G] = cb_quantity_of(r, CB_H2_G);
    v[STUDY_E_J_FC_KJ] = cb_quantity_of(r, CB_J_FC_KJ);
    v[STUDY_E_DE_STORE_KJ] = r->de_store_J * k;
    v[STUDY_E_E_TOTAL_KJ] = r->e_total_J * k;
    v[STUDY_E_FUEL_SUSTAIN_KJ] = fuel_fit != NULL
                                ? cb_sustain(fuel_fit, v[STUDY_E_FUEL_KJ], v[STUDY_E_DE_STORE_KJ])
                                : NAN;
    v[STUDY_E_E_TERMINAL_KJ] = r->e_terminal_J * k;
    v[STUDY_E_E_LOAD_KJ] = r->e_load_J * k;
    v[STUDY_E_UNMET_KJ] = r->e_unmet_J * k;
    v[STUDY_E_E_LOSS_DCDC_KJ] = r->e_loss_dcdc_J * k;
    v[STUDY_E_E_LOSS_BAT_KJ] = r->e_loss_bat_J * k;
    v[STUDY_E_E_LOSS_SC_KJ] = r->e_loss_sc_J * k;
    v[STUDY_E_E_LOSS_RESISTIVE_KJ] = (r->e_loss_bat_J + r->e_loss_sc_series_J) * k;
    v[STUDY_E_E_LOSS_SELFDISCHARGE_KJ] = r->e_loss_sc_leak_J * k;
}

void study_nonoptimal(const study_env *env, design *d)
{
    design_nonoptimal(d);
    d->ctrl.ts_s = env->cfg.sim.ts_s;
}

pmo_status study_charge_balance(const study_env *env, const design *d, charge_balance *out,
                                pmo_err *err)
{
    /* the fit needs only the fuel and dE_store, which the detail does not
     * change (sim.h) */
    sim_setup s = env->setup;
    s.skip_energy_detail = true;
    s.aging = false;
    sim_workspace ws;
    sim_workspace_init(&ws);
    pmo_status st = charge_balance_run(&s, d, PLANT_FIDELITY_FAST, &ws, out, err);
    sim_workspace_free(&ws);
    return st;
}

void study_cb_range(const charge_balance *cb, double *lo_kJ, double *hi_kJ)
{
    *lo_kJ = *hi_kJ = NAN;
    for (size_t i = 0; i < cb->n; ++i) {
        double x = cb->pts[i].de_store_kJ;
        *lo_kJ = i == 0 ? x : fmin(*lo_kJ, x);
        *hi_kJ = i == 0 ? x : fmax(*hi_kJ, x);
    }
}
