/*
 * simulate.c -- one closed loop with its trace (simulate.h).
 */
#include "simulate.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cfg.h"
#include "mat_io.h"
#include "plot.h"
#include "pmo_io.h"
#include "units.h"

typedef struct trace_writer {
    FILE *fp;
    size_t every;   /* write every n-th sample */
    size_t k;
    const cycle *cyc; /* for the speed column */
    FILE *ctrl;     /* the controller's inputs and requests at every sample, or NULL */
} trace_writer;

/* The header of DIR/controller.csv: the first four columns are the
 * controller FMU's inputs under their variable names (an --input-file for
 * an FMU simulator), then what pm_step returned, then the cycle's speed at
 * the sample's start (the closed-loop FMU's input). */
#define SIMULATE_CTRL_HEADER \
    "t_s,i_board_A,soc_bat,soc_sc,i_fc_A,i_bat_A,i_sc_A,mode,bat_saturated,v_mps\n"

static void trace_sample(const sim_sample *s, void *user)
{
    trace_writer *tw = user;
    if (tw->ctrl != NULL) {
        fprintf(tw->ctrl, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d,%d,%.17g\n", s->t_s,
                s->i_board_A, s->soc_bat_in, s->soc_sc_in, s->i_fc_A, s->i_bat_A, s->i_sc_A,
                s->mode, s->bat_saturated ? 1 : 0, cycle_speed_mps(tw->cyc, s->t_s));
    }
    if (tw->k++ % tw->every != 0) {
        return;
    }
    fprintf(tw->fp, "%.3f,%.4f,%.6g,%.6g,%.6g,%.6g,%.9g,%.9g,%.6g,%.6g,%.6g,%.6g,%.6g,%d\n",
            s->t_s, cycle_speed_mps(tw->cyc, s->t_s), s->i_board_A, s->i_fc_A, s->i_bat_A, s->i_sc_A, s->soc_bat, s->soc_sc, s->u_bus_V,
            s->p_fc_W, s->i_fc_src_A, s->i_bat_src_A, s->i_sc_src_A, s->mode);
}

static const char *const simulate_plot =
    "set terminal pngcairo size 1100,900\nset output 'closed_loop.png'\n"
    "set datafile separator ','\nset grid\nset multiplot layout 3,1\n"
    "set ylabel 'bus current [A]'\n"
    "plot 'trace.csv' using 1:3 with lines title 'I_{board}', '' using 1:4 with lines "
    "title 'I_{fc}', '' using 1:5 with lines title 'I_b', '' using 1:6 with lines title 'I_{sc}'\n"
    "set ylabel 'SoC [-]'\n"
    "plot 'trace.csv' using 1:7 with lines title 'SoC_b', '' using 1:8 with lines title "
    "'SoC_{sc}'\n"
    "set ylabel 'P_{FC} [kW]'\nset xlabel 'time [s]'\n"
    "plot 'trace.csv' using 1:($10/1000) with lines title 'fuel-cell power'\n"
    "unset multiplot\n";

pmo_status campaign_simulate(const simulate_request *rq, simulate_result *out, pmo_err *err)
{
    memset(out, 0, sizeof *out);
    pmopt_config *cfg = &out->cfg;
    pmo_status st = pmopt_config_load_set(rq->config_path, rq->sets, rq->n_sets, cfg, err);
    if (st != PMO_OK) {
        return st;
    }
    pmopt_params_file *pf = &out->pf;
    if ((st = pmopt_params_load_for(rq->params_path, cfg->sim.ts_s, pf, err)) != PMO_OK) {
        return st;
    }
    cycle cyc;
    if ((st = pmopt_config_load_cycle(cfg, rq->cycle_path, &cyc, err)) != PMO_OK) {
        return pmo_as_input_error(st, err);
    }
    veh_demand load;
    if ((st = veh_demand_create(&cfg->veh, &cyc, cfg->sim.ts_s, &load, err)) != PMO_OK) {
        cycle_free(&cyc);
        return pmo_as_input_error(st, err);
    }
    trace_writer tw = {NULL, 1, 0, &cyc, NULL};
    pmo_atomic_file trace, ctrl;
    if (rq->out_dir != NULL) {
        char path[1200], ctrl_path[1200];
        snprintf(path, sizeof path, "%s/trace.csv", rq->out_dir);
        snprintf(ctrl_path, sizeof ctrl_path, "%s/controller.csv", rq->out_dir);
        if ((st = pmo_mkdir(rq->out_dir, err)) != PMO_OK ||
            (st = pmo_atomic_open(&trace, path, err)) != PMO_OK) {
            veh_demand_free(&load);
            cycle_free(&cyc);
            return st;
        }
        if (rq->controller_trace && (st = pmo_atomic_open(&ctrl, ctrl_path, err)) != PMO_OK) {
            pmo_atomic_abort(&trace);
            veh_demand_free(&load);
            cycle_free(&cyc);
            return st;
        }
        if (rq->controller_trace) {
            tw.ctrl = ctrl.fp;
            fputs(SIMULATE_CTRL_HEADER, tw.ctrl);
        }
        tw.fp = trace.fp;
        tw.every = (size_t)fmax(1.0, floor(0.1 / cfg->sim.ts_s + 0.5)); /* 10 Hz trace */
        fprintf(tw.fp, "t_s,v_mps,i_board_A,i_fc_A,i_bat_A,i_sc_A,soc_bat,soc_sc,u_bus_V,p_fc_W,"
                       "i_fc_src_A,i_bat_src_A,i_sc_src_A,mode\n");
    }
    sim_setup setup = {.plant = &cfg->plant, .load = &load, .alpha = cfg->objective.alpha,
                       .beta = cfg->objective.beta, .skip_energy_detail = false, .aging = true,
                       .soc_guard = true};
    sim_workspace ws;
    sim_workspace_init(&ws);
    st = sim_run(&setup, &pf->design, rq->fidelity, &ws, rq->out_dir != NULL ? trace_sample : NULL,
                 &tw, &out->res, err);
    if (st == PMO_OK) {
        out->cb_fidelity = rq->charge_balance ? rq->fidelity : PLANT_FIDELITY_FAST;
        sim_setup lean = setup;
        lean.skip_energy_detail = true;
        lean.aging = false;
        lean.soc_guard = false; /* the balance points are the fit's, not the run's */
        st = charge_balance_run(&lean, &pf->design, out->cb_fidelity, &ws, &out->cb, err);
        out->fuel_sustain_kJ = cb_sustain(&out->cb.fit[CB_FUEL_KJ], out->res.fuel_J / PMO_J_PER_KJ,
                                          out->res.de_store_J / PMO_J_PER_KJ);
        out->fuel_sustain_each_kJ =
            out->cb.have_each
                ? cb_sustain_each(&out->cb.fit_each[CB_FUEL_KJ], out->res.fuel_J / PMO_J_PER_KJ,
                                  out->res.de_bat_J / PMO_J_PER_KJ,
                                  out->res.de_sc_J / PMO_J_PER_KJ)
                : NAN;
    }
    sim_workspace_free(&ws);
    veh_demand_free(&load);
    cycle_free(&cyc);
    if (st != PMO_OK) {
        if (rq->out_dir != NULL) {
            pmo_atomic_abort(&trace);
        }
        if (tw.ctrl != NULL) {
            pmo_atomic_abort(&ctrl);
        }
        char tmp[PMO_ERR_MSG_LEN];
        snprintf(tmp, sizeof tmp, "%s", err != NULL ? err->msg : "");
        return pmo_fail(err, st == PMO_ERR_PARSE || st == PMO_ERR_ARG ? PMO_ERR_SOLVER : st,
                        "simulation failed: %.480s", tmp);
    }
    if (rq->out_dir != NULL) {
        if ((st = pmo_atomic_commit(&trace, err)) != PMO_OK) {
            if (tw.ctrl != NULL) {
                pmo_atomic_abort(&ctrl);
            }
            return st;
        }
        if (tw.ctrl != NULL && (st = pmo_atomic_commit(&ctrl, err)) != PMO_OK) {
            return st;
        }
        static const char *const mats[] = {"trace.csv", "controller.csv"};
        if (rq->mat && (st = mat_write_beside(rq->out_dir, mats, tw.ctrl != NULL ? 2u : 1u,
                                              err)) != PMO_OK) {
            return st;
        }
        pmo_err note;
        pmo_err_clear(&note);
        out->plot_made = pmopt_gnuplot(rq->out_dir, "closed_loop", simulate_plot, &note);
        snprintf(out->plot_note, sizeof out->plot_note, "%s", note.msg);
    }
    return PMO_OK;
}
