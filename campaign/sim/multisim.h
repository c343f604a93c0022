/*
 * multisim.h -- the closed loop of the multi-set controller
 * (controller/pm_multi.h): sim.h's loop with pm_multi_step in place of
 * pm_step, the vehicle speed of every sample going to the recognizer.  The
 * plant, the sums and every field of sim_result are computed exactly as
 * sim_run computes them, so a multi-set controller that never leaves one
 * set gives that set's sim_run result bit for bit (tested).
 *
 * The speed the recognizer sees at sample k is the cycle's speed at the
 * sample's start, k * ts_s (a speed sensor read at the sampling instant;
 * the backward vehicle uses the interval's midpoint for the load).
 *
 * Threads: as sim_run (a read-only setup, one workspace per thread).
 * Nothing here prints.
 */
#ifndef PMOPT_MULTISIM_H
#define PMOPT_MULTISIM_H

#include <stddef.h>

#include "charge_balance.h"
#include "cycle.h"
#include "pm_multi.h"
#include "sim.h"

/* What the multi-set run adds to sim_result. */
typedef struct msim_extra {
    size_t set_switches;                      /* recognizer switches */
    size_t set_samples[PM_MULTI_MAX_SETS];    /* samples run with each set */
    size_t decisions;                         /* recognizer decisions (full windows) */
} msim_extra;

/* The recognizer's speeds for 'load' (n samples of ts_s) on 'cyc': a new
 * array the caller frees; NULL when out of memory. */
double *msim_speeds(const cycle *cyc, const veh_demand *load);

/* The closed loop from the given initial SoCs; 'mp' validated here
 * (PMO_ERR_RANGE naming the set and field), 'v_mps' [setup->load->n].
 * 'ex' may be NULL.  Errors as sim_run (every field of '*res' NaN). */
pmo_status msim_run(const sim_setup *setup, const pm_multi_params *mp, const double *v_mps,
                    double soc_bat_init, double soc_sc_init, plant_fidelity fidelity,
                    sim_workspace *ws, sim_result *res, msim_extra *ex, pmo_err *err);

/* The charge balance of charge_balance.h for the multi-set controller: the
 * same initial-SoC points and fits. */
pmo_status msim_charge_balance(const sim_setup *setup, const pm_multi_params *mp,
                               const double *v_mps, plant_fidelity fidelity, sim_workspace *ws,
                               charge_balance *out, pmo_err *err);

#endif /* PMOPT_MULTISIM_H */
