/*
 * sweep.h -- the component-sizing study of the paper's section 7 (figs 21,
 * 23 and 25).  For every size (each sc_parallel K, and each n_fc N when a
 * fuel-cell list is given) one campaign (optimize.h) runs into
 * DIR/sc_K[_fc_N]/ with the same seed and budget, one after another, each
 * with the full thread count (nothing nested or oversubscribed).  The
 * config's --set overrides (config.h, recorded in every size's manifest)
 * apply to every size before its sizing.  The pick rule chooses one point
 * of each front (pick.h; the command's default is 'sustaining', the
 * least-fuel row whose |dE_store| is within the run's sustain_tol_kJ); that
 * set and the built-in non-optimal set (design.h, with its own initial
 * SoCs) are simulated at that size with the fast fidelity, and the
 * non-optimal set's charge balance (charge_balance.h, SAE J1711 style) is
 * run at every size: its fuel slope converts both sets' fuel to zero
 * stored-energy change.
 *
 * Outputs (every file written to a temporary name and renamed; the energy
 * account's columns, "ACCOUNT" below, are study_util.h's STUDY_ENERGY_LIST:
 * fuel_kJ, h2_g, j_fc_kJ, de_store_kJ, e_total_kJ (J_FC - dE_store),
 * fuel_sustain_kJ, e_terminal_kJ (fig 25's measure), e_load_kJ, unmet_kJ,
 * e_loss_dcdc_kJ, e_loss_bat_kJ, e_loss_sc_kJ, e_loss_resistive_kJ,
 * e_loss_selfdischarge_kJ):
 *   DIR/sweep.csv          one row per size: sc_parallel, n_fc, row (the
 *                          picked front row), the picked set's ACCOUNT,
 *                          dsoc_bat, dsoc_sc (final - initial), soc_sc_std
 *                          (population std-dev of SoC_sc over every sample),
 *                          soc_bat_range (max - min SoC_b); the non-optimal
 *                          set's ACCOUNT and the same four, each prefixed
 *                          nonopt_; nonopt_intercept_fuel_kJ (the J1711
 *                          intercept: its charge-sustaining fuel),
 *                          sustain_slope (kJ of fuel per kJ of dE_store),
 *                          sustain_r2, front_size, hv_final (the run's last
 *                          hypervolume), evaluations, wall_s (campaign +
 *                          pick + the simulations of that size).  The
 *                          picked set's columns are nan where a size has no
 *                          pick (no feasible set, or the rule selects none);
 *                          the fit's where its charge balance failed
 *                          Then the benchmarks (--benchmarks; nan
 *                          without): dp_fuel_kJ (the DP optimum on its own
 *                          model, charge-sustaining from [sim]'s SoCs),
 *                          dp_fast_fuel_kJ, dp_fast_de_store_kJ (its policy
 *                          replayed on the fast plant), dp_fuel_sustain_kJ
 *                          (that replay at dE_store = 0 with the size's
 *                          slope), ecms_fuel_kJ, ecms_de_store_kJ,
 *                          ecms_fuel_sustain_kJ, ecms_s (the equivalence
 *                          factor), pick_above_dp_pct and
 *                          nonopt_above_dp_pct (fuel at dE_store = 0 of
 *                          the picked set, the J1711 intercept of the
 *                          non-optimal set, above dp_fuel_sustain_kJ)
 *   DIR/sweep_nonopt.csv   the non-optimal set per size: sc_parallel, n_fc,
 *                          ACCOUNT, e_loss_sc_series_kJ, e_loss_sc_leak_kJ,
 *                          dsoc_bat, dsoc_sc, soc_sc_std, soc_bat_range,
 *                          soc_sc_min, intercept_fuel_kJ, slope, r2, points
 *   DIR/sweep_charge_balance.csv  the fits' points: sc_parallel, n_fc,
 *                          soc_bat_init, soc_sc_init, de_store_kJ, fuel_kJ,
 *                          h2_g, j_fc_kJ
 *   DIR/trace_<size>.csv, DIR/trace_nonopt_<size>.csv  the picked (sizes
 *                          with a pick) and the non-optimal set's closed
 *                          loop at 10 Hz
 *   DIR/<size>/            the campaign (manifest, front, convergence,
 *                          report) and picked.ini, the chosen parameter set
 *   DIR/convergence.{gp,png,svg}  best f1, best f2, hypervolume per
 *                          generation for every size (fig 21)
 *   DIR/soc_fc.{gp,png,svg}       SoC_b, SoC_sc and P_FC over the cycle for
 *                          every size on shared axes, picked and non-optimal
 *                          (fig 23)
 *   DIR/energy.{gp,png,svg}       per size, non-optimal vs picked: E_total
 *                          beside the paper's terminal measure, and the fuel
 *                          at zero stored-energy change, with the DP
 *                          optimum and ECMS beside it after --benchmarks
 *                          (fig 25)
 *   DIR/report.md          what was run, the tables, the plots, the paper's
 *                          findings as the model gives them, with the reason
 *                          where they differ
 *
 * Errors: PMO_ERR_PARSE / PMO_ERR_ARG for bad input, found before anything
 * is written (a size that does not validate, a DIR that holds a sweep, a bad
 * cycle, a --set of supercap.sc_parallel, or of fuelcell.n_fc with an n_fc
 * list: "--set: ARG: ..."); other codes for failures while running.  A
 * size without a feasible set, or whose front has no row the rule selects,
 * is not an error: its row is nan and the report says why.
 * Nothing is printed: progress goes to the hooks.
 */
#ifndef PMOPT_SWEEP_H
#define PMOPT_SWEEP_H

#include <stdbool.h>
#include <stddef.h>

#include "config.h"
#include "optimize.h"
#include "pick.h"
#include "pmo_status.h"
#include "sweep_report.h"

typedef struct sweep_request {
    const char *config_path;       /* the configuration file */
    const pmopt_config *config;    /* loaded from it (with its --set overrides) */
    const char *out_dir;           /* DIR, new */
    const char *cycle_path;        /* --cycle, or NULL */
    size_t sc[SWEEP_MAX_LIST];     /* sc_parallel values, distinct, ascending */
    size_t n_sc;
    size_t fc[SWEEP_MAX_LIST];     /* n_fc values (fc_given) */
    size_t n_fc;
    bool fc_given;
    pmopt_pick_expr pick;          /* the rule that chooses one set per size */
    /* the campaigns' budget overrides, as optimize_request's */
    bool has_pop, has_generations, has_seed, has_threads;
    size_t pop, generations, seed, threads;
    bool benchmarks;               /* the DP optimum and ECMS at every size (optimize.h) */
} sweep_request;

typedef struct sweep_hooks {
    optimize_hooks campaign;   /* passed to every size's campaign */
    /* before a size's campaign: its name, overrides and directory */
    void (*on_size)(const char *name, const char *overrides, const char *dir, void *user);
    /* after a size's campaign (complete or stopped) */
    void (*on_campaign)(const optimize_request *rq, const optimize_summary *sum, void *user);
    void *user;
} sweep_hooks;

typedef struct sweep_summary {
    bool complete;        /* every size ran (false: a campaign was stopped) */
    char stopped_size[48];/* the size whose campaign was stopped */
    size_t n_sizes, picked;
    bool plots_made;
} sweep_summary;

/* Runs the sweep of 'rq'. */
pmo_status campaign_sweep(const sweep_request *rq, const sweep_hooks *hooks,
                          sweep_summary *sum, pmo_err *err);

/* Parses "K1,K2,...": decimal integers 1..OVERRIDES_MAX_UNITS, distinct, at most
 * SWEEP_MAX_LIST; sorted ascending into 'out'.  PMO_ERR_ARG "OPTION '...':
 * ..." otherwise. */
pmo_status sweep_parse_list(const char *option, const char *text, size_t *out, size_t *n,
                            pmo_err *err);

#endif /* PMOPT_SWEEP_H */
