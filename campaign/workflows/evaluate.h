/*
 * evaluate.h -- controllers judged per drive cycle ('pmopt evaluate'): each
 * given controller (a parameter file, e.g. the set tuned on the NEDC alone,
 * or a multi-set file of multiset.h) and the dynamic-programming optimum of
 * the same plant (baselines/dp.h) on every cycle, all from the config's
 * [sim] initial SoCs, on the fast plant.
 *
 * Per cycle and controller: fuel and hydrogen, the stored-energy change
 * (and its battery and supercap parts), the charge-corrected fuel at
 * dE_store = 0 from the controller's own charge balance on that cycle (SAE
 * J1711 style, charge_balance.h: 12 runs from other initial SoCs, the slope
 * of fuel on dE_store), the violations of the campaign's constraints
 * (unmet load beyond [optimize] unmet_tol_kJ, either SoC outside its
 * window, the fuel-cell current beyond its limit), the mode switches and,
 * for a multi-set controller, the set switches and the time each set ran.
 * The gap says how far the controller is from the best the plant can do
 * with the same end state: the run's fuel over the fuel of the DP solved
 * for the run's own stored-energy change, minus 1 (like with like, no
 * extrapolation; a run that leaves load unmet has no DP to compare with).
 * Where the charge-sustaining DP is feasible, the charge-corrected fuel
 * over its fuel is given too (gap_sustain_frac): the J1711 reading, an
 * extrapolation by the controller's own slope that drifts from the truth
 * as |dE_store| grows against the fuel (a run that charges the storages by
 * a quarter of its fuel is credited at its own average price, not the
 * plant's marginal one).  The comparison with the first controller is the
 * ratio of (1 + gap).
 *
 * The DP: the fuel (hydrogen) objective, final stored energy >= initial
 * + the target (0: charge-sustaining; each run's own dE_store for its
 * gap), its policy replayed on the fast plant (the figures used; the
 * charge-sustaining replay's small dE_store is corrected with the first
 * controller's slope on that cycle).  Its stages must divide the cycle: a cycle that is not a
 * whole number of stages long is extended for the DP alone by standstill
 * at its last speed (at most one stage less a sample; dp_pad_s says how
 * much).  A cycle the DP finds infeasible keeps its row with the DP's
 * fields NaN and the reason in dp_note.
 *
 * A cycle is "train" when its file's FNV-1a 64 equals a training cycle's
 * of a multi-set file among the controllers ([training]), else "held-out".
 *
 * Output directory (each file atomic):
 *   evaluate.csv   one row per cycle and controller (every field above) and
 *                  one per cycle for the DP
 *   summary.md     the per-cycle table and the summaries per role
 *   gap.csv, gap.{gp,png,svg}   the per-cycle gap of every controller
 * Errors: bad input (PMO_ERR_PARSE / PMO_ERR_ARG, nothing written): the
 * config, a parameter or multi-set file, a cycle, no cycle, no controller,
 * a sample time other than the config's, DP options.  Nothing here prints.
 */
#ifndef PMOPT_EVALUATE_H
#define PMOPT_EVALUATE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "pm_multi.h"
#include "pmo_status.h"

#define EVAL_MAX_CONTROLLERS 6
#define EVAL_MAX_CYCLES 64
#define EVAL_LABEL_LEN 48
#define EVAL_NOTE_LEN (PMO_ERR_MSG_LEN + 16)

typedef struct evaluate_request {
    const char *config_path;
    const char *const *params;   /* parameter or multi-set files, n_params of them */
    size_t n_params;
    const char *const *cycles;   /* CSV files */
    size_t n_cycles;
    const char *out_dir;
    bool dp;                     /* the DP per cycle */
    size_t dp_grid_bat, dp_grid_sc; /* 0: dp_options_default's */
    double dp_stage_s;           /* 0: dp_options_default's */
    size_t threads;              /* DP threads, 0: all */
    const char *const *sets;     /* --set overrides of the config */
    size_t n_sets;
    bool mat;                    /* also evaluate.mat and gap.mat (mat_io.h) */
} evaluate_request;

/* One controller on one cycle (fast plant). */
typedef struct eval_run {
    bool ok;
    char note[EVAL_NOTE_LEN];    /* why not ok */
    double fuel_kJ, h2_g, de_store_kJ, de_bat_kJ, de_sc_kJ;
    double fuel_sustain_kJ;      /* at dE_store = 0 (J1711, the run's own slope) */
    double h2_sustain_g;
    double fuel_sustain_each_kJ; /* at every storage's change 0 (NaN: no such fit) */
    double cb_slope, cb_r2;      /* the fuel fit */
    double unmet_kJ, soc_bat_min, soc_bat_max, soc_sc_min, soc_sc_max, i_fc_max_A;
    size_t violations;           /* constraints violated (of 6) */
    size_t mode_switches;
    size_t set_switches;         /* multi-set only */
    double set_share[PM_MULTI_MAX_SETS]; /* time share of each set (multi-set only) */
    double gap_frac;             /* fuel / dp_equal_fuel_kJ - 1 (NaN: no DP to compare with) */
    char gap_basis;              /* 'e' equal-dE, '-' none */
    double dp_equal_fuel_kJ;     /* the DP at this run's dE_store */
    double gap_sustain_frac;     /* fuel_sustain_kJ / dp_fuel_sustain_kJ - 1 (NaN: no
                                    charge-sustaining DP) */
} eval_run;

typedef struct eval_cycle {
    char name[EVAL_LABEL_LEN];
    uint64_t hash;
    bool training;
    double duration_s, distance_km, demand_kJ;
    bool dp_ok;
    char dp_note[EVAL_NOTE_LEN];
    double dp_fuel_kJ, dp_de_store_kJ, dp_fuel_sustain_kJ, dp_model_fuel_kJ;
    double dp_pad_s, dp_wall_s;
    eval_run run[EVAL_MAX_CONTROLLERS];
} eval_cycle;

/* Means over one role's cycles with a DP (and of the comparison with the
 * first controller over the cycles where both ran). */
typedef struct eval_summary {
    size_t cycles;               /* with a DP result and this controller ok */
    double gap_mean_frac, gap_max_frac;
    double vs_first_mean_frac;   /* mean of (1 + gap) / (1 + first's gap) - 1 */
    size_t worse_than_first;     /* cycles where that ratio is above 1 */
    size_t compared;             /* cycles compared with the first */
    double vs_first_sustain_mean_frac; /* the same on the J1711-corrected fuels, over the
                                    cycles with a charge-sustaining DP */
    size_t compared_sustain;
    size_t violations;           /* summed */
    size_t set_switches;
} eval_summary;

typedef struct evaluate_result {
    size_t n_controllers;
    char label[EVAL_MAX_CONTROLLERS][EVAL_LABEL_LEN];
    bool multi[EVAL_MAX_CONTROLLERS];
    size_t n_cycles;
    eval_cycle *cycles;          /* owned: evaluate_result_free */
    eval_summary summary[2][EVAL_MAX_CONTROLLERS]; /* [0] train, [1] held-out */
    size_t failures;             /* controller runs that failed */
    char grid[32];               /* the DP grid used, "161x193" */
    double stage_s;
    double wall_s;
    bool plot_made;
    char plot_note[PMO_ERR_MSG_LEN];
} evaluate_result;

void evaluate_request_defaults(evaluate_request *rq);

/* Runs the evaluation into '*out' (free with evaluate_result_free, also
 * after an error). */
pmo_status campaign_evaluate(const evaluate_request *rq, evaluate_result *out, pmo_err *err);
void evaluate_result_free(evaluate_result *r);

#endif /* PMOPT_EVALUATE_H */
