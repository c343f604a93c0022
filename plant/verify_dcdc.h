/*
 * verify_dcdc.h -- the section-4.3 check of the DC/DC converter model
 * (paper figs 12-13): the battery's Cuk converter in the full CVODE plant
 * (plant.h) delivers I_out = 25 A at 500 V (12.5 kW) for 5 s, pauses 2 s,
 * then takes -25 A (charging the battery with 12.5 kW) for 5 s; the fuel-cell
 * and supercap converters idle.  Implemented in verify_dcdc.c.  Nothing is
 * printed; thread-safe (each call owns its simulation).
 *
 * Checks appended (measured / expected / tolerance):
 *   dcdc_step_settle_ms       longest time after a step until the bus voltage
 *                             stays within 1 % of u_ref: 0 +- 50 ms
 *   dcdc_step_bus_dev_max_frac largest |u_bus - u_ref| / u_ref: 0 +- 0.05
 *   dcdc_step_src_decay_ratio the source current's largest deviation from its
 *                             new level 25..50 ms after a step, over its
 *                             deviation at the step (damping): 0 +- 0.05
 *   dcdc_step_src_overshoot_frac largest overshoot of the source current past
 *                             its new level, over the step size: 0 +- 1
 *   dcdc_step_eta_balance_discharge  P_out / (eta P_in) at the end of the
 *                             +25 A segment: 1 +- 0.005
 *   dcdc_step_eta_balance_charge     P_in / (eta P_out) at the end of the
 *                             -25 A segment (power flows bus -> battery): 1 +- 0.005
 * eta is the converter's efficiency LUT at that load (dcdc_eta_frac).
 */
#ifndef PLANT_VERIFY_DCDC_H
#define PLANT_VERIFY_DCDC_H

#include "plant.h"
#include "pmo_status.h"
#include "verify.h"

#define DCDC_STEP_I_A 25.0        /* bus-side current of the test */
#define DCDC_STEP_T0_S 0.5        /* first step (rest before it) */
#define DCDC_STEP_ON_S 5.0        /* each current segment */
#define DCDC_STEP_PAUSE_S 2.0     /* pause between +25 A and -25 A */
#define DCDC_STEP_DT_S 0.01       /* sample time away from the steps */
#define DCDC_STEP_DT_FINE_S 1e-4  /* sample time in the first 100 ms after a step */
#define DCDC_STEP_FINE_S 0.1
#define DCDC_STEP_SETTLE_BAND_FRAC 0.01
#define DCDC_STEP_SETTLE_MAX_MS 50.0
#define DCDC_STEP_N_CHECKS 6

/* Runs the test on plant 'p' (validated by plant_sim_create; only its
 * battery converter is loaded), battery at soc 0.5.  Appends
 * DCDC_STEP_N_CHECKS checks to 'list'.  With 'out_dir' != NULL writes
 * OUT_DIR/dcdc_step.csv (t_s, i_req_A, u_bus_V, i_src_A, u_src_V, p_out_W,
 * p_src_W, duty_frac, soc_bat) atomically.  Returns PMO_OK when the test ran
 * (whether or not the checks pass), else the simulation's, allocation's,
 * I/O's or the list's error. */
pmo_status plant_checks_dcdc_step(const plant_params *p, const char *out_dir,
                                  plant_check_list *list, pmo_err *err);

#endif /* PLANT_VERIFY_DCDC_H */
