/*
 * optimize.h -- one optimization campaign with its run directory
 * (rundir.h): NSGA-II over the campaign problem (campaign.h), the
 * convergence log and checkpoint after every generation, and at the end the
 * front (front.csv, with the knee and both extremes -- or every row --
 * re-simulated with the dynamic fidelity), the manifest, the plots and
 * report.md.  'pmopt optimize' is this plus argv and printing; the sweep
 * runs one per size.
 *
 * The initial population holds the seeds (campaign.h): the non-optimal set
 * unless [optimize] seed_nonoptimal = false, then every --seed-params file,
 * recorded in RUN/seeds.csv (one row per seed, the design's columns as in
 * front.csv) before the search so that a resume starts from the same ones.
 * The non-optimal set's charge balance (charge_balance.h, fast plant) is
 * recorded in the manifest; it converts every front row's f1 to its
 * charge-sustaining value.
 *
 * With 'benchmarks' the DP optimum (dp.h, default grid, the campaign's
 * threads) and ECMS (ecms.h) of the same plant and cycle, charge-sustaining
 * from [sim]'s initial SoCs, with f1's objective (fuel and h2: hydrogen;
 * j_fc), are solved after the search and reported beside the picks; a
 * benchmark that fails is a warning, not the run's failure.
 *
 * Order of the writes (what makes a kill at any instant resumable to the
 * same bytes): config.ini and manifest.ini (status running) before the
 * search; per generation the convergence row, then the checkpoint; at the
 * end front.csv, then manifest.ini (complete or interrupted), the plots and
 * report.md.  A resume of a run killed before its first checkpoint starts
 * generation 0 again, which gives the same population.
 *
 * Errors: PMO_ERR_PARSE / PMO_ERR_ARG for bad input (a broken config or
 * cycle, a run directory that holds another run or is in use, a resume
 * whose config, overrides or budget differ from the run's), any other code
 * for a failure while running (a write that failed, out of memory).  Nothing
 * is printed: progress and notes go to the hooks.
 */
#ifndef PMOPT_OPTIMIZE_H
#define PMOPT_OPTIMIZE_H

#include <signal.h>
#include <stdbool.h>
#include <stddef.h>

#include "baselines.h"
#include "campaign.h"
#include "config.h"
#include "pmo_status.h"
#include "rundir.h"

typedef struct optimize_request {
    const char *config_path;    /* the configuration file: copied into RUN, its hash recorded */
    const pmopt_config *config; /* NULL: load config_path; else this one (e.g. a sizing) */
    const char *overrides;      /* how 'config' differs from the file ("sc_parallel=2"); NULL:
                                   none.  Recorded in manifest.ini and checked on resume */
    const char *out_dir;        /* RUN */
    const char *cycle_path;     /* --cycle, or NULL for the config's [cycle] */
    bool resume;                /* continue RUN from its checkpoint */
    bool verify_front;          /* re-simulate every front row, not only the knee and extremes */
    const char *const *sets;    /* --set overrides of config_path (config.h); ignored with
                                   'config', which has them applied already */
    size_t n_sets;
    const char *const *seed_params; /* --seed-params files (not with resume) */
    size_t n_seed_params;
    bool benchmarks;            /* after the search, the DP optimum and ECMS (baselines/) from
                                   [sim]'s initial SoCs, charge-sustaining, for the report */
    bool mat;                   /* also front.mat and convergence.mat (mat_io.h) */
    /* budget overrides of [optimize] (has_*: given) */
    bool has_pop, has_generations, has_seed, has_threads;
    size_t pop, generations, seed, threads;
} optimize_request;

/* What the per-generation hook sees. */
typedef struct optimize_progress {
    size_t generation, generations, evaluations, feasible, front_size;
    double hv, evals_per_s, elapsed_s;
} optimize_progress;

/* Evaluates the search's individuals somewhere other than this process's
 * threads (pmopt-mpi: on the ranks of an MPI job, mpi/mpi_eval.h).  'begin'
 * is called once the campaign is set up (variables fixed, seeds read),
 * before the first evaluation, with the campaign and its cycle (both valid
 * and unchanged until 'end'); 'batch' then gets every generation's
 * individuals (nsga2.h's nsga2_batch_fn, with 'user') and must give each
 * row what campaign_eval gives it, so that the run's bytes do not depend
 * on the evaluator (pmopt-mpi rebuilds the campaign on other processes
 * from c->cfg, the cycle and c->vars: everything the evaluation reads must
 * follow from those three); 'end' is called once after the search, also
 * after a failure (not when 'begin' failed).  A failure of 'begin' or 'batch'
 * fails the campaign with its status and message; the run directory then
 * holds the last complete generation, for --resume. */
typedef struct optimize_evaluator {
    pmo_status (*begin)(void *user, campaign *c, const cycle *cyc, pmo_err *err);
    nsga2_batch_fn batch;
    void (*end)(void *user);
    void *user;
} optimize_evaluator;

typedef struct optimize_hooks {
    /* after every generation's convergence row and checkpoint (may be NULL) */
    void (*on_generation)(const optimize_progress *p, void *user);
    /* a line of information for the user, no newline (may be NULL) */
    void (*on_note)(const char *text, void *user);
    /* a line the user should see even when progress is off: something was
     * skipped (e.g. the plots without gnuplot) (may be NULL) */
    void (*on_warning)(const char *text, void *user);
    /* polled between generations: nonzero stops after the current one with a
     * consistent checkpoint and front (may be NULL) */
    const volatile sig_atomic_t *stop;
    void *user;
    /* NULL: the evaluations run on this process's threads */
    const optimize_evaluator *evaluator;
} optimize_hooks;

typedef struct optimize_summary {
    bool complete;        /* all generations done (false: stopped) */
    size_t generation, generations, evaluations, failures, front_size;
    double hv, wall_s;
    size_t knee_row;      /* front.csv row of the knee, SIZE_MAX if none */
    char f1_name[64];     /* the f1 column, e.g. f1_j_fc_kJ */
    double best_f1;       /* least f1 and least f2 over the front (NaN: empty front) */
    double best_f2;
    char f2_name[64];
    size_t sustain_row;   /* front.csv row of the charge-sustaining pick, SIZE_MAX if none */
    double sustain_f1, sustain_de_store_kJ, sustain_f1_sustain;
    double sustain_de_bat_kJ, sustain_de_sc_kJ, sustain_f1_sustain_each;
    double sustain_fuel_kJ, sustain_h2_g, sustain_j_fc_kJ, sustain_e_total_kJ;
    double sustain_tol_kJ;
    double nonopt_f1_sustain; /* the non-optimal set's charge-corrected f1 (J1711 intercept) */
    double nonopt_f1_sustain_each; /* ... with every storage balanced (NaN: no such fit) */
    double straight_r2;   /* R^2 of a line through the front (NaN: undefined) */
    double dp_f1, dp_fast_f1, ecms_f1; /* the benchmarks in f1's units (NaN: not run) */
    bool have_dp, have_ecms;  /* the benchmarks ran (and then:) */
    double dp_fuel_kJ;        /* the DP optimum's fuel energy on its own model */
    bl_run_result dp_fast;    /* its policy replayed on the fast plant */
    bl_run_result ecms;       /* ECMS at its shot factor on the fast plant */
    double ecms_s;            /* the equivalence factor */
    bool ecms_converged;      /* it reached charge sustenance within its tolerance */
    bool plots_made;      /* both plots made (false: gnuplot missing or failed) */
    char front_path[RUNDIR_PATH_LEN];
    char manifest_path[RUNDIR_PATH_LEN];
    char report_path[RUNDIR_PATH_LEN];
    char config_path[RUNDIR_PATH_LEN]; /* the config given (for the resume hint) */
} optimize_summary;

/* Runs (or resumes) the campaign of 'rq'.  On PMO_OK '*sum' describes the
 * run (complete or stopped by 'hooks->stop'). */
pmo_status campaign_optimize(const optimize_request *rq, const optimize_hooks *hooks,
                             optimize_summary *sum, pmo_err *err);

#endif /* PMOPT_OPTIMIZE_H */
