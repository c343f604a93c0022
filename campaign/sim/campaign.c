/*
 * campaign.c -- variables, objectives and constraints of the optimization
 * campaign (see campaign.h for the definitions and the default bounds).
 */
#include "campaign.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "params_io.h"
#include "units.h"

/* f-value of an individual that is infeasible before simulation (the
 * ordering constraint): any finite value would do, constrained domination
 * compares such individuals by their violation only. */
#define CAMPAIGN_F_UNSIMULATED 1.0e30

/* Default charge-sustaining tolerance: 0.5 % of the net demand energy. */
#define CAMPAIGN_SUSTAIN_TOL_FRAC 0.005

typedef struct default_bound {
    const char *key;
    double lo, hi;
} default_bound;

/* Row columns (i_fcin_A's upper bound is the fuel cell's, see below) and the
 * mode-independent fields, as documented in campaign.h. */
static const default_bound default_bounds[] = {
    {"i_fcin_A", 0.0, 0.0},           {"powersplit", -0.5, 3.0},
    {"i_bat_max_A", 0.0, 30.0},       {"i_bat_min_A", -30.0, 0.0},
    {"ratelimit_fc_Aps", 0.05, 2.0},  {"ratelimit_bat_Aps", 1.0, 50.0},
    {"b_min", 0.2, 0.5},              {"b_max", 0.6, 0.9},
    {"sc_min", 0.25, 0.4},            {"sc_max", 0.8, 0.95},
    {"sc_opt_low", 0.45, 0.6},        {"sc_opt_high", 0.65, 0.78},
    {"soc_bat_init", 0.4, 0.8},       {"soc_sc_init", 0.5, 0.8},
};

/* The upper bound of i_fcin_A over the fuel cell's maximum bus current:
 * the non-optimal set asks for up to 11 A of a 9.33 A fuel cell (the plant
 * clamps the request). */
#define CAMPAIGN_I_FCIN_HEADROOM 1.25

static const char *const con_names[CAMPAIGN_MAX_CON] = {
    "g_unmet_kJ",         "g_soc_bat_low_frac", "g_soc_bat_high_frac", "g_soc_sc_low_frac",
    "g_soc_sc_high_frac", "g_order_frac",       "g_fc_A",              "g_sustain_kJ"};

const char *campaign_con_name(const campaign *c, size_t k)
{
    return k < c->n_con ? con_names[k] : NULL;
}

const char *campaign_obj_name(const campaign *c, size_t k)
{
    static const char *const f1[] = {"f1_fuel_kJ", "f1_h2_g", "f1_j_fc_kJ"};
    static const char *const f2[] = {"f2_penalty", "f2_fc_degradation_pct", "f2_bat_wear_pct",
                                     "f2_i_bat_rms_A"};
    switch (k) {
    case 0:
        return f1[c->f1];
    case 1:
        return f2[c->f2];
    case 2:
        return "f3_i_bat_rms_A";
    default:
        return NULL;
    }
}

/* Largest bus-side current the fuel-cell converter can deliver: the output
 * power whose input equals the stack's maximum, by fixed-point iteration on
 * the efficiency (it varies slowly with power). */
static double fc_bus_current_max_A(const plant_params *p)
{
    double p_max_W = fc_power_max_W(&p->fc);
    double p_out_W = p_max_W;
    for (int it = 0; it < 50; ++it) {
        p_out_W = p_max_W * dcdc_eta_frac(&p->dcdc_fc, p_out_W);
    }
    /* a few mA of margin so that the bound is reachable after rounding */
    return floor(p_out_W / p->u_bus_ref_V * 1000.0) / 1000.0;
}

pmo_status campaign_vars_resolve(const pmopt_config *cfg, campaign_vars *vars, pmo_err *err)
{
    memset(vars, 0, sizeof *vars);
    const pmopt_bounds_spec *b = &cfg->bounds;
    bool sustaining = strcmp(cfg->objective.formulation, "sustaining") == 0;
    double i_fc_max_A = fc_bus_current_max_A(&cfg->plant);
    for (size_t k = 0; k < DESIGN_N_VEC; ++k) {
        design_field_desc fdd;
        design_field(k, &fdd);
        const design_field_desc *fd = &fdd;
        double lo = NAN, hi = NAN;
        for (size_t d = 0; d < sizeof default_bounds / sizeof default_bounds[0]; ++d) {
            if (strcmp(default_bounds[d].key, fd->key) == 0) {
                lo = default_bounds[d].lo;
                hi = default_bounds[d].hi;
            }
        }
        if (strcmp(fd->key, "i_fcin_A") == 0) {
            hi = CAMPAIGN_I_FCIN_HEADROOM * i_fc_max_A;
        }
        if (sustaining && (k == DESIGN_F_SOC_BAT_INIT || k == DESIGN_F_SOC_SC_INIT)) {
            if (b->n[k] > 0) {
                return pmo_fail(err, PMO_ERR_PARSE,
                                "%s:%zu: [optimize.bounds] %s is plant state in the sustaining "
                                "formulation (expected [sim] %s_frac instead)",
                                cfg->path,
                                cfg_find_line_in_file(cfg->path, "optimize.bounds", fd->name),
                                fd->name, fd->name);
            }
            vars->fixed[k] = true;
            vars->value[k] = k == DESIGN_F_SOC_BAT_INIT ? cfg->sim.soc_bat_init_frac
                                                        : cfg->sim.soc_sc_init_frac;
            vars->lo[k] = vars->hi[k] = vars->value[k];
            continue;
        }
        /* the row key applies to every mode; the field's own key wins */
        size_t src = PMOPT_N_BOUND_KEYS;
        if (b->n[k] > 0) {
            src = k;
        } else if (fd->mode != PM_MODE_NONE) {
            size_t col = k % PM_ROW_WIDTH;
            if (b->n[DESIGN_N_VEC + col] > 0) {
                src = DESIGN_N_VEC + col;
            }
        }
        if (src < PMOPT_N_BOUND_KEYS) {
            const char *key = pmopt_bounds_key(src);
            if (b->n[src] == 1) {
                vars->fixed[k] = true;
                vars->value[k] = b->v[src][0];
                lo = hi = b->v[src][0];
            } else {
                lo = b->v[src][0];
                hi = b->v[src][1];
                if (!(lo < hi)) {
                    return pmo_fail(err, PMO_ERR_PARSE,
                                    "%s:%zu: [optimize.bounds] %s = %g, %g (expected LO < HI, or "
                                    "one VALUE to fix it)",
                                    cfg->path,
                                    cfg_find_line_in_file(cfg->path, "optimize.bounds", key), key,
                                    lo, hi);
                }
            }
            double plo = 0.0, phi = 0.0;
            if (pmopt_params_range(k, &plo, &phi) && (lo < plo || hi > phi) &&
                strcmp(fd->unit, "soc") != 0) {
                return pmo_fail(err, PMO_ERR_PARSE,
                                "%s:%zu: [optimize.bounds] %s = %g, %g outside %g .. %g (expected "
                                "values a parameter file may hold)",
                                cfg->path,
                                cfg_find_line_in_file(cfg->path, "optimize.bounds", key), key, lo,
                                hi, plo, phi);
            }
            if (strcmp(fd->unit, "soc") == 0 && (lo < 0.0 || hi > 1.0)) {
                return pmo_fail(err, PMO_ERR_PARSE,
                                "%s:%zu: [optimize.bounds] %s outside 0 .. 1 (expected SoC "
                                "fractions)",
                                cfg->path,
                                cfg_find_line_in_file(cfg->path, "optimize.bounds", key), key);
            }
        }
        vars->lo[k] = lo;
        vars->hi[k] = hi;
        if (!vars->fixed[k]) {
            vars->free_index[vars->n_free++] = k;
        }
    }
    if (vars->n_free == 0) {
        return pmo_fail(err, PMO_ERR_PARSE,
                        "%s:%zu: [optimize.bounds] every variable is fixed (expected at least "
                        "one LO, HI)",
                        cfg->path, cfg_find_line_in_file(cfg->path, "optimize.bounds", NULL));
    }
    return PMO_OK;
}

pmo_status campaign_create(campaign *c, const pmopt_config *cfg, const cycle *cyc,
                           size_t n_threads, pmo_err *err)
{
    memset(c, 0, sizeof *c);
    c->cfg = cfg;
    pmo_status st = campaign_vars_resolve(cfg, &c->vars, err);
    if (st != PMO_OK) {
        return st;
    }
    st = veh_demand_create(&cfg->veh, cyc, cfg->sim.ts_s, &c->load, err);
    if (st != PMO_OK) {
        return st;
    }
    const pmopt_objective *ob = &cfg->objective;
    c->f1 = strcmp(ob->f1, "h2") == 0     ? CAMPAIGN_F1_H2
            : strcmp(ob->f1, "j_fc") == 0 ? CAMPAIGN_F1_J_FC
                                          : CAMPAIGN_F1_FUEL;
    c->sustaining = strcmp(ob->formulation, "sustaining") == 0;
    c->sustain_each = strcmp(ob->sustain, "each") == 0;
    c->f2 = !c->sustaining                          ? CAMPAIGN_F2_PENALTY
            : strcmp(ob->f2, "fc_degradation") == 0 ? CAMPAIGN_F2_FC_DEGRADATION
            : strcmp(ob->f2, "bat_wear") == 0       ? CAMPAIGN_F2_BAT_WEAR
                                                    : CAMPAIGN_F2_I_BAT_RMS;
    c->n_con = c->sustaining ? CAMPAIGN_N_CON_BASE + 1 : CAMPAIGN_N_CON_BASE;
    c->n_obj = strcmp(cfg->optimize.f3, "i_bat_rms") == 0 ? 3 : 2;
    /* the search needs the objectives and constraints, not the loss
     * breakdown; the aging counters only when f2 is one of them */
    c->setup = (sim_setup){.plant = &cfg->plant,
                           .load = &c->load,
                           .alpha = ob->alpha,
                           .beta = ob->beta,
                           .skip_energy_detail = true,
                           .aging = c->f2 == CAMPAIGN_F2_FC_DEGRADATION ||
                                    c->f2 == CAMPAIGN_F2_BAT_WEAR};
    design_nonoptimal(&c->base);
    c->base.ctrl.ts_s = cfg->sim.ts_s;
    veh_demand_stats ds;
    veh_demand_stats_compute(&c->load, &ds);
    c->demand_kJ = ds.energy_net_J / PMO_J_PER_KJ;
    c->sustain_tol_kJ = !isnan(ob->sustain_tol_kJ) ? ob->sustain_tol_kJ
                                                   : CAMPAIGN_SUSTAIN_TOL_FRAC * fabs(c->demand_kJ);
    /* the non-optimal set's own run, for the references below and the report */
    design dn = c->base;
    if (c->sustaining) {
        dn.soc_bat_init = cfg->sim.soc_bat_init_frac;
        dn.soc_sc_init = cfg->sim.soc_sc_init_frac;
    }
    sim_workspace ws0;
    sim_workspace_init(&ws0);
    sim_setup full = c->setup;
    full.skip_energy_detail = false;
    full.aging = true;
    pmo_status rst = sim_run(&full, &dn, PLANT_FIDELITY_FAST, &ws0, NULL, NULL, &c->nonopt, err);
    sim_workspace_free(&ws0);
    if (rst != PMO_OK) {
        veh_demand_free(&c->load);
        return pmo_fail(err, PMO_ERR_PARSE,
                        "%s:0: the non-optimal set fails on this plant and cycle: %.400s "
                        "(expected a configuration the built-in set can drive)",
                        cfg->path, err != NULL ? err->msg : "");
    }
    double e_kJ = fmax(ds.energy_net_J, 1.0) / PMO_J_PER_KJ;
    double f1_ref = c->f1 == CAMPAIGN_F1_J_FC ? 2.0 * e_kJ
                    : c->f1 == CAMPAIGN_F1_H2 ? 2.0 * e_kJ * 1e3 / (0.4 * PMO_H2_LHV_JPKG) * 1e3
                                              : 2.0 * e_kJ / 0.4;
    double f2_ref = c->f2 == CAMPAIGN_F2_PENALTY          ? ob->alpha + ob->beta
                    : c->f2 == CAMPAIGN_F2_FC_DEGRADATION ? 2.0 * c->nonopt.fc_degradation_pct
                    : c->f2 == CAMPAIGN_F2_BAT_WEAR       ? 2.0 * c->nonopt.bat_wear_pct
                                                          : cfg->plant.bat.i_max_A;
    c->hv_ref[0] = cfg->optimize.hv_ref_f1 > 0.0 ? cfg->optimize.hv_ref_f1 : f1_ref;
    c->hv_ref[1] = cfg->optimize.hv_ref_f2 > 0.0 ? cfg->optimize.hv_ref_f2 : f2_ref;
    c->hv_ref[2] = cfg->optimize.hv_ref_f3 > 0.0 ? cfg->optimize.hv_ref_f3
                                                 : cfg->plant.bat.i_max_A;
    c->n_ws = n_threads > 0 ? n_threads : 1;
    c->ws = sim_workspace_array_new(c->n_ws);
    if (c->ws == NULL) {
        veh_demand_free(&c->load);
        return pmo_fail(err, PMO_ERR_NOMEM, "campaign_create: out of memory");
    }
    return PMO_OK;
}

void campaign_destroy(campaign *c)
{
    if (c == NULL) {
        return;
    }
    sim_workspace_array_free(c->ws, c->n_ws);
    c->ws = NULL;
    veh_demand_free(&c->load);
}

void campaign_problem(campaign *c, double *lower, double *upper, nsga2_problem *prob)
{
    for (size_t j = 0; j < c->vars.n_free; ++j) {
        lower[j] = c->vars.lo[c->vars.free_index[j]];
        upper[j] = c->vars.hi[c->vars.free_index[j]];
    }
    *prob = (nsga2_problem){c->vars.n_free, c->n_obj, c->n_con, lower, upper,
                            campaign_eval, c, "pmopt-controller"};
}

void campaign_params(const campaign *c, const double *x, design *d)
{
    double full[DESIGN_N_VEC];
    for (size_t k = 0; k < DESIGN_N_VEC; ++k) {
        full[k] = c->vars.value[k];
    }
    for (size_t j = 0; j < c->vars.n_free; ++j) {
        full[c->vars.free_index[j]] = x[j];
    }
    *d = c->base;
    design_from_vector(d, full);
}

cb_quantity campaign_f1_quantity(const campaign *c)
{
    return c->f1 == CAMPAIGN_F1_H2 ? CB_H2_G : c->f1 == CAMPAIGN_F1_J_FC ? CB_J_FC_KJ : CB_FUEL_KJ;
}

double campaign_bl_f1(const campaign *c, const bl_run_result *r)
{
    return c->f1 == CAMPAIGN_F1_H2     ? r->h2_kg * 1e3
           : c->f1 == CAMPAIGN_F1_J_FC ? r->j_fc_J / PMO_J_PER_KJ
                                       : r->fuel_J / PMO_J_PER_KJ;
}

void campaign_objectives_of(const campaign *c, const sim_result *r, double *f)
{
    switch (c->f1) {
    case CAMPAIGN_F1_FUEL:
        f[0] = r->fuel_J / PMO_J_PER_KJ;
        break;
    case CAMPAIGN_F1_H2:
        f[0] = r->h2_kg * 1e3;
        break;
    case CAMPAIGN_F1_J_FC:
        f[0] = r->j_fc_J / PMO_J_PER_KJ;
        break;
    }
    switch (c->f2) {
    case CAMPAIGN_F2_PENALTY:
        f[1] = r->penalty;
        break;
    case CAMPAIGN_F2_FC_DEGRADATION:
        f[1] = r->fc_degradation_pct;
        break;
    case CAMPAIGN_F2_BAT_WEAR:
        f[1] = r->bat_wear_pct;
        break;
    case CAMPAIGN_F2_I_BAT_RMS:
        f[1] = r->i_bat_rms_A;
        break;
    }
    if (c->n_obj > 2) {
        f[2] = r->i_bat_rms_A;
    }
}

size_t campaign_seed(const campaign *c, const design *d, double *x)
{
    double full[DESIGN_N_VEC];
    design_to_vector(d, full);
    size_t clamped = 0;
    for (size_t j = 0; j < c->vars.n_free; ++j) {
        size_t k = c->vars.free_index[j];
        double v = full[k];
        if (v < c->vars.lo[k] || v > c->vars.hi[k]) {
            v = v < c->vars.lo[k] ? c->vars.lo[k] : c->vars.hi[k];
            ++clamped;
        }
        x[j] = v;
    }
    return clamped;
}

pmo_status campaign_fix_unvisited(campaign *c, const design *seed, bool *fixed_modes,
                                  size_t *n_fixed, pmo_err *err)
{
    design d = *seed;
    if (c->sustaining) {
        d.soc_bat_init = c->cfg->sim.soc_bat_init_frac;
        d.soc_sc_init = c->cfg->sim.soc_sc_init_frac;
    }
    sim_result r;
    pmo_status st = sim_run(&c->setup, &d, PLANT_FIDELITY_FAST, &c->ws[0], NULL, NULL, &r, err);
    if (st != PMO_OK) {
        return st;
    }
    double full[DESIGN_N_VEC];
    design_to_vector(&d, full);
    campaign_vars v = c->vars;
    size_t n = 0;
    for (size_t m = 0; m < PM_N_MODES; ++m) {
        bool unvisited = r.mode_samples[m] == 0;
        if (fixed_modes != NULL) {
            fixed_modes[m] = unvisited;
        }
        if (!unvisited) {
            continue;
        }
        ++n;
        for (size_t k = 0; k < DESIGN_N_VEC; ++k) {
            design_field_desc fd;
            if (design_field(k, &fd) && fd.mode == (pm_mode)(m + 1)) {
                v.fixed[k] = true;
                v.value[k] = full[k];
                v.lo[k] = v.hi[k] = full[k];
            }
        }
    }
    v.n_free = 0;
    for (size_t k = 0; k < DESIGN_N_VEC; ++k) {
        if (!v.fixed[k]) {
            v.free_index[v.n_free++] = k;
        }
    }
    if (v.n_free == 0) {
        return pmo_fail(err, PMO_ERR_PARSE,
                        "%s:%zu: [optimize] fix_unvisited leaves no variable free (expected "
                        "bounds for a visited mode or a boundary)",
                        c->cfg->path, cfg_find_line_in_file(c->cfg->path, "optimize",
                                                            "fix_unvisited"));
    }
    c->vars = v;
    *n_fixed = n;
    return PMO_OK;
}

pmo_status campaign_objectives(const campaign *c, const design *d, plant_fidelity fid,
                               sim_workspace *ws, double *f, pmo_err *err)
{
    sim_result r;
    pmo_status st = sim_run(&c->setup, d, fid, ws, NULL, NULL, &r, err);
    if (st != PMO_OK) {
        for (size_t k = 0; k < c->n_obj; ++k) {
            f[k] = NAN;
        }
        return st;
    }
    campaign_objectives_of(c, &r, f);
    return PMO_OK;
}

int campaign_eval(const double *x, double *f, double *g, size_t thread, void *user)
{
    campaign *c = user;
    design d;
    campaign_params(c, x, &d);
    for (size_t k = 0; k < c->n_con; ++k) {
        g[k] = 0.0;
    }
    double ov = pm_params_order_violation(&d.ctrl);
    if (ov > 0.0) {
        for (size_t k = 0; k < c->n_obj; ++k) {
            f[k] = CAMPAIGN_F_UNSIMULATED;
        }
        g[5] = ov;
        return 0;
    }
    sim_result r;
    pmo_err err;
    if (sim_run(&c->setup, &d, PLANT_FIDELITY_FAST, &c->ws[thread], NULL, NULL, &r, &err) !=
        PMO_OK) {
        return 1; /* failed simulation: NSGA-II marks it infeasible and counts it */
    }
    const plant_params *pl = &c->cfg->plant;
    campaign_objectives_of(c, &r, f);
    g[0] = r.e_unmet_J / PMO_J_PER_KJ - c->cfg->optimize.unmet_tol_kJ;
    g[1] = pl->bat.soc_min_frac - r.soc_bat_min;
    g[2] = r.soc_bat_max - pl->bat.soc_max_frac;
    g[3] = pl->sc.soc_min_frac - r.soc_sc_min;
    g[4] = r.soc_sc_max - pl->sc.soc_max_frac;
    g[6] = r.i_fc_max_A - pl->fc.i_max_A;
    if (c->sustaining) {
        double de_J = c->sustain_each ? fmax(fabs(r.de_bat_J), fabs(r.de_sc_J))
                                      : fabs(r.de_store_J);
        g[7] = de_J / PMO_J_PER_KJ - c->sustain_tol_kJ;
    }
    return 0;
}
