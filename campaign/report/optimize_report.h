/*
 * optimize_report.h -- RUN/report.md and the plots of one campaign
 * (optimize.h), and what they read besides the front (front.h): the run's
 * reference figures.  The report starts with the answer (the non-optimal
 * set against the charge-sustaining pick at the same stored energy, and the
 * benchmarks), then the chosen rows in both fidelities and the mode
 * occupancy.  Nothing here prints.
 */
#ifndef PMOPT_OPTIMIZE_REPORT_H
#define PMOPT_OPTIMIZE_REPORT_H

#include <stdbool.h>
#include <stddef.h>

#include "baselines.h"
#include "campaign.h"
#include "charge_balance.h"
#include "convergence.h"
#include "design.h"
#include "front.h"
#include "manifest.h"
#include "pmo_status.h"

/* The run's reference figures for the report: the non-optimal set's charge
 * balance and the seeds. */
typedef struct optimize_refs {
    charge_balance cb;           /* of the non-optimal set, fast (n = 0: none, see cb_note) */
    char cb_note[PMO_ERR_MSG_LEN]; /* why there is none */
    cb_quantity f1_quantity;     /* the f1 of the run as a charge-balance quantity */
    size_t n_seeds;
    size_t n_clamped;            /* seed values clamped into the bounds */
    size_t n_fixed_modes;
    bool fixed_modes[PM_N_MODES];
    /* the benchmarks (optimize_request.benchmarks) */
    bool have_dp, have_ecms;
    double dp_model_f1;          /* the DP's own model, f1's units */
    double dp_model_fuel_J;      /* ... its fuel energy (H2 x LHV) */
    bl_run_result dp_fast;       /* its policy on the fast plant */
    double dp_wall_s;
    bl_run_result ecms;          /* ECMS at its shot factor, fast plant */
    double ecms_s;               /* the factor */
    bool ecms_converged;
} optimize_refs;

/* Writes RUN/report.md; 'man' is what the manifest records, 'dir' RUN. */
pmo_status optimize_report_write(const char *dir, const campaign *c, const run_manifest *man,
                                 const optimize_front *fr, const optimize_refs *refs,
                                 const conv_log *log, bool plots, pmo_err *err);

/* Writes the scripts front.gp and convergence.gp and runs them; true when
 * both plots were made, else 'note' says why. */
bool optimize_plots(const char *dir, const campaign *c, pmo_err *note);

#endif /* PMOPT_OPTIMIZE_REPORT_H */
