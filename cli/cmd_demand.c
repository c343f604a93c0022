/*
 * cmd_demand.c -- 'pmopt demand CONFIG [--cycle FILE.csv] [--window T0:T1]
 * [--set SECTION.KEY=VALUE]...':
 * the bus load of the configured drive cycle (backward vehicle model,
 * plant/vehicle.h), printed as key=value lines: duration, net energy at the
 * DC bus (paper eq 3), mean power (eq 4), energy in a window (eq 11, default
 * 820-1144 s), peak power, regenerated energy, and the fuel-cell mean power
 * of the sizing rule eq 5 (mean / (eta_DCDC 0.98 * eta_FC 0.92)).
 * Bad input: one line "FILE:LINE: ..." on stderr, exit 2, nothing on stdout.
 */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli_common.h"
#include "cli_util.h"
#include "cmds.h"
#include "demand.h"
#include "units.h"

typedef struct demand_args {
    demand_request rq;
    double window_s[2]; /* --window T0:T1 */
    pmopt_cli_list sets;
} demand_args;

static const pmopt_cli_option demand_table[] = {
    PMOPT_CLI_CONFIG_ARG(demand_args, rq.config_path),
    PMOPT_CLI_CYCLE_OPTION(demand_args, rq.cycle_path),
    {.name = "--window", .arg = "T0:T1", .type = PMOPT_OPT_RANGE, .flags = PMOPT_OPT_GIVEN,
     .offset = offsetof(demand_args, window_s),
     .given_offset = offsetof(demand_args, rq.has_window), .lo = 0.0, .hi = 1e9,
     .default_text = "820:1144, or the whole cycle when it is shorter than 1144 s",
     .help = "the window of energy_window_kJ [s] (paper eq 11)"},
    PMOPT_CLI_SET_OPTION(demand_args, sets),
};

static int demand_run(void *p)
{
    demand_args *a = p;
    demand_request rq = a->rq;
    rq.sets = a->sets.v;
    rq.n_sets = a->sets.n;
    rq.window_t0_s = a->window_s[0];
    rq.window_t1_s = a->window_s[1];
    pmo_err err;
    pmo_err_clear(&err);
    demand_report *r = malloc(sizeof *r);
    if (r == NULL) {
        fprintf(stderr, "pmopt demand: out of memory\n");
        return PMOPT_EXIT_FAIL;
    }
    pmo_status st = campaign_demand(&rq, r, &err);
    if (st == PMO_ERR_ARG && rq.has_window) {
        free(r);
        return pmopt_cli_usage_error("demand", "%s", err.msg);
    }
    if (st != PMO_OK) {
        free(r);
        return pmopt_cli_fail("demand", st, &err);
    }
    printf("config=%s\n", r->cfg.meta.name);
    printf("config_hash=%016" PRIx64 "\n", r->cfg.content_hash);
    for (size_t k = 0; k < r->cfg.n_sets; ++k) {
        printf("set=%s\n", r->cfg.sets[k]);
    }
    printf("cycle=%s\n", r->cycle_name);
    printf("ts_s=%.9g\n", r->cfg.sim.ts_s);
    printf("duration_s=%.9g\n", r->duration_s);
    printf("energy_net_kJ=%.9g\n", r->energy_net_J / PMO_J_PER_KJ);
    printf("power_mean_kW=%.9g\n", r->power_mean_W / PMO_W_PER_KW);
    printf("window_t0_s=%.9g\n", r->window_t0_s);
    printf("window_t1_s=%.9g\n", r->window_t1_s);
    printf("energy_window_kJ=%.9g\n", r->energy_window_J / PMO_J_PER_KJ);
    printf("power_peak_kW=%.9g\n", r->power_peak_W / PMO_W_PER_KW);
    printf("energy_regen_kJ=%.9g\n", r->energy_regen_J / PMO_J_PER_KJ);
    printf("power_fc_avg_kW=%.9g\n", r->power_fc_avg_W / PMO_W_PER_KW);
    free(r);
    if (fflush(stdout) != 0 || ferror(stdout)) {
        fprintf(stderr, "pmopt demand: cannot write the output\n");
        return PMOPT_EXIT_FAIL;
    }
    return PMOPT_EXIT_OK;
}

const pmopt_cli_command pmopt_cmd_demand = {
    .name = "demand",
    .summary = "bus load of a drive cycle: energy, mean and peak power",
    PMOPT_CLI_TABLE(demand_table),
    .description = "The bus load of the drive cycle in CONFIG (or FILE.csv, used as is), sampled "
                   "at [sim] ts_s, from the backward vehicle model.",
    .output = "Prints key=value lines:\n\n"
              "  config, cycle, ts_s, config_hash  provenance\n"
              "  set                  each --set override of CONFIG\n"
              "  duration_s           cycle duration\n"
              "  energy_net_kJ        net energy at the DC bus (traction/eta - braking*eta)\n"
              "  power_mean_kW        energy_net / duration\n"
              "  window_t0_s, window_t1_s  the window\n"
              "  energy_window_kJ     net bus energy inside the window\n"
              "  power_peak_kW        largest bus power\n"
              "  energy_regen_kJ      energy returned to the bus while braking\n"
              "  power_fc_avg_kW      eq 5: power_mean / (0.98 * 0.92)",
    .exit_status = "0 ok, 1 the output could not be written, 2 bad input (one line on stderr).",
    .args_size = sizeof(demand_args),
    .run = demand_run,
};
