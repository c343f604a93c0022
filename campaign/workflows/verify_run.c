/*
 * verify_run.c -- the section-4 checks in order (verify_run.h).
 */
#include "verify_run.h"

#include <stdbool.h>
#include <stdlib.h>

#include "cfg.h"
#include "cycle.h"
#include "plot.h"
#include "pmo_io.h"
#include "verify_demand.h"
#include "verify_dcdc.h"
#include "verify_storage.h"

pmo_status campaign_verify(const verify_request *rq, plant_check_list *list, pmo_err *note,
                           pmo_err *err)
{
    pmopt_config *cfg = malloc(sizeof *cfg);
    if (cfg == NULL) {
        return pmo_fail(err, PMO_ERR_NOMEM, "verify: out of memory");
    }
    pmo_status st = pmopt_config_load_set(rq->config_path, rq->sets, rq->n_sets, cfg, err);
    cycle cyc;
    bool have_cycle = false;
    if (st == PMO_OK) {
        st = pmopt_config_load_cycle(cfg, rq->cycle_path, &cyc, err);
        have_cycle = st == PMO_OK;
    }
    if (st == PMO_OK && cycle_duration_s(&cyc) < NEDC_DEMAND_WINDOW_T1_S) {
        /* the demand checks are the NEDC's (paper eq 3-5, 11) */
        double d_s = cycle_duration_s(&cyc);
        if (rq->cycle_path != NULL) {
            st = pmo_fail(err, PMO_ERR_PARSE,
                          "%s:0: lasts %g s, shorter than the NEDC demand checks' %g .. %g s "
                          "window (expected the NEDC or a cycle of at least %g s)",
                          rq->cycle_path, d_s, NEDC_DEMAND_WINDOW_T0_S, NEDC_DEMAND_WINDOW_T1_S,
                          NEDC_DEMAND_WINDOW_T1_S);
        } else {
            st = pmo_fail(err, PMO_ERR_PARSE,
                          "%s:%zu: [cycle] source lasts %g s, shorter than the NEDC demand "
                          "checks' %g .. %g s window (expected the NEDC or a cycle of at least "
                          "%g s)",
                          cfg->path, cfg_find_line_in_file(cfg->path, "cycle", "source"), d_s,
                          NEDC_DEMAND_WINDOW_T0_S, NEDC_DEMAND_WINDOW_T1_S,
                          NEDC_DEMAND_WINDOW_T1_S);
        }
    }
    if (st == PMO_OK && rq->out_dir != NULL) {
        st = pmo_mkdir(rq->out_dir, err);
    }
    if (st == PMO_OK) {
        st = plant_checks_battery_pulse(&cfg->plant.bat, rq->out_dir, list, err);
    }
    if (st == PMO_OK) {
        st = plant_checks_supercap(&cfg->plant.sc, rq->out_dir, list, err);
    }
    if (st == PMO_OK) {
        st = plant_checks_dcdc_step(&cfg->plant, rq->out_dir, list, err);
    }
    if (st == PMO_OK) {
        st = plant_checks_nedc_demand(&cfg->veh, &cyc, cfg->sim.ts_s, list, err);
    }
    if (st == PMO_OK && rq->out_dir != NULL) {
        pmopt_plot_verify(rq->out_dir, note);
    }
    if (have_cycle) {
        cycle_free(&cyc);
    }
    free(cfg);
    return st;
}
