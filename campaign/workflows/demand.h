/*
 * demand.h -- 'pmopt demand' as a library: the bus load of a
 * configuration's cycle (the backward vehicle) and its statistics, the
 * paper's eq 3-5 and 11: the net energy, the mean power, the energy in a
 * window (default 820 .. 1144 s, the whole cycle when it is shorter), the
 * peak and recuperated power, and the fuel cell's average power of eq 5
 * (mean / (0.98 x 0.92)).
 *
 * Errors: PMO_ERR_PARSE for bad input (config, cycle), PMO_ERR_ARG for a
 * window that ends after the cycle.  Nothing printed.
 */
#ifndef PMOPT_DEMAND_H
#define PMOPT_DEMAND_H

#include <stdbool.h>
#include <stddef.h>

#include "config.h"
#include "pmo_status.h"

typedef struct demand_request {
    const char *config_path;
    const char *const *sets;  /* --set overrides (config.h) */
    size_t n_sets;
    const char *cycle_path;   /* NULL: the config's */
    bool has_window;          /* else the default window */
    double window_t0_s, window_t1_s;
} demand_request;

typedef struct demand_report {
    pmopt_config cfg;         /* as loaded */
    char cycle_name[64];
    double duration_s, energy_net_J, power_mean_W, window_t0_s, window_t1_s, energy_window_J;
    double power_peak_W, energy_regen_J, power_fc_avg_W;
} demand_report;

/* Fills '*out' (large: allocate it). */
pmo_status campaign_demand(const demand_request *rq, demand_report *out, pmo_err *err);

#endif /* PMOPT_DEMAND_H */
