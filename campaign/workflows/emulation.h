/*
 * emulation.h -- the real-time emulation of a parameter set as a run of the
 * workflow ('pmopt emulate'): the controller and the fast plant in real time
 * against programmable sources and sinks (emulate/emulate.h; Moulik &
 * Soeffker, Energies 2016, sections 5 and 7, figs 14, 15, 20b), compared with
 * the offline closed loop of the same set over the same samples.
 *
 * Steps: the config (with --set overrides, config.h), the parameter set (a
 * file, or the built-in non-optimal set, with the file's [init] SoCs as the
 * initial ones), the rig (a rig file, or the built-in loopback instruments,
 * in-process), the cycle and the load (its first duration_s seconds), all
 * checked before anything is written; then the offline simulation (the
 * closed loop of 'pmopt simulate', fast fidelity); then DIR/emulation.log is
 * opened, on_start is called and the loop runs (emu_run); then DIR gets
 *   emulation.csv    every sample: t_s, i_board_A, per channel CH_cmd_A,
 *                    CH_set_A, CH_meas_A, CH_sim_A (rig sign convention,
 *                    rig.h), soc_bat, soc_sc, mode, late_us, resp_us, miss
 *   summary.txt      the key=value lines of outcome->summary: status, stop,
 *                    reason, provenance (with a set=SECTION.KEY=VALUE line per
 *                    override after config_hash), energies, the deviation from the
 *                    offline simulation (j_fc_dev_frac, per channel
 *                    CH_i_dev_rms_A, CH_e_dev_kJ, CH_track_rms_A), deadline
 *                    misses, lateness, response and round-trip percentiles,
 *                    per channel traffic and switch-off state, the real-time
 *                    settings obtained
 *   emulation.log    every log line of the run (also given to on_log)
 *   channels.{gp,png}, lateness.{gp,png}  commanded, measured and simulated
 *                    current per channel; the wake-up lateness and the end
 *                    of each period's work against the deadline
 * Every file is written to a temporary name and renamed (pmo_io.h).
 *
 * Stop: '*stop' (the caller's flag, e.g. set by its SIGINT/SIGTERM handler)
 * nonzero ends the loop safely (emulate.h); its value is taken for the
 * signal's number to name it in the reason ("stopped by SIGTERM").
 *
 * Returns PMO_OK when the loop ran and every output was written, whether the
 * run completed or was stopped (outcome->completed).  Errors: PMO_ERR_PARSE /
 * PMO_ERR_ARG for bad input, nothing written ("FILE:LINE: ..." for the config,
 * an override, the parameter file, the rig file, the cycle; "--duration: ...",
 * "--spin-us: ..." for the options; an output directory that cannot be
 * created); PMO_ERR_NOMEM, or the offline simulation's failure (never
 * PARSE/ARG), before the loop: outcome->ran false, nothing but possibly the
 * directory written; after the loop, PMO_ERR_IO (or the write's own code,
 * never PARSE/ARG) for an output that could not be written: outcome->ran
 * true, the summary valid, the other outputs written as far as they could.
 * Nothing here prints.  Thread: the caller's (the loop runs in it).
 */
#ifndef PMOPT_EMULATION_H
#define PMOPT_EMULATION_H

#include <signal.h>
#include <stdbool.h>
#include <stddef.h>

#include "emulate.h"
#include "pmo_status.h"

typedef struct emulation_request {
    const char *config_path;   /* required */
    const char *params_path;   /* NULL: the built-in non-optimal set */
    const char *rig_path;      /* NULL: the built-in loopback rig */
    const char *cycle_path;    /* NULL: the config's cycle; else used as is, without idle lead */
    const char *out_dir;       /* required */
    const char *const *sets;   /* --set overrides of the config (config.h), n_sets of them */
    size_t n_sets;
    double speed;              /* times faster than real time, 0.01 .. 1000 */
    double duration_s;         /* run the first duration_s of the cycle; 0: all of it */
    double spin_us;            /* busy-waited before each release (emulate.h), below the period */
    size_t rt_priority;        /* SCHED_FIFO priority to try, 0: none */
    bool lock_memory;          /* try mlockall */
    double progress_period_s;  /* cycle time between progress lines; 0: none */
    bool mat;                  /* also DIR/emulation.mat (mat_io.h) */
    volatile sig_atomic_t *stop; /* nonzero: stop safely (may be NULL) */
    /* every line of the log, without a newline, as it is written to
     * DIR/emulation.log (may be NULL) */
    void (*on_log)(const char *line, void *user);
    /* once the inputs are loaded, the offline simulation is done and the log
     * is open, just before the rig is connected (may be NULL): where a
     * program installs the handlers that set '*stop' */
    void (*on_start)(void *user);
    void *user;
} emulation_request;

#define EMULATION_SUMMARY_LEN 8192

typedef struct emulation_outcome {
    bool ran;                  /* the loop ran: res, reason and summary are valid */
    bool completed;            /* the whole load was run */
    emu_result res;
    char reason[PMO_ERR_MSG_LEN + 64]; /* "completed", "stopped by SIGINT", or why it stopped */
    char summary[EMULATION_SUMMARY_LEN]; /* DIR/summary.txt */
    bool plot_made;            /* both plots made */
    char plot_note[PMO_ERR_MSG_LEN];   /* why not, when a plot was tried and failed */
} emulation_outcome;

/* Runs the emulation of 'rq' into '*out' (zeroed first; see above). */
pmo_status campaign_emulate(const emulation_request *rq, emulation_outcome *out, pmo_err *err);

#endif /* PMOPT_EMULATION_H */
