/*
 * sim.h -- the closed loop: the backward vehicle gives the bus
 * load I_board at every sample, the embedded controller (controller/pm.h)
 * turns it and the SoCs into three bus-side converter requests, and the
 * forward plant advances one sample under zero-order hold; the SoCs go back
 * to the controller at the next sample.
 *
 * Two fidelities share the component parameters (plant_driver.h): 'dynamic'
 * is the CVODE plant (plant.h, Cuk converters and their PI loops), 'fast' the
 * quasi-static plant (plant_fast.h) for the search.  The load is computed once per cycle
 * (veh_demand) and shared read-only by every evaluation and thread.
 *
 * Threads: a sim_setup is read-only and shared; each thread owns one
 * sim_workspace (its own plant_sim for the dynamic fidelity).  A run is a
 * pure function of (setup, params, fidelity): the same inputs give the same
 * bits in any thread.
 */
#ifndef PMOPT_SIM_H
#define PMOPT_SIM_H

#include <stdbool.h>
#include <stddef.h>

#include "design.h"
#include "plant_driver.h"
#include "pm.h"
#include "pmo_status.h"
#include "vehicle.h"

/* Shared, read-only inputs of every evaluation. */
typedef struct sim_setup {
    const plant_params *plant;   /* validated component parameters */
    const veh_demand *load;      /* bus load per sample (its ts_s is the controller's Ts) */
    double alpha;                /* penalty weight of |dSoC_bat| (eq 52) */
    double beta;                 /* penalty weight of |dSoC_sc| (eq 53) */
    bool skip_energy_detail;     /* the search's runs: skip the per-sample loss sums (the
                                    e_loss_* and e_*_store_J fields become NaN) and what only
                                    a report reads (e_demand_J, e_load_J, bus_dev_max_frac,
                                    i_bat_max_A, di_fc_max_Aps, fc_time_at_max_s: NaN); the
                                    trajectory, de_store_J, every objective and constraint
                                    are unchanged */
    bool aging;                  /* count the load profiles of aging.h (fc_*, bat_* fields;
                                    NaN without) */
    bool soc_guard;              /* stop (PMO_ERR_RANGE) at the first sample whose SoC leaves
                                    [0, 1]: a storage too small for the load.  Off in the
                                    search, where the SoC windows are constraints */
} sim_setup;

/* Per-thread scratch: the plant driver (its dynamic plant is created on
 * first use and reused).
 * Aligned to 128 bytes (two cache lines, which the adjacent-line prefetcher
 * moves together) and so padded to whole pairs, so that the workspaces of
 * different threads never share a line: the fast plant writes its state
 * every sample, and false sharing made two threads slower than one. */
#define SIM_CACHE_LINE 128
typedef struct sim_workspace {
    _Alignas(SIM_CACHE_LINE) plant_driver drv;
} sim_workspace;

/* An array of 'n' workspaces, cache-line aligned, initialised; free with
 * sim_workspace_array_free.  NULL when out of memory. */
sim_workspace *sim_workspace_array_new(size_t n);
void sim_workspace_array_free(sim_workspace *ws, size_t n);

void sim_workspace_init(sim_workspace *ws);
void sim_workspace_free(sim_workspace *ws);

/* One sample of the trace. */
typedef struct sim_sample {
    double t_s;            /* start of the sample */
    double i_board_A;      /* load current at the bus reference */
    double soc_bat_in;     /* the SoCs the controller read (the plant's at the start) */
    double soc_sc_in;
    bool bat_saturated;    /* the controller clipped its battery request */
    double i_fc_A;         /* controller requests, bus side */
    double i_bat_A;
    double i_sc_A;
    double soc_bat;        /* at the end of the sample */
    double soc_sc;
    double u_bus_V;        /* lowest converter output voltage (fast: the reference) */
    double p_fc_W;         /* fuel-cell electric power */
    double i_fc_src_A;     /* source-side currents */
    double i_bat_src_A;
    double i_sc_src_A;
    int mode;              /* controller mode 1..PM_N_MODES */
} sim_sample;

typedef void (*sim_sample_fn)(const sim_sample *s, void *user);

/* The summary of a run (units in the names; SoCs are fractions).
 *
 * Accounting: the sources gave e_total_J = j_fc_J - de_store_J over the
 * cycle, where de_store_J is the change of the energy the storages hold (a
 * state function: the battery's capacity x the integral of its OCV over
 * SoC, the supercap bank's 1/2 C U^2 of C_SC and C_p; plant_params.h).  It
 * went to the bus load, the converters' losses and the storages' own
 * losses: e_total_J = e_load_J + e_loss_dcdc_J + e_loss_bat_J + e_loss_sc_J
 * (up to the solver's error for the dynamic plant).  The paper's fig 25
 * measure, the energy at the storages' terminals plus J_FC, is
 * e_terminal_J: it does not see the storages' losses. */
typedef struct sim_result {
    double j_fc_J;          /* eq 50: fuel-cell electric energy */
    double h2_kg;           /* eq 49: hydrogen mass */
    double fuel_J;          /* the hydrogen's energy, h2_kg x its lower heating value */
    double de_store_J;      /* stored energy at the end - at the start (> 0: charged) */
    double de_bat_J;        /* of which the battery's */
    double de_sc_J;         /* and the supercap bank's */
    double dsoc_bat;        /* final - initial */
    double dsoc_sc;
    double penalty;         /* alpha |dsoc_bat| + beta |dsoc_sc| (eq 51-53) */
    double e_bat_J;         /* net energy taken at the battery terminals */
    double e_sc_J;          /* net energy taken at the supercap terminals */
    double e_total_J;       /* j_fc - de_store: the energy the sources gave */
    double e_terminal_J;    /* fig 25: j_fc + e_bat + e_sc (terminal energies) */
    double e_load_J;        /* bus energy delivered */
    double e_demand_J;      /* bus energy of the load (net) */
    double e_unmet_J;       /* driving energy requested and not delivered */
    double e_loss_dcdc_J;   /* converter losses */
    double e_loss_bat_J;    /* battery's own losses: energy it gave up - at its terminals */
    double e_loss_sc_J;     /* the same for the supercap bank */
    double e_loss_sc_series_J; /* of which its series path, R_1 and R_p (fast with detail;
                                  NaN else) */
    double e_loss_sc_leak_J;   /* and its self-discharge, the R_2 leak and R_3 bleed (fast
                                  with detail; NaN else) */
    double e_loss_storage_J;/* battery + supercap internal losses, summed per sample
                               (fast with detail only; NaN else) */
    double e_bat_store_J;   /* battery OCV-source energy (fast only; NaN for dynamic) */
    double e_sc_store_J;    /* supercap capacitor energy decrease (fast only; NaN for dynamic) */
    double soc_bat_min, soc_bat_max;
    double soc_sc_min, soc_sc_max;
    double bus_dev_max_frac;/* dynamic only (NaN for fast): max |u_bus - ref| / ref */
    double i_bat_max_A;     /* largest |battery source current| */
    double i_bat_rms_A;     /* RMS of the battery source current (an ageing proxy) */
    double di_fc_max_Aps;   /* largest |slope| of the fuel-cell source current */
    double fc_time_at_max_s;/* time with the fuel cell at >= 99 % of its current limit */
    double i_fc_min_A, i_fc_max_A; /* range of the fuel-cell source current */
    /* aging.h's load-profile figures (NaN unless setup->aging) */
    double fc_degradation_pct;  /* the stack's voltage loss (Pei et al. 2008) */
    double fc_load_cycles;      /* Sum |dP| / (2 P_rated) */
    double fc_starts;           /* starts from off */
    double fc_t_idle_s, fc_t_high_s;
    double bat_wear_pct;        /* capacity loss (Wang et al. 2011) */
    double bat_throughput_Ah;   /* Integral |i_bat| dt */
    double bat_c_rate;          /* charge-weighted mean C-rate */
    size_t samples;
    size_t mode_samples[PM_N_MODES]; /* samples spent in each mode (index mode - 1) */
    size_t mode_switches;
    double wall_ms;
    long cvode_steps;       /* dynamic only */
    long cvode_rhs;
} sim_result;

/*
 * Runs the closed loop over the whole load with the controller parameters
 * 'd->ctrl' (validated here with the initial SoCs: PMO_ERR_RANGE with the
 * field's name) from the initial SoCs 'd->soc_bat_init', 'd->soc_sc_init'.  'on_sample' (may be NULL) sees every sample.  On a plant
 * failure (solver, non-finite state) returns that status with t_s in the
 * message, and every field of '*res' is NaN: the caller treats the run as
 * infeasible.
 */
pmo_status sim_run(const sim_setup *setup, const design *d, plant_fidelity fidelity,
                   sim_workspace *ws, sim_sample_fn on_sample, void *user, sim_result *res,
                   pmo_err *err);

#endif /* PMOPT_SIM_H */
