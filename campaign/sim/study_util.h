/*
 * study_util.h -- what 'pmopt sweep' and 'pmopt study' (the paper's
 * section 7, figs 21-25) simulate: the closed loop of one parameter set
 * with its trace, SoC statistics and energy account, the non-optimal set
 * and its charge balance.
 *
 * Statistics of a run (every controller sample, end-of-sample SoCs):
 *   soc_sc_std    population standard deviation of SoC_sc over the cycle,
 *                 sqrt(sum (s_k - mean)^2 / n), by Welford's update
 *   soc_bat_range max_k SoC_b - min_k SoC_b
 * Trace CSV (every 'trace_every'-th sample): t_s, soc_bat, soc_sc, p_fc_kW,
 * i_board_A, i_fc_A, i_bat_A, i_sc_A (bus-side requests), mode.
 *
 * The energy account of a run (sim.h's accounting, in the units of the
 * names), one value per STUDY_ENERGY_LIST item:
 *   fuel_kJ            the hydrogen's energy, H2 mass (eq 49) x its LHV
 *   h2_g               the hydrogen mass (eq 49)
 *   j_fc_kJ            the fuel cell's electric energy (eq 50)
 *   de_store_kJ        stored energy at the end - at the start (a state
 *                      function of the SoCs; > 0: charged)
 *   e_total_kJ         j_fc - de_store: the energy the sources gave, which
 *                      went to the load, the converters and the storages'
 *                      own losses
 *   fuel_sustain_kJ    fuel - slope x de_store: the fuel at zero stored-energy
 *                      change, 'slope' that of a charge balance
 *                      (charge_balance.h; the non-optimal set's, in sweep and
 *                      study)
 *   e_terminal_kJ      the paper's fig 25 measure, J_FC + the net energy
 *                      taken at the battery and supercap terminals (blind to
 *                      the storages' own losses)
 *   e_load_kJ          bus energy delivered to the load
 *   unmet_kJ           driving energy requested and not delivered
 *   e_loss_dcdc_kJ     the three converters' losses
 *   e_loss_bat_kJ      the battery's own losses (by balance: the energy it
 *                      gave up - the energy at its terminals)
 *   e_loss_sc_kJ       the same for the supercap bank
 *   e_loss_resistive_kJ      battery + the supercap's series path (R_1, R_p):
 *                      e_loss_bat + the per-sample sum of the R_1, R_p losses
 *   e_loss_selfdischarge_kJ  the supercap's self-discharge, R_2 leak and R_3
 *                      bleed (per-sample sum)
 * e_total = e_load + e_loss_dcdc + e_loss_bat + e_loss_sc (balance, up to
 * rounding); e_loss_resistive + e_loss_selfdischarge = e_loss_bat +
 * e_loss_sc up to the per-sample integration of the supercap's split.
 *
 * Nothing here prints.
 */
#ifndef PMOPT_STUDY_UTIL_H
#define PMOPT_STUDY_UTIL_H

#include <stdbool.h>
#include <stddef.h>

#include "charge_balance.h"
#include "config.h"
#include "cycle.h"
#include "pm.h"
#include "pmo_status.h"
#include "sim.h"
#include "vehicle.h"

/* What one closed-loop run of a study needs: the config, its cycle and load. */
typedef struct study_env {
    pmopt_config cfg;
    cycle cyc;
    veh_demand load;
    sim_setup setup;
    size_t trace_every;   /* samples per trace row: 10 Hz */
} study_env;

/* Builds '*env' from a copy of 'cfg' and its cycle ('cycle_path' NULL: the
 * config's).  '*env' must not move afterwards (setup points into it).  On
 * error nothing is left allocated.  Release with study_env_destroy. */
pmo_status study_env_init(study_env *env, const pmopt_config *cfg, const char *cycle_path,
                          pmo_err *err);
void study_env_destroy(study_env *env);

typedef struct study_run {
    sim_result res;
    double soc_sc_std;
    double soc_bat_range;
} study_run;

/* Runs 'pp' in the fast fidelity on env's cycle; when 'trace_path' is not
 * NULL writes the trace there atomically.  On a simulation failure the
 * result is NaN and the status that of sim_run (no trace is written). */
pmo_status study_simulate(const study_env *env, const design *d, const char *trace_path,
                          study_run *out, pmo_err *err);

/* The energy account's items (see above): X(enum name, column name). */
#define STUDY_ENERGY_LIST(X)                                                                  \
    X(STUDY_E_FUEL_KJ, "fuel_kJ")                                                             \
    X(STUDY_E_H2_G, "h2_g")                                                                   \
    X(STUDY_E_J_FC_KJ, "j_fc_kJ")                                                             \
    X(STUDY_E_DE_STORE_KJ, "de_store_kJ")                                                     \
    X(STUDY_E_E_TOTAL_KJ, "e_total_kJ")                                                       \
    X(STUDY_E_FUEL_SUSTAIN_KJ, "fuel_sustain_kJ")                                             \
    X(STUDY_E_E_TERMINAL_KJ, "e_terminal_kJ")                                                 \
    X(STUDY_E_E_LOAD_KJ, "e_load_kJ")                                                         \
    X(STUDY_E_UNMET_KJ, "unmet_kJ")                                                           \
    X(STUDY_E_E_LOSS_DCDC_KJ, "e_loss_dcdc_kJ")                                               \
    X(STUDY_E_E_LOSS_BAT_KJ, "e_loss_bat_kJ")                                                 \
    X(STUDY_E_E_LOSS_SC_KJ, "e_loss_sc_kJ")                                                   \
    X(STUDY_E_E_LOSS_RESISTIVE_KJ, "e_loss_resistive_kJ")                                     \
    X(STUDY_E_E_LOSS_SELFDISCHARGE_KJ, "e_loss_selfdischarge_kJ")
#define STUDY_AS_ENUM(name, text) name,
typedef enum study_energy_item {
    STUDY_ENERGY_LIST(STUDY_AS_ENUM) STUDY_E_N
} study_energy_item;

/* The column name of item k ("fuel_kJ", ...; "?" out of range). */
const char *study_energy_name(study_energy_item k);

/* The account of run 'r' into v[0 .. STUDY_E_N - 1], fuel_sustain with the fuel
 * fit 'fuel_fit' (NaN when it is NULL).  A failed run gives NaN. */
void study_energy_of(const sim_result *r, const cb_fit *fuel_fit, double v[STUDY_E_N]);

/* The built-in non-optimal set (design.h) with env's controller sample
 * time: the baseline of every study. */
void study_nonoptimal(const study_env *env, design *d);

/* The charge balance (charge_balance.h, fast fidelity) of 'd' on env's
 * plant and cycle: 12 runs from the documented initial SoCs.  Errors as
 * charge_balance_run's. */
pmo_status study_charge_balance(const study_env *env, const design *d, charge_balance *out,
                                pmo_err *err);

/* The range of dE_store [kJ] over the points of 'cb' (NaN, NaN without
 * points): a correction outside it extrapolates the fitted line. */
void study_cb_range(const charge_balance *cb, double *lo_kJ, double *hi_kJ);

#endif /* PMOPT_STUDY_UTIL_H */
