/*
 * sim_internal.h -- what the closed loops of sim.c (one parameter set) and
 * multisim.c (several, with the recognizer) share, so that both account a
 * run with the same operations in the same order: the state taken after
 * the plant is reset, and the results derived from the plant's totals at
 * the end.  Not for use outside campaign/.
 */
#ifndef PMOPT_SIM_INTERNAL_H
#define PMOPT_SIM_INTERNAL_H

#include "aging.h"
#include "plant_driver.h"
#include "sim.h"

typedef struct sim_start {
    double t0_ms;          /* pmo_now_s() in ms when the run began */
    plant_totals tot0;     /* the plant right after the reset */
    double e_store0_J;     /* the storages' energy then */
    fc_aging fca;          /* aging accumulators (stepped only with setup->aging) */
    bat_aging bta;
} sim_start;

/* After plant_driver_reset: the initial totals and stored energy, the aging
 * accumulators started. */
void sim_start_take(const sim_setup *setup, const sim_workspace *ws, double t0_ms,
                    sim_start *s);

/* The results that follow from the plant's totals at the end of a run whose
 * per-sample fields the loop has filled: SoC changes and penalty, fuel,
 * energies and losses, aging, the wall time.  'bus_dev_max' is the largest
 * bus deviation seen (read only for the dynamic fidelity; NaN: not kept). */
void sim_finish(const sim_setup *setup, const sim_start *s, sim_workspace *ws,
                plant_fidelity fidelity, double bus_dev_max, double soc_bat_init,
                double soc_sc_init, double soc_bat, double soc_sc, sim_result *res);

/* Every result of a failed run NaN (counts 0), its wall time kept. */
void sim_result_set_nan(sim_result *res);

#endif /* PMOPT_SIM_INTERNAL_H */
