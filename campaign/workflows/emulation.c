/*
 * emulation.c -- the real-time emulation of a parameter set with its offline
 * reference, statistics, CSV, summary, log and plots (emulation.h).
 */
#include "emulation.h"
#include "mat_io.h"

#include <inttypes.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cfg.h"
#include "config.h"
#include "params_io.h"
#include "plot.h"
#include "pmo_io.h"
#include "pmo_util.h"
#include "rig.h"
#include "sim.h"
#include "units.h"

#define EMULATION_PATH_LEN 1200

/* ---- the log: DIR/emulation.log and the caller's hook ---- */

typedef struct emulation_log {
    FILE *fp;    /* the log file being written (atomic), may be NULL */
    void (*on_log)(const char *line, void *user);
    void *user;
} emulation_log;

static void emulation_log_line(void *user, const char *line)
{
    emulation_log *lg = user;
    if (lg->fp != NULL) {
        fprintf(lg->fp, "%s\n", line);
    }
    if (lg->on_log != NULL) {
        lg->on_log(line, lg->user);
    }
}

#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
static void emulation_logf(emulation_log *lg, const char *fmt, ...)
{
    char line[700];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    emulation_log_line(lg, line);
}

/* ---- the offline reference ---- */

typedef struct emulation_ref {
    double (*sim_A)[EMU_N_CHANNELS]; /* simulated current per channel, rig convention */
    double *j_fc_cum_J;              /* fuel-cell energy up to and including sample k */
    size_t n;
    size_t k;
    const veh_demand *load;
} emulation_ref;

static void emulation_ref_sample(const sim_sample *s, void *user)
{
    emulation_ref *r = user;
    if (r->k >= r->n) {
        return;
    }
    emu_channel_setpoints(s->i_fc_A, s->i_bat_A, s->i_sc_A, s->i_board_A, r->sim_A[r->k]);
    double dt_s = fmin(r->load->ts_s, r->load->duration_s - s->t_s);
    double prev_J = r->k > 0 ? r->j_fc_cum_J[r->k - 1] : 0.0;
    r->j_fc_cum_J[r->k] = prev_J + s->p_fc_W * dt_s;
    r->k++;
}

/* ---- outputs ---- */

/* The plots read the CSV by column name (its header line), not position. */
static const char *const emulation_plot_script =
    "set terminal pngcairo size 1200,1100\nset output 'channels.png'\n"
    "set datafile separator ','\nset datafile columnheaders\nset grid\nset key top right\n"
    "set multiplot layout 4,1 title 'rig channels: > 0 source q supplies, < 0 sink s draws'\n"
    "set ylabel 'q1 fuel cell [A]'\n"
    "plot 'emulation.csv' every 10 using 't_s':'fc_set_A' with lines title 'setpoint', "
    "'' every 10 using 't_s':'fc_meas_A' with lines title 'measured', "
    "'' every 10 using 't_s':'fc_sim_A' with lines dt 2 title 'simulated'\n"
    "set ylabel 'q2-s2 battery [A]'\n"
    "plot 'emulation.csv' every 10 using 't_s':'bat_set_A' with lines title 'setpoint', "
    "'' every 10 using 't_s':'bat_meas_A' with lines title 'measured', "
    "'' every 10 using 't_s':'bat_sim_A' with lines dt 2 title 'simulated'\n"
    "set ylabel 'q3-s3 supercap [A]'\n"
    "plot 'emulation.csv' every 10 using 't_s':'sc_set_A' with lines title 'setpoint', "
    "'' every 10 using 't_s':'sc_meas_A' with lines title 'measured', "
    "'' every 10 using 't_s':'sc_sim_A' with lines dt 2 title 'simulated'\n"
    "set ylabel 'q4-s4 load [A]'\nset xlabel 'time [s]'\n"
    "plot 'emulation.csv' every 10 using 't_s':'load_set_A' with lines title "
    "'setpoint (-I_{board})', '' every 10 using 't_s':'load_meas_A' with lines title 'measured', "
    "'' every 10 using 't_s':'load_sim_A' with lines dt 2 title 'simulated'\n"
    "unset multiplot\n";

/* The lateness plot, with the period (the deadline of a period's work) as a
 * line: a format of ours, filled with the period in us. */
static const char *const emulation_lateness_format =
    "set terminal pngcairo size 1100,600\nset output 'lateness.png'\n"
    "set datafile separator ','\nset datafile columnheaders\nset grid\nset logscale y\n"
    "set key top right\nset ylabel 'wall time after the release [us]'\n"
    "set xlabel 'cycle time [s]'\n"
    "plot 'emulation.csv' using 't_s':(column('late_us') > 0.01 ? column('late_us') : 0.01) "
    "with dots title 'wake-up lateness', "
    "'' using 't_s':'resp_us' with dots title 'end of the period''s work', "
    "%.3f with lines lw 2 title 'deadline (one period, %.1f us)'\n";

static pmo_status emulation_write_csv(const char *dir, const emu_sample *tr, size_t n,
                                      const emulation_ref *ref, pmo_err *err)
{
    char path[EMULATION_PATH_LEN];
    snprintf(path, sizeof path, "%s/emulation.csv", dir);
    pmo_atomic_file f;
    pmo_status st = pmo_atomic_open(&f, path, err);
    if (st != PMO_OK) {
        return st;
    }
    fprintf(f.fp, "t_s,i_board_A");
    for (size_t c = 0; c < EMU_N_CHANNELS; ++c) {
        const char *nm = emu_channel_name((emu_channel_id)c);
        fprintf(f.fp, ",%s_cmd_A,%s_set_A,%s_meas_A,%s_sim_A", nm, nm, nm, nm);
    }
    fprintf(f.fp, ",soc_bat,soc_sc,mode,late_us,resp_us,miss\n");
    for (size_t k = 0; k < n; ++k) {
        const emu_sample *s = &tr[k];
        fprintf(f.fp, "%.2f,%.5g", s->t_s, s->i_board_A);
        for (size_t c = 0; c < EMU_N_CHANNELS; ++c) {
            fprintf(f.fp, ",%.5g,%.5g,%.5g,%.5g", s->cmd_A[c], s->set_A[c], s->meas_A[c],
                    k < ref->k ? ref->sim_A[k][c] : (double)NAN);
        }
        fprintf(f.fp, ",%.7f,%.7f,%d,%.1f,%.1f,%d\n", s->soc_bat, s->soc_sc, s->mode, s->late_us,
                s->resp_us, s->miss ? 1 : 0);
    }
    return pmo_atomic_commit(&f, err);
}

static pmo_status emulation_write_text(const char *dir, const char *name, const char *text,
                                       pmo_err *err)
{
    char path[EMULATION_PATH_LEN];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    pmo_atomic_file f;
    pmo_status st = pmo_atomic_open(&f, path, err);
    if (st != PMO_OK) {
        return st;
    }
    fputs(text, f.fp);
    return pmo_atomic_commit(&f, err);
}

/* Measured against simulated (and against the setpoint) per channel. */
typedef struct emulation_dev {
    double i_dev_rms_A[EMU_N_CHANNELS]; /* measured - simulated */
    double e_dev_kJ[EMU_N_CHANNELS];    /* bus energy: measured - simulated */
    double track_rms_A[EMU_N_CHANNELS]; /* measured - setpoint */
    double i_dev_rms_all_A;
} emulation_dev;

static void emulation_deviation(const emu_sample *tr, size_t n, const emulation_ref *ref,
                                const veh_demand *load, double u_bus_V, emulation_dev *d)
{
    double sum_all_A2 = 0.0;
    size_t cnt_all = 0;
    for (size_t c = 0; c < EMU_N_CHANNELS; ++c) {
        double sum_A2 = 0.0;
        double trk_A2 = 0.0;
        double e_meas_J = 0.0;
        double e_sim_J = 0.0;
        size_t cnt = 0;
        for (size_t k = 0; k < n && k < ref->k; ++k) {
            double m_A = tr[k].meas_A[c];
            if (!isfinite(m_A)) {
                continue;
            }
            double dt_s = fmin(load->ts_s, load->duration_s - tr[k].t_s);
            double dv_A = m_A - ref->sim_A[k][c];
            double dt_A = m_A - tr[k].set_A[c];
            sum_A2 += dv_A * dv_A;
            trk_A2 += dt_A * dt_A;
            e_meas_J += u_bus_V * m_A * dt_s;
            e_sim_J += u_bus_V * ref->sim_A[k][c] * dt_s;
            ++cnt;
        }
        d->i_dev_rms_A[c] = cnt > 0 ? sqrt(sum_A2 / (double)cnt) : (double)NAN;
        d->track_rms_A[c] = cnt > 0 ? sqrt(trk_A2 / (double)cnt) : (double)NAN;
        d->e_dev_kJ[c] = cnt > 0 ? (e_meas_J - e_sim_J) / PMO_J_PER_KJ : (double)NAN;
        sum_all_A2 += sum_A2;
        cnt_all += cnt;
    }
    d->i_dev_rms_all_A = cnt_all > 0 ? sqrt(sum_all_A2 / (double)cnt_all) : (double)NAN;
}

/* The summary text; a full buffer truncates it (8 KiB holds the ~70 lines). */
typedef struct emulation_text {
    char *buf;
    size_t cap, len;
} emulation_text;

#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
static void emulation_put(emulation_text *t, const char *fmt, ...)
{
    if (t->len >= t->cap) {
        return;
    }
    va_list ap;
    va_start(ap, fmt);
    int w = vsnprintf(t->buf + t->len, t->cap - t->len, fmt, ap);
    va_end(ap);
    if (w > 0) {
        t->len += (size_t)w;
        if (t->len > t->cap - 1) {
            t->len = t->cap - 1;
        }
    }
}

/* Everything but the line end of a message: the summary is one line per key. */
static void emulation_put_text(emulation_text *t, const char *key, const char *value)
{
    size_t n = strcspn(value, "\r\n");
    emulation_put(t, "%s=%.*s\n", key, (int)n, value);
}

typedef struct emulation_info {
    const pmopt_config *cfg;
    const pmopt_params_file *pf;
    const emu_rig *rig;
    double speed;
    double spin_us;
    double soc_bat_init, soc_sc_init;
    const veh_demand *load;
    const sim_result *sim;
    const emulation_ref *ref;
    const emu_result *res;
    const emulation_dev *dev;
    const char *reason;
} emulation_info;

static const char *emulation_off_state(const emu_channel_cfg *cfg, const emu_channel_stats *cs)
{
    if (!cfg->enabled) {
        return "disabled";
    }
    if (cs->off_confirmed) {
        return "confirmed";
    }
    if (cs->off_sent) {
        return "sent";
    }
    return cs->output_on ? "unknown (connection lost)" : "never on";
}

static void emulation_summary(const emulation_info *in, emulation_text *t)
{
    const emu_result *r = in->res;
    const sim_result *sim = in->sim;
    bool completed = r->stop == EMU_STOP_NONE;
    emulation_put(t, "status=%s\nstop=%s\n", completed ? "completed" : "stopped",
                  emu_stop_name(r->stop));
    emulation_put_text(t, "reason", in->reason);
    emulation_put(t, "config=%s\nconfig_hash=%016" PRIx64 "\n", in->cfg->meta.name,
                  in->cfg->content_hash);
    for (size_t k = 0; k < in->cfg->n_sets; ++k) {
        emulation_put(t, "set=%s\n", in->cfg->sets[k]);
    }
    emulation_put_text(t, "params", in->pf->provenance);
    emulation_put_text(t, "rig", in->rig->loopback ? "built-in loopback" : in->rig->path);
    emulation_put(t, "speed=%g\nts_s=%g\nrig_period_s=%g\nclosed_loop=%s\nspin_us=%g\n",
                  in->speed, in->load->ts_s, in->rig->rig_period_s,
                  in->rig->closed_loop ? "yes" : "no", in->spin_us);
    emulation_put(t, "samples=%zu\nsamples_planned=%zu\nwall_s=%.3f\n", r->samples, in->load->n,
                  r->wall_s);
    double fuel_kJ = r->h2_kg * PMO_H2_LHV_JPKG / PMO_J_PER_KJ;
    emulation_put(t, "j_fc_kJ=%.6f\nh2_g=%.6f\nfuel_kJ=%.6f\n", r->j_fc_J / PMO_J_PER_KJ,
                  r->h2_kg * 1e3, fuel_kJ);
    emulation_put(t, "dsoc_bat=%.9f\ndsoc_sc=%.9f\nunmet_kJ=%.6f\n",
                  r->soc_bat_end - in->soc_bat_init, r->soc_sc_end - in->soc_sc_init,
                  r->e_unmet_J / PMO_J_PER_KJ);
    /* the offline simulation over the same samples */
    double sim_j_J = (double)NAN;
    if (completed) {
        sim_j_J = sim->j_fc_J;
    } else if (r->samples > 0 && r->samples <= in->ref->k) {
        sim_j_J = in->ref->j_fc_cum_J[r->samples - 1];
    }
    double sim_fuel_kJ = completed ? sim->h2_kg * PMO_H2_LHV_JPKG / PMO_J_PER_KJ : (double)NAN;
    emulation_put(t, "sim_j_fc_kJ=%.6f\nsim_fuel_kJ=%.6f\n", sim_j_J / PMO_J_PER_KJ, sim_fuel_kJ);
    emulation_put(t, "j_fc_dev_frac=%.6g\nfuel_dev_frac=%.6g\n",
                  sim_j_J != 0.0 ? (r->j_fc_J - sim_j_J) / sim_j_J : (double)NAN,
                  sim_fuel_kJ != 0.0 ? (fuel_kJ - sim_fuel_kJ) / sim_fuel_kJ : (double)NAN);
    emulation_put(t, "period_us=%.1f\ndeadline_misses=%zu\n", in->load->ts_s / in->speed * 1e6,
                  r->deadline_misses);
    emulation_put(t, "lateness_p50_us=%.1f\nlateness_p99_us=%.1f\nlateness_max_us=%.1f\n",
                  r->lateness_p50_us, r->lateness_p99_us, r->lateness_max_us);
    emulation_put(t, "response_p50_us=%.1f\nresponse_p99_us=%.1f\nresponse_max_us=%.1f\n",
                  r->response_p50_us, r->response_p99_us, r->response_max_us);
    emulation_put(t, "rtt_p50_us=%.1f\nrtt_p99_us=%.1f\nrtt_max_us=%.1f\nrtt_samples=%zu\n",
                  r->rtt_p50_us, r->rtt_p99_us, r->rtt_max_us, r->rtt_count);
    emulation_put(t, "i_dev_rms_A=%.6g\n", in->dev->i_dev_rms_all_A);
    for (size_t c = 0; c < EMU_N_CHANNELS; ++c) {
        const char *nm = emu_channel_name((emu_channel_id)c);
        const emu_channel_stats *cs = &r->ch[c];
        emulation_put(t, "%s_i_dev_rms_A=%.6g\n%s_e_dev_kJ=%.6g\n%s_track_rms_A=%.6g\n", nm,
                      in->dev->i_dev_rms_A[c], nm, in->dev->e_dev_kJ[c], nm,
                      in->dev->track_rms_A[c]);
        emulation_put(t, "%s_updates=%zu\n%s_meas_replies=%zu\n%s_meas_skipped=%zu\n"
                         "%s_limited=%zu\n",
                      nm, cs->updates, nm, cs->meas_replies, nm, cs->meas_skipped, nm,
                      cs->limited);
        emulation_put(t, "%s_off=%s\n", nm, emulation_off_state(&in->rig->ch[c], cs));
        emulation_put(t, "%s_idn=%.*s\n", nm, (int)strcspn(cs->idn, "\r\n"), cs->idn);
    }
    emulation_put(t, "outputs_on=%s\nall_off=%s\n", r->outputs_on ? "yes" : "no",
                  r->all_off ? "yes" : "no");
    emulation_put(t, "sched_fifo=%s\nmlockall=%s\n", r->rt.sched_note, r->rt.mlock_note);
}

/* The name of the signal whose number '*stop' holds. */
static const char *emulation_signal_name(int sig)
{
    switch (sig) {
    case SIGINT:
        return "SIGINT";
    case SIGTERM:
        return "SIGTERM";
    default:
        return "a signal";
    }
}

/* ---- inputs ---- */

/* A failure while loading the inputs is bad input (PMO_ERR_PARSE unless it
 * is PMO_ERR_ARG already), except for memory. */
static pmo_status emulation_bad_input(pmo_status st, pmo_err *err)
{
    if (st == PMO_OK || st == PMO_ERR_NOMEM || st == PMO_ERR_ARG || st == PMO_ERR_PARSE) {
        return st;
    }
    if (err != NULL) {
        err->code = PMO_ERR_PARSE;
    }
    return PMO_ERR_PARSE;
}

/* Config, parameter set, rig, cycle and load: everything checked before
 * anything is written.  On success free 'load' with veh_demand_free. */
static pmo_status emulation_load_inputs(const emulation_request *rq, pmopt_config *cfg,
                                        pmopt_params_file *pf, emu_rig *rig, veh_demand *load,
                                        pmo_err *err)
{
    if (rq->config_path == NULL || rq->out_dir == NULL) {
        return pmo_fail(err, PMO_ERR_ARG, "emulation: %s missing (expected a path)",
                        rq->config_path == NULL ? "the config" : "the output directory");
    }
    if (!(rq->speed > 0.0) || !isfinite(rq->speed)) {
        return pmo_fail(err, PMO_ERR_ARG, "--speed: %g (expected > 0)", rq->speed);
    }
    pmo_status st = pmopt_config_load_set(rq->config_path, rq->sets, rq->n_sets, cfg, err);
    if (st != PMO_OK) {
        return emulation_bad_input(st, err);
    }
    if ((st = pmopt_params_load_for(rq->params_path, cfg->sim.ts_s, pf, err)) != PMO_OK) {
        return emulation_bad_input(st, err);
    }
    if (rq->rig_path != NULL) {
        if ((st = emu_rig_load(rq->rig_path, false, rig, err)) != PMO_OK) {
            return emulation_bad_input(st, err);
        }
    } else {
        emu_rig_defaults(rig);
    }
    if ((st = emu_rig_check_period(rig, cfg->sim.ts_s, NULL, err)) != PMO_OK) {
        return emulation_bad_input(st, err);
    }
    double period_us = cfg->sim.ts_s / rq->speed * 1e6;
    if (!(rq->spin_us >= 0.0 && rq->spin_us < period_us)) {
        return pmo_fail(err, PMO_ERR_ARG,
                        "--spin-us: %g out of range (expected 0 .. below the period, %g us at "
                        "--speed %g)",
                        rq->spin_us, period_us, rq->speed);
    }
    cycle cyc;
    if ((st = pmopt_config_load_cycle(cfg, rq->cycle_path, &cyc, err)) != PMO_OK) {
        return emulation_bad_input(st, err);
    }
    st = veh_demand_create(&cfg->veh, &cyc, cfg->sim.ts_s, load, err);
    cycle_free(&cyc);
    if (st != PMO_OK) {
        return emulation_bad_input(st, err);
    }
    if (rq->duration_s > 0.0) {
        if (rq->duration_s > load->duration_s + 1e-9 || rq->duration_s < load->ts_s) {
            st = pmo_fail(err, PMO_ERR_ARG,
                          "--duration: %g out of range (expected %g .. %g, the cycle's duration "
                          "in s)",
                          rq->duration_s, load->ts_s, load->duration_s);
            veh_demand_free(load);
            return st;
        }
        /* the first samples only: the arrays stay, their used length shrinks */
        size_t n = veh_demand_n_samples(rq->duration_s, load->ts_s);
        if (n < load->n) {
            load->n = n;
            load->duration_s = rq->duration_s;
        }
    }
    return PMO_OK;
}

/* ---- the run ---- */

/* A write after the loop that failed: never taken for bad input. */
static pmo_status emulation_write_failure(pmo_status st, pmo_err *err)
{
    if (st == PMO_ERR_ARG || st == PMO_ERR_PARSE) {
        st = PMO_ERR_IO;
        if (err != NULL) {
            err->code = st;
        }
    }
    return st;
}

pmo_status campaign_emulate(const emulation_request *rq, emulation_outcome *out, pmo_err *err)
{
    memset(out, 0, sizeof *out);
    pmopt_config *cfg = malloc(sizeof *cfg);
    if (cfg == NULL) {
        return pmo_fail(err, PMO_ERR_NOMEM, "out of memory (the configuration)");
    }
    pmopt_params_file pf;
    emu_rig rig;
    veh_demand load;
    pmo_status st = emulation_load_inputs(rq, cfg, &pf, &rig, &load, err);
    if (st != PMO_OK) {
        free(cfg);
        return st;
    }
    /* the initial SoCs: the parameter file's [init] values (the design's
     * operating point, campaign/design.h) */
    double soc_bat_init = pf.design.soc_bat_init;
    double soc_sc_init = pf.design.soc_sc_init;

    emu_sample *trace = calloc(load.n, sizeof *trace);
    emulation_ref ref = {NULL, NULL, load.n, 0, &load};
    ref.sim_A = calloc(load.n, sizeof *ref.sim_A);
    ref.j_fc_cum_J = calloc(load.n, sizeof *ref.j_fc_cum_J);
    emulation_log lg = {NULL, rq->on_log, rq->user};
    pmo_atomic_file logf;
    bool log_open = false;
    if (trace == NULL || ref.sim_A == NULL || ref.j_fc_cum_J == NULL) {
        st = pmo_fail(err, PMO_ERR_NOMEM, "out of memory (%zu samples)", load.n);
        goto done;
    }
    /* the offline reference: 'pmopt simulate' of the same set and samples */
    sim_setup setup = {.plant = &cfg->plant, .load = &load, .alpha = cfg->objective.alpha,
                       .beta = cfg->objective.beta, .skip_energy_detail = false};
    sim_workspace ws;
    sim_workspace_init(&ws);
    sim_result sim;
    st = sim_run(&setup, &pf.design, PLANT_FIDELITY_FAST, &ws, emulation_ref_sample, &ref, &sim,
                 err);
    sim_workspace_free(&ws);
    if (st != PMO_OK) {
        st = pmo_fail(err, st == PMO_ERR_PARSE || st == PMO_ERR_ARG ? PMO_ERR_SOLVER : st,
                      "the offline simulation failed: %s", err != NULL ? err->msg : "");
        goto done;
    }
    char path[EMULATION_PATH_LEN];
    snprintf(path, sizeof path, "%s/emulation.log", rq->out_dir);
    if ((st = pmo_mkdir(rq->out_dir, err)) != PMO_OK ||
        (st = pmo_atomic_open(&logf, path, err)) != PMO_OK) {
        goto done;
    }
    log_open = true;
    lg.fp = logf.fp;
    emulation_logf(&lg, "config %s, params %s, rig %s, speed %g, %zu samples of %g s", cfg->path,
                   pf.provenance, rig.loopback ? "built-in loopback" : rig.path, rq->speed,
                   load.n, load.ts_s);
    if (rq->on_start != NULL) {
        rq->on_start(rq->user);
    }

    emu_setup su = {.plant = &cfg->plant,
                    .load = &load,
                    .ctrl = &pf.design.ctrl,
                    .soc_bat_init = soc_bat_init,
                    .soc_sc_init = soc_sc_init,
                    .rig = &rig,
                    .speed = rq->speed,
                    .spin_s = rq->spin_us * 1e-6,
                    .rt_priority = (int)rq->rt_priority,
                    .lock_memory = rq->lock_memory,
                    .stop = rq->stop,
                    .log = emulation_log_line,
                    .log_user = &lg,
                    .progress_period_s = rq->progress_period_s,
                    .trace = trace,
                    .trace_cap = load.n};
    emu_result *res = &out->res;
    pmo_err run_err;
    pmo_err_clear(&run_err);
    st = emu_run(&su, res, &run_err);
    out->ran = true;
    if (res->stop == EMU_STOP_NONE && st == PMO_OK) {
        snprintf(out->reason, sizeof out->reason, "completed");
    } else if (res->stop == EMU_STOP_SIGNAL) {
        snprintf(out->reason, sizeof out->reason, "stopped by %s",
                 emulation_signal_name(rq->stop != NULL ? (int)*rq->stop : 0));
    } else {
        snprintf(out->reason, sizeof out->reason, "%s",
                 run_err.msg[0] != '\0' ? run_err.msg : pmo_status_str(st));
    }
    out->completed = res->stop == EMU_STOP_NONE && st == PMO_OK;
    if (!out->completed) {
        emulation_logf(&lg, "run stopped (%s): %s; %s", emu_stop_name(res->stop), out->reason,
                       res->all_off ? "every output that was on is zeroed and off"
                                    : "an output could not be switched off (connection lost)");
    }
    emulation_dev dev;
    emulation_deviation(trace, res->samples, &ref, &load, cfg->plant.u_bus_ref_V, &dev);
    emulation_info info = {cfg,   &pf,  &rig, rq->speed, rq->spin_us, soc_bat_init, soc_sc_init,
                           &load, &sim, &ref, res,       &dev,        out->reason};
    emulation_text summary = {out->summary, sizeof out->summary, 0};
    out->summary[0] = '\0';
    emulation_summary(&info, &summary);

    /* the outputs: every one is tried; the first failure is the status */
    pmo_status wst = emulation_write_csv(rq->out_dir, trace, res->samples, &ref, err);
    if (wst == PMO_OK) {
        wst = emulation_write_text(rq->out_dir, "summary.txt", out->summary, err);
    }
    static const char *const emu_csvs[] = {"emulation.csv"};
    if (wst == PMO_OK && rq->mat) {
        wst = mat_write_beside(rq->out_dir, emu_csvs, 1u, err);
    }
    st = emulation_write_failure(wst, err);
    log_open = false;
    pmo_err log_err;
    pmo_err_clear(&log_err);
    pmo_status lst = pmo_atomic_commit(&logf, &log_err);
    if (lst != PMO_OK && st == PMO_OK) {
        st = emulation_write_failure(lst, &log_err);
        if (err != NULL) {
            *err = log_err;
        }
    }
    out->plot_made = false;
    if (wst == PMO_OK && res->samples > 0) {
        pmo_err note;
        pmo_err_clear(&note);
        bool made = pmopt_gnuplot(rq->out_dir, "channels", emulation_plot_script, &note);
        char lateness_script[1024];
        double period_us = load.ts_s / rq->speed * 1e6;
        snprintf(lateness_script, sizeof lateness_script, emulation_lateness_format, period_us,
                 period_us);
        made = pmopt_gnuplot(rq->out_dir, "lateness", lateness_script, &note) && made;
        out->plot_made = made;
        snprintf(out->plot_note, sizeof out->plot_note, "%s", made ? "" : note.msg);
    }
done:
    if (log_open) {
        pmo_atomic_abort(&logf);
    }
    free(trace);
    free(ref.sim_A);
    free(ref.j_fc_cum_J);
    veh_demand_free(&load);
    free(cfg);
    return st;
}
