/*
 * charge_balance.h -- charge-corrected fuel in the manner of SAE J1711
 * (Recommended Practice for Measuring the Exhaust Emissions and Fuel
 * Economy of Hybrid-Electric Vehicles): run one controller over the cycle
 * from several initial states of charge, regress the fuel on the change of
 * the stored energy, and read the fuel at zero change (the intercept) as the
 * charge-sustaining consumption.  The slope converts any other run of the
 * same configuration: fuel_sustain = fuel - slope x dE_store.
 *
 * With two storages the change has two parts that the fuel does not price
 * alike (the battery's energy costs more fuel than the supercap's, whose
 * self-discharge falls with its voltage), so the same points are also
 * regressed on both: y = intercept + slope_bat dE_bat + slope_sc dE_sc.  Its
 * intercept is the fuel with every storage back where it started (a cycle
 * that repeats), the fair reference for a set that keeps each storage
 * balanced; the single slope's intercept is the reference for a set whose
 * total is sustained while energy moves between the storages.
 *
 * The points: every initial battery SoC of CB_SOC_BAT_FRAC crossed with
 * every initial supercap SoC of CB_SOC_SC_FRAC (4 x 3 = 12 runs), those
 * outside a storage's window [soc_min_frac, soc_max_frac] left out; at
 * least 3 must remain.  dE_store is sim.h's state-function change in kJ;
 * the regressed quantities are the fuel's energy [kJ], the hydrogen [g]
 * and J_FC [kJ], each y = intercept + slope x dE_store_kJ.
 *
 * Nothing here prints; reentrant (the caller's workspace).
 */
#ifndef PMOPT_CHARGE_BALANCE_H
#define PMOPT_CHARGE_BALANCE_H

#include <stdbool.h>
#include <stddef.h>

#include "design.h"
#include "plant_driver.h"
#include "pmo_status.h"
#include "sim.h"

#define CB_N_SOC_BAT 4
#define CB_N_SOC_SC 3
#define CB_MAX_POINTS (CB_N_SOC_BAT * CB_N_SOC_SC)
#define CB_SOC_BAT_FRAC {0.45, 0.55, 0.65, 0.75}
#define CB_SOC_SC_FRAC {0.5, 0.65, 0.8}

/* The quantities a fit is made for (the f1 choices of [objective]). */
typedef enum cb_quantity {
    CB_FUEL_KJ = 0,
    CB_H2_G = 1,
    CB_J_FC_KJ = 2,
    CB_N_QUANTITIES = 3
} cb_quantity;

typedef struct cb_point {
    double soc_bat_init, soc_sc_init;
    double de_store_kJ;
    double de_bat_kJ, de_sc_kJ;  /* its parts */
    double y[CB_N_QUANTITIES];  /* fuel_kJ, h2_g, j_fc_kJ of the run */
} cb_point;

typedef struct cb_fit {
    double slope;      /* y units per kJ of dE_store */
    double intercept;  /* y at dE_store = 0 */
    double r2;
} cb_fit;

/* The fit on both parts. */
typedef struct cb_fit_each {
    double intercept;  /* y with every storage back where it started */
    double slope_bat;  /* y units per kJ of the battery's change */
    double slope_sc;   /* y units per kJ of the supercap's change */
    double r2;
} cb_fit_each;

typedef struct charge_balance {
    size_t n;
    cb_point pts[CB_MAX_POINTS];
    cb_fit fit[CB_N_QUANTITIES];
    bool have_each;    /* the parts varied independently: fit_each is defined */
    cb_fit_each fit_each[CB_N_QUANTITIES];
} charge_balance;

/* The quantity's name as a column suffix ("fuel_kJ", "h2_g", "j_fc_kJ"). */
const char *cb_quantity_name(cb_quantity q);

/* The run's value of quantity q (fuel_J in kJ, h2 in g, J_FC in kJ). */
double cb_quantity_of(const sim_result *r, cb_quantity q);

/* One run of the controller being measured from the given initial SoCs
 * (fractions) into '*r'. */
typedef pmo_status (*cb_run_fn)(void *user, double soc_bat_init, double soc_sc_init,
                                sim_result *r, pmo_err *err);

/* Calls 'run' from every point inside the storages' windows of 'p' and
 * fits; the errors of charge_balance_run. */
pmo_status charge_balance_measure(const plant_params *p, cb_run_fn run, void *user,
                                  charge_balance *out, pmo_err *err);

/* Runs 'd' (its controller; the initial SoCs are the points') from every
 * point in 'fidelity' and fits.  Errors: a run that fails (its message,
 * with the point), fewer than 3 points inside the windows or a fit that is
 * undefined (all dE_store equal): PMO_ERR_RANGE. */
pmo_status charge_balance_run(const sim_setup *setup, const design *d, plant_fidelity fidelity,
                              sim_workspace *ws, charge_balance *out, pmo_err *err);

/* Fits the points already in 'cb' (cb->n of them); false when the single
 * fit is undefined (have_each tells the other). */
bool charge_balance_fit(charge_balance *cb);

/* y at zero stored-energy change: y - slope x de_store_kJ. */
double cb_sustain(const cb_fit *f, double y, double de_store_kJ);

/* y with every storage at zero change: y - slope_bat de_bat - slope_sc de_sc. */
double cb_sustain_each(const cb_fit_each *f, double y, double de_bat_kJ, double de_sc_kJ);

#endif /* PMOPT_CHARGE_BALANCE_H */
