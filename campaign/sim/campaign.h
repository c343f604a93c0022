/*
 * campaign.h -- the optimization campaign (paper section 6.2):
 * NSGA-II (nsga2/) over the controller's LUT rows, boundaries and initial
 * SoCs (controller/pm.h), each individual evaluated by one closed-loop run of
 * the fast fidelity (sim.h) on the configured cycle.
 *
 * Decision variables: the DESIGN_N_VEC fields of design.h's vector (the
 * controller's rows and boundaries, then the initial SoCs); each one is
 * searched within [LO, HI] or fixed to a value ([optimize.bounds] of the
 * config, defaults below).  NSGA-II sees only the searched ones.
 * Objectives (minimised), [objective] of the config:
 *   f1 = the fuel's energy [kJ] (fuel: hydrogen mass x its lower heating
 *        value; default), the hydrogen mass [g] (h2, eq 49) or J_FC [kJ]
 *        (j_fc, eq 50, the fuel cell's electric energy: blind to its
 *        efficiency)
 *   formulation = penalty (the paper's): f2 = alpha |dSoC_bat| + beta
 *        |dSoC_sc| (eq 51-53), the initial SoCs are decision variables
 *   formulation = sustaining: charge sustenance is a constraint (g_sustain_kJ
 *        below), the initial SoCs are plant state ([sim] soc_*_init_frac,
 *        fixed), and f2 is a real conflict with fuel:
 *          fc_degradation  the stack's voltage loss over the cycle [%]
 *                          (plant/aging.h, Pei et al. 2008)
 *          bat_wear        the battery's capacity loss [%] (aging.h, Wang
 *                          et al. 2011)
 *          i_bat_rms       the battery current's RMS [A]
 *   f3 = the battery current's RMS [A] when [optimize] f3 = i_bat_rms
 * Constraints (g <= 0 feasible, Deb's constrained domination):
 *   g_unmet_kJ       unmet load energy - unmet_tol_kJ
 *   g_soc_bat_low_frac, g_soc_bat_high_frac   battery SoC inside its window
 *                    [soc_min_frac, soc_max_frac] (15 %, 95 %) at every sample
 *   g_soc_sc_low_frac, g_soc_sc_high_frac     the same for the supercap
 *   g_order_frac     B_min < B_max, SC_min <= SC_opt_low < SC_opt_high <=
 *                    SC_max (with room for the hysteresis) and I_bat_min <=
 *                    I_bat_max in every row (graded: the sum of the
 *                    violations; the plant is not simulated then)
 *   g_fc_A           fuel-cell source current above its limit
 *   g_sustain_kJ     (sustaining only) |dE_store| - sustain_tol_kJ, the
 *                    stored-energy change of sim.h; the tolerance defaults
 *                    to 0.5 % of the cycle's net demand energy.  With
 *                    [objective] sustain = each: max(|dE_bat|, |dE_sc|) -
 *                    sustain_tol_kJ, every storage on its own (a cycle that
 *                    repeats: no energy moved from one storage to the other)
 * A simulation that fails is an infeasible individual (counted).
 *
 * Default bounds (bus-side currents, A; rates A/s; SoC fractions), wide
 * enough to hold the built-in non-optimal set (controller/pm_meta.c):
 *   i_fcin_A 0 .. 1.25 x the fuel cell's maximum bus current (a request
 *   above it is clamped by the plant), powersplit -0.5 .. 3,
 *   i_bat_max_A 0 .. 30, i_bat_min_A -30 .. 0, ratelimit_fc_Aps 0.05 .. 2,
 *   ratelimit_bat_Aps 1 .. 50, b_min 0.2 .. 0.5, b_max 0.6 .. 0.9,
 *   sc_min 0.25 .. 0.4, sc_max 0.8 .. 0.95, sc_opt_low 0.45 .. 0.6,
 *   sc_opt_high 0.65 .. 0.78, soc_bat_init 0.4 .. 0.8, soc_sc_init 0.5 .. 0.8.
 * Seeds: with [optimize] seed_nonoptimal (default true) the initial
 * population holds the non-optimal set, and any set given to
 * campaign_seed; each is projected onto the bounds (a value outside is
 * clamped) and its fixed variables take the campaign's values.
 * [optimize] fix_unvisited fixes the six row fields of every mode that the
 * first seed never enters on the cycle at that seed's values
 * (campaign_fix_unvisited).
 * Hypervolume reference point (fixed per run, recorded in manifest.ini):
 *   f1: twice the net load energy [kJ] (j_fc), or that energy at 40 % system
 *   efficiency as fuel [kJ] or hydrogen [g]; f2: alpha + beta (penalty),
 *   twice the non-optimal set's value (fc_degradation, bat_wear), the
 *   battery current limit [A] (i_bat_rms); f3: the battery current limit
 *   [A]; each may be set in [optimize] hv_ref_f1..3.
 *
 * Nothing here prints.  A campaign is reproducible: the same config and seed
 * give the same bytes of front.csv for any thread count and after a resume.
 */
#ifndef PMOPT_CAMPAIGN_H
#define PMOPT_CAMPAIGN_H

#include <stdbool.h>
#include <stddef.h>

#include "baselines.h"
#include "charge_balance.h"
#include "config.h"
#include "nsga2.h"
#include "pm.h"
#include "sim.h"

#define CAMPAIGN_N_CON_BASE 7 /* the constraints of every formulation */
#define CAMPAIGN_MAX_CON 8    /* ... and g_sustain_kJ of the sustaining one */
#define CAMPAIGN_MAX_OBJ 3

typedef enum campaign_f1 { CAMPAIGN_F1_FUEL, CAMPAIGN_F1_H2, CAMPAIGN_F1_J_FC } campaign_f1;
typedef enum campaign_f2 {
    CAMPAIGN_F2_PENALTY,
    CAMPAIGN_F2_FC_DEGRADATION,
    CAMPAIGN_F2_BAT_WEAR,
    CAMPAIGN_F2_I_BAT_RMS
} campaign_f2;

/* Resolved decision variables (full vector order of design.h). */
typedef struct campaign_vars {
    double lo[DESIGN_N_VEC], hi[DESIGN_N_VEC];
    bool fixed[DESIGN_N_VEC];
    double value[DESIGN_N_VEC];   /* the fixed value (fixed[k]) */
    size_t n_free;
    size_t free_index[DESIGN_N_VEC]; /* NSGA-II variable j -> field free_index[j] */
} campaign_vars;

/* Resolves [optimize.bounds] against the defaults above.  A key whose LO >=
 * HI, or a fixed value outside [0, 1] for a SoC field, or bounds for an
 * initial SoC in the sustaining formulation (where it is plant state),
 * gives "CONFIG:LINE: [optimize.bounds] KEY ..." with PMO_ERR_PARSE. */
pmo_status campaign_vars_resolve(const pmopt_config *cfg, campaign_vars *vars, pmo_err *err);

/* The evaluation context shared by all threads, and one workspace per thread. */
typedef struct campaign {
    const pmopt_config *cfg;
    campaign_vars vars;
    veh_demand load;
    sim_setup setup;
    design base;              /* fixed settings (ts_s, deadband, hysteresis) and defaults */
    size_t n_obj;
    size_t n_con;             /* CAMPAIGN_N_CON_BASE, + 1 for the sustaining formulation */
    campaign_f1 f1;
    campaign_f2 f2;
    bool sustaining;
    bool sustain_each;        /* the constraint on every storage, not their sum */
    double sustain_tol_kJ;    /* resolved tolerance (sustaining; else the pick's default) */
    double demand_kJ;         /* net demand energy of the cycle at the bus */
    sim_result nonopt;        /* the non-optimal set's run (its initial SoCs: [sim]'s in the
                                 sustaining formulation, else its own), fast, with aging */
    double hv_ref[CAMPAIGN_MAX_OBJ];
    sim_workspace *ws;        /* [n_ws] */
    size_t n_ws;
} campaign;

/* Builds the context: resolves the variables, computes the load of the
 * cycle once, allocates 'n_threads' workspaces.  'cyc' is only read. */
pmo_status campaign_create(campaign *c, const pmopt_config *cfg, const cycle *cyc,
                           size_t n_threads, pmo_err *err);
void campaign_destroy(campaign *c);

/* The NSGA-II problem of the campaign: its free variables' bounds (written
 * into caller arrays of DESIGN_N_VEC), objectives, constraints and callback. */
void campaign_problem(campaign *c, double *lower, double *upper, nsga2_problem *prob);

/* NSGA-II evaluation callback (nsga2_eval_fn) with 'user' = campaign. */
int campaign_eval(const double *x, double *f, double *g, size_t thread, void *user);

/* The full design of an NSGA-II vector x[n_free]. */
void campaign_params(const campaign *c, const double *x, design *d);

/* Column names of the objectives and constraints as front.csv writes them
 * (f1_fuel_kJ / f1_h2_g / f1_j_fc_kJ, f2_penalty / f2_fc_degradation_pct /
 * f2_bat_wear_pct / f2_i_bat_rms_A, f3_i_bat_rms_A; g_...). */
const char *campaign_obj_name(const campaign *c, size_t k);
const char *campaign_con_name(const campaign *c, size_t k);

/* The charge-balance quantity (charge_balance.h) of the campaign's f1:
 * CB_FUEL_KJ, CB_H2_G or CB_J_FC_KJ. */
cb_quantity campaign_f1_quantity(const campaign *c);

/* A baseline run's (baselines.h) value in f1's units: the fuel's energy
 * [kJ], the hydrogen [g] or J_FC [kJ]. */
double campaign_bl_f1(const campaign *c, const bl_run_result *r);

/* The objectives of a finished run as the campaign counts them. */
void campaign_objectives_of(const campaign *c, const sim_result *r, double *f);

/* The NSGA-II vector x[n_free] of design 'd': its free variables, each
 * clamped into its bounds; returns how many were clamped. */
size_t campaign_seed(const campaign *c, const design *d, double *x);

/* Fixes the row fields of every mode that 'seed' never enters on the cycle
 * at its values (before campaign_problem).  'fixed_modes' (may be NULL)
 * gets one flag per mode; returns the number of modes fixed.  Errors: the
 * seed's run fails, or nothing would remain free (PMO_ERR_PARSE). */
pmo_status campaign_fix_unvisited(campaign *c, const design *seed, bool *fixed_modes,
                                  size_t *n_fixed, pmo_err *err);

/* The objectives of an already-built parameter set in the given fidelity
 * (used for the dynamic re-simulation of front rows).  'ws' is the caller's. */
pmo_status campaign_objectives(const campaign *c, const design *d, plant_fidelity fid,
                               sim_workspace *ws, double *f, pmo_err *err);

#endif /* PMOPT_CAMPAIGN_H */
