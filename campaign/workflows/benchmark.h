/*
 * benchmark.h -- the reference optimisers of baselines/ as runs of the
 * workflow ('pmopt dp', 'pmopt ecms'): a configuration's plant and cycle
 * loaded into a bl_problem (baselines.h), the optimiser solved, its policy
 * replayed in closed loop on the fast and the dynamic plant (10 Hz traces),
 * and the results written to an output directory.
 *
 * Common inputs (benchmark_inputs): the objective (default: the config's
 * [objective] f1), the initial SoCs (default: the config's [sim]
 * soc_bat_init_frac, soc_sc_init_frac), the stored-energy change to end with
 * (default 0: charge-sustaining), a cycle that replaces the configured one,
 * and --set overrides of the config (config.h), which the reports list as
 * set=SECTION.KEY=VALUE lines after config_hash.
 *
 * DP (campaign_dp, baselines/dp.h): the optimum on the requested grid, its
 * policy replayed on both plants, and a grid convergence study (two coarser
 * grids, dp_options_coarser, then the requested one).  DIR gets:
 *   dp.txt           the report's key=value lines (outcome->report)
 *   policy.csv       per stage: stage, t_s, p_load_mean_W, the model
 *                    trajectory's soc_bat, soc_sc, its controls i_fc_A, i_bat_A
 *                    (bus side), cost_to_go_kJ, level_set_kJ, feasible_points
 *   cost_to_go.csv   stage 0 on the grid: soc_bat, soc_sc, cost_to_go_kJ,
 *                    level_set_kJ (<= 0: feasible), the policy's i_fc_A, i_bat_A
 *   convergence.csv  grid, n_soc_bat, n_soc_sc, objective_kJ, h2_g, fuel_kJ,
 *                    j_fc_kJ, de_store_kJ, cost_to_go0_kJ, wall_s, memory_MB
 *   trace.csv        the replays at 10 Hz (below), with the model's SoCs
 *   dp.{gp,png,svg}  SoC_b, SoC_sc and P_FC of the replays and the model
 *
 * ECMS (campaign_ecms, baselines/ecms.h): the equivalence factor shot until
 * the fast plant's run ends at the stored-energy target, then the same
 * controller on the dynamic plant.  DIR gets ecms.txt (outcome->report),
 * trace.csv and ecms.{gp,png,svg}.
 *
 * trace.csv: t_s, v_mps, i_board_A, then the fast run's i_fc_A, i_bat_A,
 * i_sc_A (bus-side requests), soc_bat, soc_sc, p_fc_W, p_unmet_W, the
 * dynamic run's dyn_soc_bat, dyn_soc_sc, dyn_p_fc_W and, for the DP,
 * model_soc_bat, model_soc_sc (the stage start's values).
 *
 * Every file is written to a temporary name and renamed (pmo_io.h), and only
 * once everything has been computed: a run that fails writes nothing.  A
 * missing gnuplot is not an error (outcome->plot_note says what was
 * skipped).
 *
 * Errors: PMO_ERR_PARSE / PMO_ERR_ARG for bad input, nothing written: the
 * config, the cycle, an override ("FILE:LINE: ..." or "--set: ..."), an
 * initial SoC outside the configured window ("--soc-bat-init: ..."), a DP
 * stage that does not divide the cycle ("--stage-s: ..."), a grid whose
 * memory exceeds the cap ("--grid-bat N --grid-sc M: ..."), an ECMS decision
 * period that is not a multiple of the sample time ("--decision-s: ..."), an
 * output path that cannot be created.  Any other code for a failure while
 * running: PMO_ERR_INFEASIBLE for a DP problem no policy can meet (the
 * message, "infeasible: ...", gives the first infeasible time) or an ECMS
 * factor that does not reach the target within the tolerance, PMO_ERR_NOMEM,
 * PMO_ERR_IO for a write that failed, the plant's own status for a replay.
 * Nothing here prints.  Not reentrant for the same outcome; the DP uses
 * request->opt.threads OpenMP threads (0: all), with results that do not
 * depend on it.
 */
#ifndef PMOPT_BENCHMARK_H
#define PMOPT_BENCHMARK_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "baselines.h"
#include "config.h"
#include "dp.h"
#include "ecms.h"
#include "pmo_status.h"

/* What both optimisers take. */
typedef struct benchmark_inputs {
    const char *config_path;   /* required */
    const char *cycle_path;    /* NULL: the config's cycle */
    const char *out_dir;       /* required */
    const char *objective;     /* "fuel", "h2" or "j_fc"; NULL: the config's [objective] f1 */
    double soc_bat_init;       /* NaN: the config's [sim] soc_bat_init_frac */
    double soc_sc_init;        /* NaN: the config's [sim] soc_sc_init_frac */
    double de_store_kJ;        /* stored-energy change to end with (0: charge-sustaining) */
    const char *const *sets;   /* --set overrides of the config (config.h), n_sets of them */
    size_t n_sets;
    bool mat;                  /* also a MAT file beside every CSV (mat_io.h) */
} benchmark_inputs;

/* The defaults above: NULL paths, NaN initial SoCs, 0 kJ, no overrides. */
void benchmark_inputs_init(benchmark_inputs *in);

/* The text of a report (dp.txt, ecms.txt), as written. */
#define BENCHMARK_REPORT_LEN 8192

/* The provenance and problem of a run, as loaded. */
typedef struct benchmark_problem {
    char config_name[PMOPT_CONFIG_NAME_LEN];
    uint64_t config_hash;      /* FNV-1a 64 of the config file */
    char cycle_name[CYCLE_NAME_LEN];
    size_t n_sets;             /* the --set overrides applied, as given (reported as set=...) */
    char sets[PMOPT_MAX_SETS][PMOPT_SET_LEN];
    bl_objective objective;
    double soc_bat_init, soc_sc_init;
    double de_store_target_J;
} benchmark_problem;

typedef struct benchmark_dp_request {
    benchmark_inputs in;
    dp_options opt;            /* dp_options_default, then the caller's */
} benchmark_dp_request;

/* Grids of the convergence study: two coarser ones, then the requested one. */
#define BENCHMARK_DP_LEVELS 3

/* One grid of the convergence study. */
typedef struct benchmark_dp_level {
    size_t n_soc_bat, n_soc_sc;
    double cost_J, h2_kg, fuel_J, j_fc_J, de_store_J, cost_to_go0_J, wall_s;
    size_t memory_B;
} benchmark_dp_level;

typedef struct benchmark_dp_outcome {
    benchmark_problem prob;
    size_t n_soc_bat, n_soc_sc, n_stages;
    double stage_s;
    double cost_J, h2_kg, fuel_J, j_fc_J, de_store_J, e_total_J; /* the optimum on the DP's model */
    double cost_to_go0_J, soc_violation_max;
    double dp_wall_s;          /* dp_solve's */
    size_t memory_B;
    bl_run_result fast, dyn;   /* the policy replayed on the fast and the dynamic plant */
    benchmark_dp_level levels[BENCHMARK_DP_LEVELS]; /* coarse to fine */
    double wall_s;             /* the whole call */
    int threads;               /* OpenMP threads the DP used */
    char report[BENCHMARK_REPORT_LEN]; /* DIR/dp.txt */
    bool plot_made;
    char plot_note[PMO_ERR_MSG_LEN];   /* why not, when !plot_made */
} benchmark_dp_outcome;

/* Runs the DP of 'rq' into '*out' (zeroed first) and writes DIR (above). */
pmo_status campaign_dp(const benchmark_dp_request *rq, benchmark_dp_outcome *out, pmo_err *err);

typedef struct benchmark_ecms_request {
    benchmark_inputs in;
    ecms_options opt;          /* ecms_options_default, then the caller's */
} benchmark_ecms_request;

typedef struct benchmark_ecms_outcome {
    benchmark_problem prob;
    ecms_result res;           /* the factor and the fast plant's run */
    bl_run_result dyn;         /* the same controller on the dynamic plant */
    double wall_s;             /* the whole call */
    char report[BENCHMARK_REPORT_LEN]; /* DIR/ecms.txt */
    bool plot_made;
    char plot_note[PMO_ERR_MSG_LEN];
} benchmark_ecms_outcome;

/* Runs ECMS of 'rq' into '*out' (zeroed first) and writes DIR (above).
 * When the factor does not converge: PMO_ERR_INFEASIBLE, out->res holds the
 * closest run, nothing is written. */
pmo_status campaign_ecms(const benchmark_ecms_request *rq, benchmark_ecms_outcome *out,
                         pmo_err *err);

#endif /* PMOPT_BENCHMARK_H */
