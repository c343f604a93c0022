/*
 * simulate.h -- one closed loop of a controller parameter set on a
 * configuration's plant and cycle ('pmopt simulate'): the set from a
 * parameter file, or the built-in non-optimal set; the fast or the dynamic
 * fidelity; with an output directory, the trace and its plot:
 *   DIR/trace.csv       at 10 Hz: t_s, v_mps, i_board_A, i_fc_A, i_bat_A,
 *                       i_sc_A (requests, bus side), soc_bat, soc_sc, u_bus_V,
 *                       p_fc_W, i_fc_src_A, i_bat_src_A, i_sc_src_A (source
 *                       side), mode
 *   DIR/closed_loop.{gp,png}  currents, SoCs and fuel-cell power (figs 20a,
 *                       23, 24)
 *   DIR/controller.csv  with 'controller_trace', at every sample, exactly
 *                       ("%.17g"): t_s, i_board_A, soc_bat, soc_sc (what
 *                       pm_step read: the SoCs at the start of the sample),
 *                       i_fc_A, i_bat_A, i_sc_A, mode, bat_saturated (what it
 *                       returned), v_mps (the cycle's speed at the sample's start)
 * and the set's charge balance (charge_balance.h): by default on the fast
 * plant, for the charge-corrected fuel of the run (cheap: 12 fast runs);
 * with 'charge_balance' in the requested fidelity, with its points.
 * Errors: PMO_ERR_PARSE / PMO_ERR_ARG for bad input (config, cycle,
 * parameter file, a sample time other than the config's), the simulation's
 * own status when it fails, PMO_ERR_IO when the trace cannot be written.
 * Nothing here prints.
 */
#ifndef PMOPT_SIMULATE_H
#define PMOPT_SIMULATE_H

#include <stdbool.h>

#include "charge_balance.h"
#include "config.h"
#include "params_io.h"
#include "pmo_status.h"
#include "sim.h"

typedef struct simulate_request {
    const char *config_path;
    const char *params_path;   /* NULL: the built-in non-optimal set */
    const char *cycle_path;    /* NULL: the config's cycle */
    const char *out_dir;       /* NULL: no trace */
    plant_fidelity fidelity;
    bool charge_balance;       /* the balance in 'fidelity' (else on the fast plant) */
    bool controller_trace;     /* also DIR/controller.csv (needs out_dir) */
    bool mat;                  /* also DIR/trace.mat (and controller.mat): mat_io.h */
    const char *const *sets;   /* --set overrides of the config (config.h), n_sets of them */
    size_t n_sets;
} simulate_request;

typedef struct simulate_result {
    pmopt_config cfg;          /* the configuration as loaded */
    pmopt_params_file pf;      /* the parameter set that ran */
    sim_result res;
    charge_balance cb;         /* of the same controller */
    plant_fidelity cb_fidelity;
    double fuel_sustain_kJ;    /* the run's fuel corrected to dE_store = 0 with cb's slope */
    double fuel_sustain_each_kJ; /* ... to every storage's change 0 (NaN: cb has no such fit) */
    bool plot_made;
    char plot_note[PMO_ERR_MSG_LEN];
} simulate_result;

/* Runs the closed loop of 'rq' into '*out' (large: allocate it). */
pmo_status campaign_simulate(const simulate_request *rq, simulate_result *out, pmo_err *err);

#endif /* PMOPT_SIMULATE_H */
