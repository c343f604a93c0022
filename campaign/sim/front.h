/*
 * front.h -- the final front of a campaign before it is written: the
 * feasible first-rank rows of the last population, sorted by the
 * objectives, each with its full account from one more fast run (sim.h's
 * energy account and the aging counters) and, for the chosen rows, the
 * objectives in the dynamic fidelity; and the same rows as the in-memory
 * table of front.csv (front_io.h) that pick's rules read.
 *
 * The account's columns after the dynamic ones, in front.csv order
 * (front_extra): the stored-energy change and its two parts [kJ]; f1
 * corrected to dE_store = 0 with the non-optimal set's charge-balance
 * slope (charge_balance.h), and to every storage's change 0 with its fit on
 * both parts; the fuel's energy, the hydrogen [g], J_FC; the fuel corrected
 * the same two ways; E_total = J_FC - dE_store; the battery's and the
 * supercap's own losses and the supercap's leak [kJ]; the fuel cell's
 * degradation and the battery's wear [%]; the battery current's RMS [A].
 *
 * Reproducible: the rows and their account do not depend on the thread
 * count (every row is one independent run).  Nothing here prints.
 */
#ifndef PMOPT_FRONT_H
#define PMOPT_FRONT_H

#include <stdbool.h>
#include <stddef.h>

#include "campaign.h"
#include "charge_balance.h"
#include "design.h"
#include "front_io.h"
#include "nsga2.h"
#include "pm.h"
#include "pmo_status.h"

typedef enum front_extra {
    FX_DE_STORE_KJ,
    FX_DE_BAT_KJ,
    FX_DE_SC_KJ,
    FX_F1_SUSTAIN,
    FX_F1_SUSTAIN_EACH,
    FX_FUEL_KJ,
    FX_H2_G,
    FX_J_FC_KJ,
    FX_FUEL_SUSTAIN_KJ,
    FX_FUEL_SUSTAIN_EACH_KJ,
    FX_E_TOTAL_KJ,
    FX_E_LOSS_BAT_KJ,
    FX_E_LOSS_SC_KJ,
    FX_E_LOSS_SC_LEAK_KJ,
    FX_FC_DEGRADATION_PCT,
    FX_BAT_WEAR_PCT,
    FX_I_BAT_RMS_A,
    FX_N
} front_extra;

/* The column name of account item 'k' ("f1_sustain_kJ" or "f1_sustain_g"
 * for FX_F1_SUSTAIN with the hydrogen f1, "f1_sustain_each_kJ" / "_g");
 * NULL out of range.  The string is static. */
const char *front_extra_name(const campaign *c, front_extra k);

/* One row of front.csv before it is written. */
typedef struct front_row {
    size_t pop_index;
    double x[DESIGN_N_VEC];
    double f[CAMPAIGN_MAX_OBJ];
    double g[CAMPAIGN_MAX_CON];
    double dyn[CAMPAIGN_MAX_OBJ];
    double extra[FX_N];
    size_t mode_samples[PM_N_MODES]; /* the fast run's occupancy (report only) */
} front_row;

/* The final front and the rows chosen for the dynamic re-simulation. */
typedef struct optimize_front {
    front_row *rows; /* sorted by f, then population index */
    size_t n_rows;
    size_t which[CAMPAIGN_MAX_OBJ + 2]; /* the knee, the sustaining pick, the two extremes */
    size_t n_which;
    size_t knee;     /* index into rows, SIZE_MAX if none */
    size_t sustain;  /* the charge-sustaining pick (pick.h), SIZE_MAX if none */
    double straight_r2; /* R^2 of a straight line through the front (NaN: undefined) */
} optimize_front;

/* The front of the final population of 'run': feasible, first rank, sorted
 * by f (then population index), with the constraint values the population
 * kept and the dynamic objectives NaN.  out->rows is allocated (the caller
 * frees it); PMO_ERR_NOMEM leaves nothing allocated. */
pmo_status front_collect(const nsga2_run *run, const campaign *c, optimize_front *out,
                         pmo_err *err);

/* Every row's account (front_extra) from one fast run each with the loss
 * detail and the aging counters, on c's workspaces with 'n_threads' threads
 * (at most c->n_ws); 'cb' is the non-optimal set's charge balance.  A run
 * that fails leaves the row's account NaN (it succeeded in the search, so
 * it does not). */
void front_account(front_row *rows, size_t n_rows, campaign *c, const charge_balance *cb,
                   size_t n_threads);

/* The rows as an in-memory front.csv table in '*t' (for pick's rules and
 * the writer): 'values' (the caller's, kept by t) holds n_rows x (1 +
 * DESIGN_N_VEC + n_obj + n_con + n_obj + FX_N) doubles. */
void front_to_table(const optimize_front *fr, const campaign *c, pmopt_front *t,
                    double *values);

/* Re-simulates rows which[0 .. n_which - 1] with the dynamic fidelity, in
 * parallel on c's workspaces.  A failed simulation leaves the row's dyn
 * values NaN; returns their count. */
size_t front_verify_dynamic(front_row *rows, const size_t *which, size_t n_which,
                            campaign *c, size_t n_threads);

/* Chooses the knee and the charge-sustaining row (pick.h's rules on the
 * table of the same rows, 'sustain_tol_kJ' the tolerance; 'front_path'
 * names the table in messages) and the two extremes into fr->which, and
 * sets fr->knee, fr->sustain and fr->straight_r2 (SIZE_MAX / NaN when a
 * rule selects nothing). */
void front_choose(optimize_front *fr, const pmopt_front *table, const char *front_path,
                  double sustain_tol_kJ);

#endif /* PMOPT_FRONT_H */
