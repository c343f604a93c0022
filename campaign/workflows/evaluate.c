/*
 * evaluate.c -- controllers and the DP optimum per drive cycle
 * (evaluate.h): the single sets through sim_run and their charge balance,
 * the multi-set controllers through multisim.h, the DP through
 * baselines/dp.h, then the table, the CSV and the plot of the gaps.
 */
#include "evaluate.h"
#include "mat_io.h"

#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "charge_balance.h"
#include "config.h"
#include "dp.h"
#include "multiset.h"
#include "multisim.h"
#include "params_io.h"
#include "plot.h"
#include "pmo_io.h"
#include "pmo_util.h"
#include "units.h"

void evaluate_request_defaults(evaluate_request *rq)
{
    memset(rq, 0, sizeof *rq);
    rq->dp = true;
}

void evaluate_result_free(evaluate_result *r)
{
    if (r != NULL) {
        free(r->cycles);
        r->cycles = NULL;
        r->n_cycles = 0;
    }
}

typedef struct ev_ctrl {
    bool multi;
    pmopt_params_file pf;
    pmopt_multiset *ms;     /* owned (multi) */
    pm_multi_params mp;     /* points into ms */
} ev_ctrl;

typedef struct ev_inputs {
    pmopt_config cfg;
    ev_ctrl ctrl[EVAL_MAX_CONTROLLERS];
    size_t n_ctrl;
    cycle cyc[EVAL_MAX_CYCLES];
    size_t n_cyc;
} ev_inputs;

static void ev_inputs_free(ev_inputs *in)
{
    for (size_t i = 0; i < in->n_ctrl; ++i) {
        free(in->ctrl[i].ms);
    }
    for (size_t i = 0; i < in->n_cyc; ++i) {
        cycle_free(&in->cyc[i]);
    }
    in->n_ctrl = in->n_cyc = 0;
}

/* The file's base name without its extension. */
static void ev_label(const char *path, char *out, size_t n)
{
    const char *b = strrchr(path, '/');
    b = b != NULL ? b + 1 : path;
    const char *dot = strrchr(b, '.');
    size_t len = dot != NULL && dot != b ? (size_t)(dot - b) : strlen(b);
    snprintf(out, n, "%.*s", (int)len, b);
}

static pmo_status ev_load(const evaluate_request *rq, ev_inputs *in, evaluate_result *out,
                          pmo_err *err)
{
    if (rq->n_params == 0 || rq->n_params > EVAL_MAX_CONTROLLERS) {
        return pmo_fail(err, PMO_ERR_ARG,
                        "%zu controllers given (expected 1 .. %d --params files)", rq->n_params,
                        EVAL_MAX_CONTROLLERS);
    }
    if (rq->n_cycles == 0 || rq->n_cycles > EVAL_MAX_CYCLES) {
        return pmo_fail(err, PMO_ERR_ARG, "%zu cycles given (expected 1 .. %d CYCLE.csv after "
                                          "--cycles)",
                        rq->n_cycles, EVAL_MAX_CYCLES);
    }
    if ((rq->dp_grid_bat != 0 && (rq->dp_grid_bat < DP_GRID_MIN || rq->dp_grid_bat > DP_GRID_MAX)) ||
        (rq->dp_grid_sc != 0 && (rq->dp_grid_sc < DP_GRID_MIN || rq->dp_grid_sc > DP_GRID_MAX)) ||
        rq->dp_stage_s < 0.0) {
        return pmo_fail(err, PMO_ERR_ARG,
                        "DP grid %zu x %zu, stage %g s (expected %d .. %d points per axis, a "
                        "stage > 0)",
                        rq->dp_grid_bat, rq->dp_grid_sc, rq->dp_stage_s, DP_GRID_MIN, DP_GRID_MAX);
    }
    pmo_status st = pmopt_config_load_set(rq->config_path, rq->sets, rq->n_sets, &in->cfg, err);
    if (st != PMO_OK) {
        return pmo_as_input_error(st, err);
    }
    const double ts_s = in->cfg.sim.ts_s;
    for (size_t i = 0; i < rq->n_params; ++i) {
        ev_ctrl *c = &in->ctrl[i];
        const char *path = rq->params[i];
        in->n_ctrl = i + 1;
        ev_label(path, out->label[i], sizeof out->label[i]);
        for (size_t j = 0; j < i; ++j) {
            if (strcmp(out->label[j], out->label[i]) == 0) {
                char tmp[EVAL_LABEL_LEN];
                snprintf(tmp, sizeof tmp, "%.26s_%zu", out->label[i], i + 1); /* fits any i */
                snprintf(out->label[i], sizeof out->label[i], "%s", tmp);
            }
        }
        double set_ts = NAN;
        if (multiset_is_file(path)) {
            c->multi = true;
            c->ms = calloc(1, sizeof *c->ms);
            if (c->ms == NULL) {
                return pmo_fail(err, PMO_ERR_NOMEM, "%s: out of memory", path);
            }
            if ((st = multiset_read(path, c->ms, err)) != PMO_OK) {
                return st;
            }
            multiset_params(c->ms, &c->mp);
            set_ts = c->ms->ts_s;
        } else {
            pm_params base;
            pm_params_nonoptimal(&base);
            base.ts_s = ts_s;
            if ((st = pmopt_params_read(path, &base, &c->pf, err)) != PMO_OK) {
                return pmo_as_input_error(st, err);
            }
            set_ts = c->pf.design.ctrl.ts_s;
        }
        out->multi[i] = c->multi;
        if (!(fabs(set_ts - ts_s) <= 1e-12)) {
            return pmo_fail(err, PMO_ERR_PARSE,
                            "%s:0: sample time %g s differs from the config's [sim] ts_s = %g "
                            "(expected the same sample time)",
                            path, set_ts, ts_s);
        }
    }
    out->cycles = calloc(rq->n_cycles, sizeof *out->cycles);
    if (out->cycles == NULL) {
        return pmo_fail(err, PMO_ERR_NOMEM, "evaluate: out of memory");
    }
    for (size_t i = 0; i < rq->n_cycles; ++i) {
        eval_cycle *ec = &out->cycles[i];
        if ((st = cycle_load_csv(rq->cycles[i], &in->cyc[i], err)) != PMO_OK) {
            return pmo_as_input_error(st, err);
        }
        in->n_cyc = i + 1;
        out->n_cycles = i + 1;
        if ((st = pmopt_config_file_hash(rq->cycles[i], &ec->hash, err)) != PMO_OK) {
            return pmo_as_input_error(st, err);
        }
        const char *b = strrchr(rq->cycles[i], '/');
        snprintf(ec->name, sizeof ec->name, "%s", b != NULL ? b + 1 : rq->cycles[i]);
        ec->duration_s = cycle_duration_s(&in->cyc[i]);
        ec->distance_km = cycle_distance_m(&in->cyc[i]) / 1000.0;
        for (size_t c = 0; c < in->n_ctrl; ++c) {
            const pmopt_multiset *ms = in->ctrl[c].ms;
            for (size_t t = 0; ms != NULL && t < ms->n_training; ++t) {
                ec->training = ec->training || ms->training_hash[t] == ec->hash;
            }
        }
    }
    return PMO_OK;
}

/* The campaign's constraints (campaign.h) on a finished run. */
static size_t ev_violations(const pmopt_config *cfg, const sim_result *r)
{
    const plant_params *pl = &cfg->plant;
    size_t v = 0;
    v += r->e_unmet_J / PMO_J_PER_KJ > cfg->optimize.unmet_tol_kJ;
    v += r->soc_bat_min < pl->bat.soc_min_frac;
    v += r->soc_bat_max > pl->bat.soc_max_frac;
    v += r->soc_sc_min < pl->sc.soc_min_frac;
    v += r->soc_sc_max > pl->sc.soc_max_frac;
    v += r->i_fc_max_A > pl->fc.i_max_A;
    return v;
}

static void ev_run_nan(eval_run *r, const char *why)
{
    memset(r, 0, sizeof *r);
    double *f[] = {&r->fuel_kJ,     &r->h2_g,         &r->de_store_kJ, &r->de_bat_kJ,
                   &r->de_sc_kJ,    &r->fuel_sustain_kJ, &r->h2_sustain_g,
                   &r->fuel_sustain_each_kJ, &r->cb_slope, &r->cb_r2, &r->unmet_kJ,
                   &r->soc_bat_min, &r->soc_bat_max, &r->soc_sc_min, &r->soc_sc_max,
                   &r->i_fc_max_A,  &r->gap_frac};
    for (size_t i = 0; i < sizeof f / sizeof f[0]; ++i) {
        *f[i] = NAN;
    }
    for (size_t k = 0; k < PM_MULTI_MAX_SETS; ++k) {
        r->set_share[k] = NAN;
    }
    r->gap_basis = '-';
    r->dp_equal_fuel_kJ = NAN;
    r->gap_sustain_frac = NAN;
    snprintf(r->note, sizeof r->note, "%s", why);
}

/* One controller on one cycle: the run from [sim]'s SoCs and its charge balance. */
static void ev_controller(const pmopt_config *cfg, const ev_ctrl *c, const sim_setup *setup,
                          const double *v_mps, sim_workspace *ws, eval_run *out)
{
    sim_result r;
    msim_extra ex;
    charge_balance *cb = calloc(1, sizeof *cb);
    pmo_err e;
    pmo_err_clear(&e);
    pmo_status st = cb == NULL ? pmo_fail(&e, PMO_ERR_NOMEM, "out of memory") : PMO_OK;
    const double sb = cfg->sim.soc_bat_init_frac, ss = cfg->sim.soc_sc_init_frac;
    sim_setup lean = *setup;
    lean.skip_energy_detail = true;
    lean.aging = false;
    if (st == PMO_OK && c->multi) {
        st = msim_run(setup, &c->mp, v_mps, sb, ss, PLANT_FIDELITY_FAST, ws, &r, &ex, &e);
        if (st == PMO_OK) {
            st = msim_charge_balance(&lean, &c->mp, v_mps, PLANT_FIDELITY_FAST, ws, cb, &e);
        }
    } else if (st == PMO_OK) {
        design d = c->pf.design;
        d.soc_bat_init = sb;
        d.soc_sc_init = ss;
        st = sim_run(setup, &d, PLANT_FIDELITY_FAST, ws, NULL, NULL, &r, &e);
        if (st == PMO_OK) {
            st = charge_balance_run(&lean, &d, PLANT_FIDELITY_FAST, ws, cb, &e);
        }
    }
    if (st != PMO_OK) {
        ev_run_nan(out, e.msg);
        free(cb);
        return;
    }
    const double kJ = PMO_J_PER_KJ;
    memset(out, 0, sizeof *out);
    out->ok = true;
    out->fuel_kJ = r.fuel_J / kJ;
    out->h2_g = r.h2_kg * 1e3;
    out->de_store_kJ = r.de_store_J / kJ;
    out->de_bat_kJ = r.de_bat_J / kJ;
    out->de_sc_kJ = r.de_sc_J / kJ;
    out->fuel_sustain_kJ = cb_sustain(&cb->fit[CB_FUEL_KJ], out->fuel_kJ, out->de_store_kJ);
    out->h2_sustain_g = cb_sustain(&cb->fit[CB_H2_G], out->h2_g, out->de_store_kJ);
    out->fuel_sustain_each_kJ =
        cb->have_each ? cb_sustain_each(&cb->fit_each[CB_FUEL_KJ], out->fuel_kJ,
                                        out->de_bat_kJ, out->de_sc_kJ)
                      : NAN;
    out->cb_slope = cb->fit[CB_FUEL_KJ].slope;
    out->cb_r2 = cb->fit[CB_FUEL_KJ].r2;
    out->unmet_kJ = r.e_unmet_J / kJ;
    out->soc_bat_min = r.soc_bat_min;
    out->soc_bat_max = r.soc_bat_max;
    out->soc_sc_min = r.soc_sc_min;
    out->soc_sc_max = r.soc_sc_max;
    out->i_fc_max_A = r.i_fc_max_A;
    out->violations = ev_violations(cfg, &r);
    out->mode_switches = r.mode_switches;
    out->gap_frac = NAN;
    out->gap_basis = '-';
    out->dp_equal_fuel_kJ = NAN;
    out->gap_sustain_frac = NAN;
    for (size_t k = 0; k < PM_MULTI_MAX_SETS; ++k) {
        out->set_share[k] = NAN;
    }
    if (c->multi) {
        out->set_switches = ex.set_switches;
        for (size_t k = 0; k < c->mp.n_sets; ++k) {
            out->set_share[k] = r.samples > 0 ? (double)ex.set_samples[k] / (double)r.samples
                                              : NAN;
        }
    }
    free(cb);
}

/* The cycle extended by standstill (at its last speed) to whole stages. */
static pmo_status ev_pad(const cycle *cyc, double stage_s, cycle *out, double *pad_s,
                         pmo_err *err)
{
    double d = cycle_duration_s(cyc);
    double n = ceil(d / stage_s - 1e-9);
    *pad_s = n * stage_s - d;
    if (*pad_s < 1e-9) {
        *pad_s = 0.0;
        return cycle_from_points(cyc->t_s, cyc->v_mps, cyc->n, cyc->name, out, err);
    }
    double *t = malloc((cyc->n + 1) * sizeof *t), *v = malloc((cyc->n + 1) * sizeof *v);
    if (t == NULL || v == NULL) {
        free(t);
        free(v);
        return pmo_fail(err, PMO_ERR_NOMEM, "evaluate: out of memory");
    }
    memcpy(t, cyc->t_s, cyc->n * sizeof *t);
    memcpy(v, cyc->v_mps, cyc->n * sizeof *v);
    t[cyc->n] = n * stage_s;
    v[cyc->n] = cyc->v_mps[cyc->n - 1];
    pmo_status st = cycle_from_points(t, v, cyc->n + 1, cyc->name, out, err);
    free(t);
    free(v);
    return st;
}

/* What one DP solve gives. */
typedef struct ev_dp_out {
    bool ok;
    bool infeasible;
    double fuel_kJ, de_store_kJ, model_fuel_kJ, wall_s, pad_s;
    char note[EVAL_NOTE_LEN];
} ev_dp_out;

/* The DP optimum of one cycle (fuel, final stored energy >= initial +
 * target_J), its policy replayed on the fast plant. */
static void ev_dp(const evaluate_request *rq, const pmopt_config *cfg, const cycle *cyc,
                  double target_J, ev_dp_out *d, evaluate_result *res)
{
    dp_options o;
    dp_options_default(&o);
    if (rq->dp_grid_bat != 0) {
        o.n_soc_bat = rq->dp_grid_bat;
    }
    if (rq->dp_grid_sc != 0) {
        o.n_soc_sc = rq->dp_grid_sc;
    }
    if (rq->dp_stage_s > 0.0) {
        o.stage_s = rq->dp_stage_s;
    }
    o.threads = rq->threads;
    snprintf(res->grid, sizeof res->grid, "%zux%zu", o.n_soc_bat, o.n_soc_sc);
    res->stage_s = o.stage_s;
    memset(d, 0, sizeof *d);
    d->fuel_kJ = d->de_store_kJ = d->model_fuel_kJ = d->wall_s = NAN;
    cycle padded;
    veh_demand load;
    memset(&padded, 0, sizeof padded);
    memset(&load, 0, sizeof load);
    pmo_err e;
    pmo_err_clear(&e);
    pmo_status st = ev_pad(cyc, o.stage_s, &padded, &d->pad_s, &e);
    if (st == PMO_OK) {
        st = veh_demand_create(&cfg->veh, &padded, cfg->sim.ts_s, &load, &e);
    }
    bl_problem p = {.plant = &cfg->plant,
                    .load = &load,
                    .soc_bat_init = cfg->sim.soc_bat_init_frac,
                    .soc_sc_init = cfg->sim.soc_sc_init_frac,
                    .objective = BL_OBJECTIVE_H2,
                    .de_store_target_J = target_J};
    if (st == PMO_OK) {
        st = dp_options_validate(&p, &o, &e);
    }
    if (st == PMO_OK && (double)dp_memory_bytes(&p, &o) / 1048576.0 > (double)o.memory_cap_MB) {
        st = pmo_fail(&e, PMO_ERR_RANGE, "the DP needs %.0f MiB (expected at most %zu MiB: a "
                                         "coarser grid)",
                      (double)dp_memory_bytes(&p, &o) / 1048576.0, o.memory_cap_MB);
    }
    dp_result dp;
    memset(&dp, 0, sizeof dp);
    bool solved = false;
    if (st == PMO_OK) {
        st = dp_solve(&p, &o, &dp, &e);
        solved = st == PMO_OK;
    }
    bl_run_result fast;
    if (st == PMO_OK) {
        st = dp_replay(&dp, BL_PLANT_FAST, NULL, NULL, &fast, &e);
    }
    if (st == PMO_OK) {
        d->ok = true;
        d->fuel_kJ = fast.fuel_J / PMO_J_PER_KJ;
        d->de_store_kJ = fast.de_store_J / PMO_J_PER_KJ;
        d->model_fuel_kJ = dp.fuel_J / PMO_J_PER_KJ;
        d->wall_s = dp.wall_s;
    } else {
        d->infeasible = st == PMO_ERR_INFEASIBLE;
        snprintf(d->note, sizeof d->note, "%s%s", d->infeasible ? "infeasible: " : "", e.msg);
    }
    if (solved) {
        dp_result_free(&dp);
    }
    veh_demand_free(&load);
    cycle_free(&padded);
}

/* The DP results of a cycle and the gaps of its runs (evaluate.h). */
static void ev_cycle_dp(const evaluate_request *rq, const pmopt_config *cfg, const cycle *cyc,
                        size_t n_ctrl, eval_cycle *ec, evaluate_result *res)
{
    ev_dp_out d;
    ev_dp(rq, cfg, cyc, 0.0, &d, res);
    ec->dp_ok = d.ok;
    ec->dp_fuel_kJ = d.fuel_kJ;
    ec->dp_de_store_kJ = d.de_store_kJ;
    ec->dp_model_fuel_kJ = d.model_fuel_kJ;
    ec->dp_wall_s = d.wall_s;
    ec->dp_pad_s = d.pad_s;
    snprintf(ec->dp_note, sizeof ec->dp_note, "%s", d.note);
    /* the DP's small stored-energy change at the first controller's price */
    double slope = ec->run[0].ok ? ec->run[0].cb_slope : NAN;
    ec->dp_fuel_sustain_kJ =
        d.ok ? d.fuel_kJ - (isfinite(slope) ? slope : 0.0) * d.de_store_kJ : NAN;
    for (size_t c = 0; c < n_ctrl; ++c) {
        eval_run *run = &ec->run[c];
        if (!run->ok) {
            continue;
        }
        if (d.ok) {
            run->gap_sustain_frac = run->fuel_sustain_kJ / ec->dp_fuel_sustain_kJ - 1.0;
        }
        if (run->unmet_kJ > cfg->optimize.unmet_tol_kJ) {
            continue; /* the DP meets the load: nothing to compare with */
        }
        /* like with like: the DP ending where the run ended */
        ev_dp_out q;
        ev_dp(rq, cfg, cyc, run->de_store_kJ * PMO_J_PER_KJ, &q, res);
        if (q.ok) {
            run->dp_equal_fuel_kJ = q.fuel_kJ;
            run->gap_frac = run->fuel_kJ / q.fuel_kJ - 1.0;
            run->gap_basis = 'e';
        } else {
            snprintf(run->note, sizeof run->note, "DP at the run's dE_store: %.480s", q.note);
        }
    }
}

static void ev_summaries(evaluate_result *r)
{
    memset(r->summary, 0, sizeof r->summary);
    for (size_t role = 0; role < 2; ++role) {
        for (size_t c = 0; c < r->n_controllers; ++c) {
            eval_summary *s = &r->summary[role][c];
            double sum = 0.0, vs = 0.0, vs_s = 0.0;
            s->gap_max_frac = NAN;
            for (size_t i = 0; i < r->n_cycles; ++i) {
                const eval_cycle *ec = &r->cycles[i];
                const eval_run *run = &ec->run[c];
                if ((role == 0) != ec->training || !run->ok) {
                    continue;
                }
                s->violations += run->violations;
                s->set_switches += run->set_switches;
                if (c > 0 && ec->run[0].ok && isfinite(run->gap_frac) &&
                    isfinite(ec->run[0].gap_frac)) {
                    double d = (1.0 + run->gap_frac) / (1.0 + ec->run[0].gap_frac) - 1.0;
                    vs += d;
                    s->compared += 1;
                    s->worse_than_first += d > 0.0;
                }
                if (c > 0 && ec->run[0].ok && isfinite(run->gap_sustain_frac) &&
                    isfinite(ec->run[0].gap_sustain_frac)) {
                    vs_s += run->fuel_sustain_kJ / ec->run[0].fuel_sustain_kJ - 1.0;
                    s->compared_sustain += 1;
                }
                if (isfinite(run->gap_frac)) {
                    sum += run->gap_frac;
                    s->cycles += 1;
                    s->gap_max_frac = isnan(s->gap_max_frac) || run->gap_frac > s->gap_max_frac
                                          ? run->gap_frac
                                          : s->gap_max_frac;
                }
            }
            s->gap_mean_frac = s->cycles > 0 ? sum / (double)s->cycles : NAN;
            s->vs_first_mean_frac = s->compared > 0 ? vs / (double)s->compared : NAN;
            s->vs_first_sustain_mean_frac =
                s->compared_sustain > 0 ? vs_s / (double)s->compared_sustain : NAN;
        }
    }
}

/* ---- files ---- */

static pmo_status ev_open(pmo_atomic_file *f, const char *dir, const char *name, pmo_err *err)
{
    char path[1200];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    return pmo_atomic_open(f, path, err);
}

static pmo_status ev_close(pmo_atomic_file *f, pmo_err *err)
{
    if (ferror(f->fp)) {
        pmo_atomic_abort(f);
        return pmo_fail(err, PMO_ERR_IO, "evaluate: write failed");
    }
    return pmo_atomic_commit(f, err);
}

/* A note as one CSV field: commas and quotes replaced. */
static void ev_field(const char *in, char *out, size_t n)
{
    snprintf(out, n, "%s", in);
    for (char *p = out; *p != '\0'; ++p) {
        if (*p == ',' || *p == '"' || *p == '\n' || *p == '\r') {
            *p = ';';
        }
    }
}

static const char *ev_role(const eval_cycle *ec)
{
    return ec->training ? "train" : "held-out";
}

static pmo_status ev_write_csv(const char *dir, const evaluate_result *r, pmo_err *err)
{
    pmo_atomic_file f;
    pmo_status st = ev_open(&f, dir, "evaluate.csv", err);
    if (st != PMO_OK) {
        return st;
    }
    fprintf(f.fp, "cycle,role,duration_s,controller,ok,fuel_kJ,h2_g,de_store_kJ,de_bat_kJ,"
                  "de_sc_kJ,fuel_sustain_kJ,h2_sustain_g,fuel_sustain_each_kJ,cb_slope,cb_r2,"
                  "unmet_kJ,soc_bat_min,soc_bat_max,soc_sc_min,soc_sc_max,i_fc_max_A,"
                  "violations,mode_switches,set_switches,set_share,gap_pct,gap_basis,dp_equal_fuel_kJ,"
                  "gap_sustain_pct,note\n");
    char note[EVAL_NOTE_LEN];
    for (size_t i = 0; i < r->n_cycles; ++i) {
        const eval_cycle *ec = &r->cycles[i];
        ev_field(ec->dp_note, note, sizeof note);
        fprintf(f.fp, "%s,%s,%.10g,dp,%d,%.6f,nan,%.6f,nan,nan,%.6f,nan,nan,nan,nan,nan,nan,nan,"
                      "nan,nan,nan,0,0,0,,nan,-,nan,nan,pad %.3g s%s%s\n",
                ec->name, ev_role(ec), ec->duration_s, ec->dp_ok ? 1 : 0, ec->dp_fuel_kJ,
                ec->dp_de_store_kJ, ec->dp_fuel_sustain_kJ, ec->dp_pad_s,
                note[0] != '\0' ? "; " : "", note);
        for (size_t c = 0; c < r->n_controllers; ++c) {
            const eval_run *run = &ec->run[c];
            ev_field(run->note, note, sizeof note);
            char share[128] = "";
            size_t len = 0;
            for (size_t k = 0; r->multi[c] && k < PM_MULTI_MAX_SETS; ++k) {
                if (!isnan(run->set_share[k])) {
                    pmo_appendf(share, sizeof share, &len, "%s%.4f", k > 0 ? ";" : "",
                                run->set_share[k]);
                }
            }
            fprintf(f.fp,
                    "%s,%s,%.10g,%s,%d,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,"
                    "%.6f,%.6f,%.6f,%.6f,%.6f,%zu,%zu,%zu,%s,%.4f,%c,%.6f,%.4f,%s\n",
                    ec->name, ev_role(ec), ec->duration_s, r->label[c], run->ok ? 1 : 0,
                    run->fuel_kJ, run->h2_g, run->de_store_kJ, run->de_bat_kJ, run->de_sc_kJ,
                    run->fuel_sustain_kJ, run->h2_sustain_g, run->fuel_sustain_each_kJ,
                    run->cb_slope, run->cb_r2, run->unmet_kJ, run->soc_bat_min, run->soc_bat_max,
                    run->soc_sc_min, run->soc_sc_max, run->i_fc_max_A, run->violations,
                    run->mode_switches, run->set_switches, share, run->gap_frac * 100.0,
                    run->gap_basis, run->dp_equal_fuel_kJ, run->gap_sustain_frac * 100.0, note);
        }
    }
    return ev_close(&f, err);
}

static void ev_pct(FILE *fp, double frac)
{
    if (isfinite(frac)) {
        fprintf(fp, "%+.2f %%", frac * 100.0);
    } else {
        fputs("–", fp);
    }
}

static pmo_status ev_write_summary(const char *dir, const evaluate_request *rq,
                                   const evaluate_result *r, pmo_err *err)
{
    pmo_atomic_file f;
    pmo_status st = ev_open(&f, dir, "summary.md", err);
    if (st != PMO_OK) {
        return st;
    }
    FILE *fp = f.fp;
    fprintf(fp, "# pmopt evaluate\n\nConfig `%s`; every run from its [sim] initial SoCs on the "
                "fast plant.\n\n",
            rq->config_path);
    if (rq->dp) {
        fprintf(fp,
                "- **gap**: the run's fuel over the DP optimum's (fuel objective, grid %s, %g s "
                "stages, its policy replayed on the fast plant) solved for the run's own "
                "stored-energy change ΔE, minus 1: like with like, no extrapolation. None where "
                "the run left load unmet or the DP cannot end at that ΔE.\n"
                "- **J1711**: the fuel charge-corrected to ΔE = 0 with the controller's own "
                "charge balance on the cycle (12 runs, SAE J1711 style), shown where the "
                "charge-sustaining DP (**DP kJ**) is feasible; an extrapolation that drifts as "
                "|ΔE| grows against the fuel.\n"
                "- **vs**: the ratio of (1 + gap) to the first controller's.\n\n",
                r->grid, r->stage_s);
    } else {
        fprintf(fp, "No DP was run.\n\n");
    }
    fprintf(fp, "Controllers:");
    for (size_t c = 0; c < r->n_controllers; ++c) {
        fprintf(fp, " `%s` (%s%s)%s", r->label[c], rq->params[c],
                r->multi[c] ? ", multi-set" : "", c + 1 < r->n_controllers ? "," : ".\n\n");
    }
    fprintf(fp, "| cycle | role | s | DP kJ |");
    for (size_t c = 0; c < r->n_controllers; ++c) {
        fprintf(fp, " %s fuel kJ | ΔE kJ | J1711 kJ | gap |", r->label[c]);
        if (c > 0) {
            fprintf(fp, " vs %s |", r->label[0]);
        }
        if (r->multi[c]) {
            fprintf(fp, " switches |");
        }
    }
    fprintf(fp, " violations |\n|---|---|---|---|");
    for (size_t c = 0; c < r->n_controllers; ++c) {
        fprintf(fp, "---|---|---|---|%s%s", c > 0 ? "---|" : "", r->multi[c] ? "---|" : "");
    }
    fprintf(fp, "---|\n");
    for (size_t i = 0; i < r->n_cycles; ++i) {
        const eval_cycle *ec = &r->cycles[i];
        fprintf(fp, "| %s | %s | %.0f | ", ec->name, ev_role(ec), ec->duration_s);
        if (ec->dp_ok) {
            fprintf(fp, "%.1f |", ec->dp_fuel_sustain_kJ);
        } else {
            fprintf(fp, "infeasible |");
        }
        size_t viol = 0;
        for (size_t c = 0; c < r->n_controllers; ++c) {
            const eval_run *run = &ec->run[c];
            viol += run->violations;
            if (run->ok) {
                fprintf(fp, " %.1f | %+.1f | ", run->fuel_kJ, run->de_store_kJ);
                if (ec->dp_ok) {
                    fprintf(fp, "%.1f |", run->fuel_sustain_kJ);
                } else {
                    fprintf(fp, "– |");
                }
            } else {
                fprintf(fp, " failed | – | – |");
            }
            fputc(' ', fp);
            ev_pct(fp, run->gap_frac);
            fprintf(fp, " |");
            if (c > 0) {
                fputc(' ', fp);
                ev_pct(fp, (1.0 + run->gap_frac) / (1.0 + ec->run[0].gap_frac) - 1.0);
                fprintf(fp, " |");
            }
            if (r->multi[c]) {
                fprintf(fp, " %zu |", run->set_switches);
            }
        }
        fprintf(fp, " %zu |\n", viol);
    }
    static const char *const roles[2] = {"training cycles", "held-out cycles"};
    for (size_t role = 0; role < 2; ++role) {
        fprintf(fp, "\nOver the %s:\n\n", roles[role]);
        for (size_t c = 0; c < r->n_controllers; ++c) {
            const eval_summary *s = &r->summary[role][c];
            fprintf(fp, "- `%s`: mean gap ", r->label[c]);
            ev_pct(fp, s->gap_mean_frac);
            fprintf(fp, ", largest ");
            ev_pct(fp, s->gap_max_frac);
            fprintf(fp, " (%zu cycles with a DP to compare with)", s->cycles);
            if (c > 0) {
                fprintf(fp, "; against `%s` ", r->label[0]);
                ev_pct(fp, s->vs_first_mean_frac);
                fprintf(fp, " on average, worse on %zu of %zu; J1711-corrected ", s->worse_than_first,
                        s->compared);
                ev_pct(fp, s->vs_first_sustain_mean_frac);
                fprintf(fp, " over %zu", s->compared_sustain);
            }
            fprintf(fp, "; %zu constraint violations", s->violations);
            if (r->multi[c]) {
                fprintf(fp, ", %zu set switches", s->set_switches);
            }
            fprintf(fp, "\n");
        }
    }
    return ev_close(&f, err);
}

static pmo_status ev_write_gap(const char *dir, const evaluate_result *r, pmo_err *err)
{
    pmo_atomic_file f;
    pmo_status st = ev_open(&f, dir, "gap.csv", err);
    if (st != PMO_OK) {
        return st;
    }
    fprintf(f.fp, "# index,cycle,role");
    for (size_t c = 0; c < r->n_controllers; ++c) {
        fprintf(f.fp, ",gap_pct_%s", r->label[c]);
    }
    fputc('\n', f.fp);
    for (size_t i = 0; i < r->n_cycles; ++i) {
        const eval_cycle *ec = &r->cycles[i];
        fprintf(f.fp, "%zu,%s%s,%s", i, ec->training ? "*" : "", ec->name, ev_role(ec));
        for (size_t c = 0; c < r->n_controllers; ++c) {
            fprintf(f.fp, ",%.4f", ec->run[c].gap_frac * 100.0);
        }
        fputc('\n', f.fp);
    }
    return ev_close(&f, err);
}

static void ev_plot(const char *dir, evaluate_result *r)
{
    char body[2048], script[5000];
    size_t len = 0;
    pmo_appendf(body, sizeof body, &len,
                "set datafile separator ','\nset grid ytics\nset style data histogram\n"
                "set style histogram cluster gap 1\nset style fill solid 0.8 border -1\n"
                "set boxwidth 0.9\nset xtics rotate by -40 noenhanced\n"
                "set ylabel 'charge-corrected fuel above the DP optimum [%%]'\n"
                "set title 'per-cycle gap to the DP (* training cycle)' noenhanced\n"
                "set key top left noenhanced\nplot ");
    for (size_t c = 0; c < r->n_controllers; ++c) {
        pmo_appendf(body, sizeof body, &len, "%s'gap.csv' using %zu%s title '%s'",
                    c > 0 ? ", " : "", c + 4, c == 0 ? ":xtic(2)" : "", r->label[c]);
    }
    pmo_appendf(body, sizeof body, &len, "\n");
    snprintf(script, sizeof script,
             "# gap: written by pmopt evaluate; re-run with 'gnuplot gap.gp' here\n"
             "set terminal pngcairo size 1200,600\nset output 'gap.png'\n%s"
             "set terminal svg size 1200,600\nset output 'gap.svg'\n%s",
             body, body);
    pmo_err note;
    pmo_err_clear(&note);
    r->plot_made = pmopt_gnuplot(dir, "gap", script, &note);
    snprintf(r->plot_note, sizeof r->plot_note, "%s", note.msg);
}

pmo_status campaign_evaluate(const evaluate_request *rq, evaluate_result *out, pmo_err *err)
{
    const double t0_s = pmo_now_s();
    memset(out, 0, sizeof *out);
    ev_inputs *in = calloc(1, sizeof *in);
    if (in == NULL) {
        return pmo_fail(err, PMO_ERR_NOMEM, "evaluate: out of memory");
    }
    pmo_status st = ev_load(rq, in, out, err);
    out->n_controllers = in->n_ctrl;
    sim_workspace ws;
    sim_workspace_init(&ws);
    for (size_t i = 0; st == PMO_OK && i < in->n_cyc; ++i) {
        eval_cycle *ec = &out->cycles[i];
        veh_demand load;
        if ((st = veh_demand_create(&in->cfg.veh, &in->cyc[i], in->cfg.sim.ts_s, &load, err)) !=
            PMO_OK) {
            st = pmo_as_input_error(st, err);
            break;
        }
        veh_demand_stats stats;
        veh_demand_stats_compute(&load, &stats);
        ec->demand_kJ = stats.energy_net_J / PMO_J_PER_KJ;
        double *v = msim_speeds(&in->cyc[i], &load);
        if (v == NULL) {
            veh_demand_free(&load);
            st = pmo_fail(err, PMO_ERR_NOMEM, "evaluate: out of memory");
            break;
        }
        sim_setup setup = {.plant = &in->cfg.plant, .load = &load, .alpha = in->cfg.objective.alpha,
                           .beta = in->cfg.objective.beta, .skip_energy_detail = true,
                           .aging = false};
        for (size_t c = 0; c < in->n_ctrl; ++c) {
            ev_controller(&in->cfg, &in->ctrl[c], &setup, v, &ws, &ec->run[c]);
            out->failures += !ec->run[c].ok;
        }
        free(v);
        veh_demand_free(&load);
        if (rq->dp) {
            ev_cycle_dp(rq, &in->cfg, &in->cyc[i], in->n_ctrl, ec, out);
        } else {
            ec->dp_ok = false;
            ec->dp_fuel_kJ = ec->dp_de_store_kJ = ec->dp_fuel_sustain_kJ = NAN;
            ec->dp_model_fuel_kJ = ec->dp_wall_s = NAN;
            snprintf(ec->dp_note, sizeof ec->dp_note, "not run");
        }
    }
    sim_workspace_free(&ws);
    if (st == PMO_OK) {
        ev_summaries(out);
        out->wall_s = pmo_now_s() - t0_s;
        st = pmo_mkdir(rq->out_dir, err);
        if (st == PMO_OK) {
            st = ev_write_csv(rq->out_dir, out, err);
        }
        if (st == PMO_OK) {
            st = ev_write_summary(rq->out_dir, rq, out, err);
        }
        if (st == PMO_OK) {
            st = ev_write_gap(rq->out_dir, out, err);
        }
        static const char *const ev_csvs[] = {"evaluate.csv", "gap.csv"};
        if (st == PMO_OK && rq->mat) {
            st = mat_write_beside(rq->out_dir, ev_csvs, 2u, err);
        }
        if (st == PMO_OK) {
            ev_plot(rq->out_dir, out);
        }
    }
    ev_inputs_free(in);
    free(in);
    return st;
}
