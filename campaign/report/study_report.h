/*
 * study_report.h -- what the priority study (study.h) finds and the files
 * it writes from it: per case (study_case) the rule, the picked set, its
 * run and energy account (study_util.h); the non-optimal set beside them
 * with its charge balance (study_priority_result).  DIR/priority.csv, the
 * fig 24 plot and DIR/report.md are described in study.h.  Every file is
 * written to a temporary name and renamed.  Nothing here prints.
 */
#ifndef PMOPT_STUDY_REPORT_H
#define PMOPT_STUDY_REPORT_H

#include <stdbool.h>
#include <stddef.h>

#include "charge_balance.h"
#include "config.h"
#include "manifest.h"
#include "overrides.h"
#include "params_io.h"
#include "pick.h"
#include "pmo_status.h"
#include "study_util.h"

#define STUDY_N_CASES 3
#define STUDY_PATH_LEN 1200

typedef struct study_case {
    const char *rule;        /* the --by rule */
    pmopt_params_file pf;
    pmopt_pick_result pick;
    study_run run;
    double e[STUDY_E_N];     /* its energy account (study_util.h) */
} study_case;

typedef struct study_priority_result {
    study_case cases[STUDY_N_CASES];
    study_run nonopt;              /* the built-in non-optimal set on the same plant */
    double e_nonopt[STUDY_E_N];
    bool cb_ok;                    /* its charge balance succeeded (else fuel_sustain is NaN) */
    char cb_msg[PMO_ERR_MSG_LEN];
    charge_balance cb;
    size_t n_run_sets;             /* the plant's --set overrides: the run's recorded ones
                                      kept, then the study's */
    size_t n_sets;
    char sets[PMOPT_MAX_SETS][PMOPT_SET_LEN];
    char overrides[OVERRIDES_LEN * 2];
    char out_dir[STUDY_PATH_LEN];
    bool plots_made;
    char plot_note[PMO_ERR_MSG_LEN]; /* why the plot was not made */
} study_priority_result;

/* The --by rule of case k (0-based: "knee", "weights=0.8,0.2",
 * "weights=1,0"; "?" out of range).  The string is static. */
const char *study_case_rule(size_t k);

/* Writes DIR/priority.csv: one row per case (its rule quoted, RFC 4180).
 * PMO_ERR_IO when it cannot be written. */
pmo_status study_priority_csv(const char *dir, const study_case *cs, pmo_err *err);

/* Writes and runs DIR/priority.gp (fig 24) over the cases' traces; true
 * when the plot was made, else 'note' says why. */
bool study_priority_plot(const char *dir, pmo_err *note);

/* Writes DIR/report.md of the study of 'run_dir' (its manifest 'man', the
 * plant 'cfg' on cycle 'cycle_name', the run's budget as text 'pop' and
 * 'gens').  PMO_ERR_IO when it cannot be written. */
pmo_status study_priority_report(const char *dir, const char *run_dir,
                                 const pmopt_config *cfg, const char *cycle_name,
                                 const run_manifest *man, const char *pop, const char *gens,
                                 const study_priority_result *res, pmo_err *err);

#endif /* PMOPT_STUDY_REPORT_H */
