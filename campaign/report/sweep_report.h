/*
 * sweep_report.h -- what a sizing sweep (sweep.h) writes besides its
 * campaigns, and the results it writes them from: one size's campaign,
 * pick, simulations, charge balance and benchmarks (sweep_size), and the
 * sweep's (sweep_result).  sweep_files.c writes DIR/sweep.csv,
 * sweep_nonopt.csv, sweep_charge_balance.csv and the plots of figs 21, 23
 * and 25; sweep_report.c writes DIR/report.md.  The columns and the report
 * are described in sweep.h.  Nothing here prints.
 */
#ifndef PMOPT_SWEEP_REPORT_H
#define PMOPT_SWEEP_REPORT_H

#include <stdbool.h>
#include <stddef.h>

#include "baselines.h"
#include "charge_balance.h"
#include "config.h"
#include "overrides.h"
#include "pick.h"
#include "pmo_status.h"
#include "study_util.h"

#define SWEEP_MAX_LIST 16
#define SWEEP_MAX_SIZES (SWEEP_MAX_LIST * SWEEP_MAX_LIST)
#define SWEEP_PATH_LEN 1200

/* "nearly constant" battery SoC (paper fig 23, doubled supercap): a range of
 * SoC_b below this over the cycle, chosen before any run */
#define SWEEP_BAT_FLAT_RANGE 0.05
/* a self-discharge below this over the cycle is reported as negligible (the
 * supercap's R_2 taken out: 1e9 Ohm leaves microjoules) */
#define SWEEP_SD_NEGLIGIBLE_KJ 0.1
#define SWEEP_SCRIPT_LEN 262144 /* fig 23: up to SWEEP_MAX_SIZES x 2 traces x 3 panels */

typedef struct sweep_size {
    size_t sc, fc;          /* sc_parallel; n_fc in effect */
    bool fc_given;
    char name[48];          /* sc_K or sc_K_fc_N */
    char label[48];         /* for plots */
    char overrides[OVERRIDES_LEN];
    char dir[SWEEP_PATH_LEN];
    bool picked;            /* the pick and its simulation succeeded */
    size_t pick_row;
    char pick_by[PMOPT_PICK_TEXT_LEN]; /* the rule as applied (default tolerance filled in) */
    char pick_msg[PMO_ERR_MSG_LEN];    /* why there is no pick */
    size_t front_size;
    study_run opt, nonopt;
    bool cb_ok;             /* the non-optimal set's charge balance succeeded */
    char cb_msg[PMO_ERR_MSG_LEN];      /* why not */
    charge_balance cb;      /* the non-optimal set's at this size (fast) */
    double e_opt[STUDY_E_N];    /* the picked set's account (NaN without a pick) */
    double e_nonopt[STUDY_E_N]; /* the non-optimal set's */
    double hv, wall_s;
    size_t evaluations;
    /* the benchmarks of the size's campaign (sweep_request.benchmarks) */
    bool have_dp, have_ecms;
    double dp_fuel_kJ;          /* the DP's own model */
    bl_run_result dp_fast, ecms; /* replayed / run on the fast plant */
    double ecms_s;
    bool ecms_converged;        /* ECMS reached charge sustenance */
    /* the DP from the picked set's own initial SoCs (the search chose them) */
    bool have_dp_pick;
    double dp_pick_fuel_kJ;     /* its own model */
    bl_run_result dp_pick;      /* replayed on the fast plant */
    char dp_pick_msg[PMO_ERR_MSG_LEN]; /* why there is none */
} sweep_size;

/* A benchmark run's fuel at zero stored-energy change with size z's
 * non-optimal slope (NaN without the fit). */
double sweep_bl_fuel_sustain_kJ(const sweep_size *z, const bl_run_result *r);

/* The same for size z's ECMS run; NaN also when it did not run or its
 * factor did not reach charge sustenance (a J1711 line does not carry a run
 * that far from its points). */
double sweep_ecms_fuel_sustain_kJ(const sweep_size *z);

/* Percentage of 'fuel_kJ' above size z's DP optimum at dE_store = 0 from
 * [sim]'s initial SoCs, or with 'from_pick' from the picked set's (NaN when
 * either is missing). */
double sweep_above_dp_pct(const sweep_size *z, double fuel_kJ, bool from_pick);

/* The sweep's results and what the report says of how they were made. */
typedef struct sweep_result {
    const char *config_path, *out_dir, *cycle_path;
    pmopt_pick_expr pick;
    const pmopt_config *base;
    sweep_size *sizes;
    size_t n_sizes;
    bool fc_given;
    char f1[64];                       /* the front's f1 column, e.g. f1_j_fc_kJ */
    char seed[32], pop[32], gens[32], threads[32];
    double unmet_tol_kJ;               /* a size "meets the load" within this ([optimize]) */
    bool plots;
} sweep_result;

/* Writes DIR/sweep.csv (one row per size: the picked set's account, the
 * non-optimal set's, the fit, the campaign's figures, the benchmarks; nan
 * where a size has no pick or no benchmark) atomically.  PMO_ERR_IO when it
 * cannot be written. */
pmo_status sweep_csv_write(const sweep_result *sc, pmo_err *err);

/* Writes DIR/sweep_nonopt.csv (the built-in non-optimal set at every size,
 * the fig 25 baseline, with its detail) and DIR/sweep_charge_balance.csv
 * (the points of every size's charge balance) atomically.  PMO_ERR_IO when
 * one cannot be written. */
pmo_status sweep_nonopt_csv_write(const sweep_result *sc, pmo_err *err);

/* Writes and runs DIR/convergence.gp (fig 21), soc_fc.gp (fig 23) and
 * energy.gp (fig 25) over the files above and the sizes' traces; sets
 * sc->plots when all three plots were made ('note' says why not). */
void sweep_plots(sweep_result *sc, pmo_err *note);

/* Writes DIR/report.md atomically.  PMO_ERR_IO when it cannot be written. */
pmo_status sweep_report(const sweep_result *sc, pmo_err *err);

#endif /* PMOPT_SWEEP_REPORT_H */
