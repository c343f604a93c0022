/*
 * manifest.h -- RUN/manifest.ini, what a campaign ran and how it ended: the
 * one reader and the one writer of the format (pick, study, sweep and the
 * resume of a run all read it here).
 *
 *   ; pmopt optimize run manifest
 *   [run]
 *   config        the configuration's name ([config] name or its base name)
 *   config_file   the byte copy in RUN ("config.ini")
 *   config_hash   FNV-1a 64 of the configuration file, 16 hex digits
 *   pmopt_version
 *   seed, pop, generations        the budget (generations: the target)
 *   generation                    generations done
 *   threads, evaluations, failures (failed search evaluations)
 *   dyn_runs, dyn_failures        dynamic re-simulations of front rows
 *   wall_s                        wall time of the search and the front [s]
 *   status        running | complete | interrupted
 *   f1            the f1 column of front.csv (f1_j_fc_kJ, f1_h2_g, ...)
 *   n_obj, n_free_vars
 *   overrides     how the in-memory config differed from the file
 *                 ("sc_parallel=2", ...; "none")
 *   cycle         the --cycle path, or "config"
 *   cycle_file    the cycle file the run read, an absolute path ("nedc": built in)
 *   cycle_hash    FNV-1a 64 of the cycle's breakpoints (times and speeds as
 *                 binary64, after the idle lead): a resume must run the same
 *   hv_ref        the hypervolume reference point, one value per objective
 *   set_1 .. set_16  the --set overrides, in order ("SECTION.KEY=VALUE")
 *   formulation, f2, sustain   [objective] of the run (penalty | sustaining;
 *                     f2's name; total | each)
 *   sustain_tol_kJ    the charge-sustaining tolerance (the constraint of the
 *                     sustaining formulation; pick --by sustaining's default)
 *   demand_kJ         the cycle's net demand energy at the bus
 *   sustain_quantity  what the charge balance regressed (fuel_kJ, h2_g, j_fc_kJ:
 *                     f1's quantity), on the non-optimal set (charge_balance.h)
 *   sustain_slope, sustain_intercept, sustain_r2, sustain_points
 *   sustain_slope_bat, sustain_slope_sc, sustain_intercept_each, sustain_r2_each
 *                     the fit on both storages' parts (its intercept: the
 *                     non-optimal set with every storage balanced)
 *   nonopt_f1, nonopt_de_store_kJ, nonopt_f1_sustain   the non-optimal set's run
 *   bench_dp_f1, bench_dp_fast_f1, bench_ecms_f1, bench_ecms_s   the benchmarks
 *                     (optimize --benchmarks): the DP optimum on its model and
 *                     its policy on the fast plant, ECMS and its factor, f1's units
 *   seed_nonoptimal, seeds   the initial population's seeds (flag; count in
 *                     RUN/seeds.csv)
 *   fix_unvisited, fixed_modes   modes fixed at the seed's rows (numbers, 1-based)
 *   [settings]    the controller's fixed settings ts_s, i_deadband_A,
 *                 i_hyst_A, soc_hyst
 *
 * Reading: [run] with 'config' is required, every other key is optional
 * (absent: the field's 'has_' flag is false, the settings keep the
 * non-optimal set's values), and a key that is present must hold a value of
 * its type and range (a seed that is not an integer is an error, never 0).
 * Keys of [run] and sections that this version does not know are skipped,
 * so that a newer pmopt may record more.  [settings] is checked strictly
 * and against the controller's ranges.  Errors: "PATH:LINE: what (expected
 * ...)" with PMO_ERR_PARSE (line 0: the file as a whole, e.g. cannot be
 * opened).
 *
 * Nothing here prints; reentrant.
 */
#ifndef PMOPT_MANIFEST_H
#define PMOPT_MANIFEST_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "pm.h"
#include "pmo_status.h"

#define RUN_MANIFEST_TEXT_LEN 256
/* Longest text values a manifest holds, so that every "key = value" line
 * stays within the INI reader's line length (197 characters): names and
 * overrides, and the --cycle path (optimize refuses a longer one). */
#define RUN_MANIFEST_NAME_MAX 127
#define RUN_MANIFEST_CYCLE_MAX 180
#define RUN_MANIFEST_PATH_LEN 1024
#define RUN_MANIFEST_MAX_OBJ 3
#define RUN_MANIFEST_MAX_SETS 16
#define RUN_MANIFEST_SET_LEN 160

typedef struct run_manifest {
    char config[RUN_MANIFEST_TEXT_LEN];
    char config_file[RUN_MANIFEST_TEXT_LEN];
    bool has_config_hash;
    uint64_t config_hash;
    char pmopt_version[RUN_MANIFEST_TEXT_LEN];
    bool has_seed, has_pop, has_generations, has_generation, has_threads;
    bool has_evaluations, has_failures, has_dyn, has_wall_s, has_n_obj, has_n_free_vars;
    size_t seed, pop, generations, generation, threads, evaluations, failures;
    size_t dyn_runs, dyn_failures, n_obj, n_free_vars;
    double wall_s;
    char status[RUN_MANIFEST_TEXT_LEN];    /* "" when absent */
    char f1[RUN_MANIFEST_TEXT_LEN];        /* "" when absent */
    char overrides[RUN_MANIFEST_TEXT_LEN]; /* "" when absent; "none" when written */
    char cycle[RUN_MANIFEST_PATH_LEN];     /* "" when absent; "config" when written */
    char cycle_file[RUN_MANIFEST_PATH_LEN]; /* "" when absent */
    bool has_cycle_hash;
    uint64_t cycle_hash;
    size_t n_hv_ref;
    double hv_ref[RUN_MANIFEST_MAX_OBJ];
    size_t n_sets;
    char sets[RUN_MANIFEST_MAX_SETS][RUN_MANIFEST_SET_LEN];
    char formulation[RUN_MANIFEST_TEXT_LEN]; /* "" when absent */
    char f2[RUN_MANIFEST_TEXT_LEN];
    char sustain[RUN_MANIFEST_TEXT_LEN];     /* "total" or "each"; "" when absent */
    bool has_sustain_tol, has_charge_balance, has_seeds;
    double sustain_tol_kJ, demand_kJ;
    char sustain_quantity[RUN_MANIFEST_TEXT_LEN];
    double sustain_slope, sustain_intercept, sustain_r2;
    size_t sustain_points;
    bool has_charge_balance_each;
    double sustain_slope_bat, sustain_slope_sc, sustain_intercept_each, sustain_r2_each;
    double nonopt_f1, nonopt_de_store_kJ, nonopt_f1_sustain;
    bool has_bench;
    double bench_dp_f1, bench_dp_fast_f1, bench_ecms_f1, bench_ecms_s; /* NaN: not run */
    bool seed_nonoptimal, fix_unvisited;
    size_t seeds;
    char fixed_modes[RUN_MANIFEST_TEXT_LEN]; /* "1, 2, 3" or "none" */
    pm_params settings;                    /* ts_s, i_deadband_A, i_hyst_A, soc_hyst */
} run_manifest;

/* An empty manifest: nothing present, the settings of the non-optimal set. */
void run_manifest_init(run_manifest *m);

/* Writes '*m' to 'path' atomically (every field, in the order above).
 * PMO_ERR_IO when the file cannot be written. */
pmo_status run_manifest_write(const char *path, const run_manifest *m, pmo_err *err);

/* Reads 'path' into '*m' (see the top for the rules); '*m' is written only
 * on success. */
pmo_status run_manifest_read(const char *path, run_manifest *m, pmo_err *err);

/* Parses a manifest from memory; 'name' stands for the file in messages. */
pmo_status run_manifest_parse(const char *text, size_t len, const char *name, run_manifest *m,
                              pmo_err *err);

#endif /* PMOPT_MANIFEST_H */
