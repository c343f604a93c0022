/*
 * verify_storage.h -- the section-4 checks of the storage models: the
 * battery pulse test (paper section 4.1, figs 9-10) and the supercapacitor
 * charge/rest/discharge test (section 4.2, fig 11, eq 21-24, 29).  Both run
 * the exact closed-form steps (bat_step_exact, sc_step_exact) at a small
 * fixed step, measure the trace, and compare with independent expectations
 * (the paper's numbers, closed forms, energy balances).  Implemented in
 * verify_storage.c.  Nothing is printed; thread-safe (no shared state).
 */
#ifndef PLANT_VERIFY_STORAGE_H
#define PLANT_VERIFY_STORAGE_H

#include "battery.h"
#include "pmo_status.h"
#include "supercap.h"
#include "verify.h"

/* Battery pulse profile (section 4.1). */
#define BAT_PULSE_I_A 25.0       /* |current| of every step */
#define BAT_PULSE_SOC_LO 0.10    /* start and end level */
#define BAT_PULSE_SOC_STEP 0.10  /* one level per step: 10 %, 20 %, ..., 90 % */
#define BAT_PULSE_N_LEVELS 8     /* steps per direction */
#define BAT_PULSE_REST_S 1500.0  /* 25 min rest after every step */
#define BAT_PULSE_DT_S 0.5       /* exact-step size */
#define BAT_PULSE_N_CHECKS 9

/* Supercapacitor test (section 4.2), one module. */
#define SC_TEST_I_CHARGE_A 10.0
#define SC_TEST_U_END_V 11.0      /* charging stops at this terminal voltage */
#define SC_TEST_REST_S 480.0      /* 8 min */
#define SC_TEST_I_DISCHARGE_A 20.0
#define SC_TEST_DT_S 0.01
#define SC_TEST_SPAN_EXPECTED_S 209.0 /* eq 23: 2 V -> 9 V at 10 A */
#define SC_TEST_SERIES_N 36
#define SC_TEST_SERIES_MAX_V 504.0    /* eq 29 */
#define SC_TEST_N_CHECKS 5

/* Runs the pulse test on 'p' (validated here): from rest at soc 0.10, 25 A
 * charge steps up to 0.20, 0.30, ..., 0.90, each followed by a 25 min rest,
 * then 25 A discharge steps down to 0.10 the same way.  Appends
 * BAT_PULSE_N_CHECKS checks to 'list':
 *   battery_pulse_soc_gain         soc rise over the charge half vs
 *                                  integral(I dt)/capacity, 0.1 %
 *   battery_pulse_level_err        worst |soc - level| at the current cuts, 1e-9
 *   battery_pulse_jump_V           worst |voltage jump| at a cut vs R_s*25 A, 1 %
 *   battery_pulse_relax_nonmonotone samples in the rests where |u - OCV| grows
 *                                  or changes sign, 0
 *   battery_pulse_relax_target_V   worst |fitted asymptote - OCV(soc)|, 5 mV
 *   battery_pulse_tau_ts_s         worst fitted short time constant vs
 *                                  R_ts*C_ts, 5 %
 *   battery_pulse_tau_tl_s         worst fitted long time constant vs
 *                                  R_tl*C_tl, 5 %
 *   battery_pulse_energy_lost_J    round-trip energy lost (net terminal energy
 *                                  in minus the change of stored energy) vs
 *                                  integral(R_s i^2 + u_ts^2/R_ts + u_tl^2/R_tl), 1 %
 *   battery_pulse_energy_lost_positive  1 when the loss is > 0, expected 1
 * The time constants come from a two-exponential fit of each rest's voltage
 * (Prony's linear-prediction least squares on 5 s samples of the voltage
 * differences, then linear least squares for the asymptote), not from the
 * parameters.  With 'out_dir' non-NULL writes out_dir/battery_pulse.csv
 * (t_s,i_A,u_bat_V,soc,u_ocv_V,u_ts_V,u_tl_V, every 5 s and at each switch).
 * 'out_dir' must exist; files are written atomically (pmo_io.h).
 * A failed check is not an error (PMO_OK, pass = false).  Errors: invalid
 * params, NULL list, a full list (PMO_ERR_RANGE), file I/O (PMO_ERR_IO). */
pmo_status plant_checks_battery_pulse(const bat_params *p, const char *out_dir,
                                      plant_check_list *list, pmo_err *err);

/* Runs the module test on one module of 'p' (n_series = n_parallel = 1):
 * from 0 V, 10 A charge until the terminal voltage reaches 11 V, 8 min rest,
 * then 20 A discharge until the terminal voltage reaches 0 V.  Appends
 * SC_TEST_N_CHECKS checks:
 *   sc_charge_2V_9V_s    time between the terminal voltage crossing 2 V and
 *                        9 V while charging vs 209 s, 2 %
 *   sc_capacitance_F     eq 21-24 applied to that time, 10 A * dt / 7 V, vs
 *                        c_module_F, 2 %
 *   sc_rest_decay_V      voltage drop from 30 s after the cut to the end of the
 *                        rest vs the R_2 self-discharge closed form
 *                        U(30 s) * (1 - exp(-450 s / (R_2 C_SC))), 5 %
 *   sc_discharge_charge_As  charge delivered until empty vs the closed form
 *                        from the voltage at the start of the discharge, 1 %
 *   sc_series_max_V      sc_bank_u_max_V for 36 in series vs 504 V (eq 29)
 * With 'out_dir' non-NULL writes out_dir/supercap_charge.csv
 * (t_s,i_A,u_sc_V,u_p_V,u_2_V, every 0.5 s).  Errors as above. */
pmo_status plant_checks_supercap(const sc_params *p, const char *out_dir, plant_check_list *list,
                                 pmo_err *err);

#endif /* PLANT_VERIFY_STORAGE_H */
