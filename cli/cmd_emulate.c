/*
 * cmd_emulate.c -- 'pmopt emulate CONFIG [--params FILE] [--rig RIG.ini]
 * [--speed X] [--duration S] --out DIR': the option table of an
 * emulation_request,
 * campaign_emulate (campaign/workflows/emulation.h: the controller and the fast plant
 * in real time against programmable sources and sinks, the offline
 * reference, DIR/emulation.csv, summary.txt, emulation.log and the plots),
 * the log lines on stderr (unless --quiet), the summary's key=value lines on
 * stdout, and the process's SIGINT/SIGTERM handlers, which ask the loop to
 * stop safely.
 *
 * Exit status: 0 the run completed; 1 it was stopped (signal, deadline
 * budget, lost connection, channel error), with every output zeroed and
 * switched off as far as the connections allowed, or an output could not be
 * written; 2 bad input, nothing written.
 */
#define _POSIX_C_SOURCE 200809L
#include <signal.h>
#include <stdio.h>
#include <string.h>

#include "cli_common.h"
#include "cli_util.h"
#include "cmds.h"
#include "emulation.h"

#define EMULATE_DEFAULT_PRIORITY 50
#define EMULATE_PROGRESS_S 60.0

/* Set by the signal handler (to the signal's number), read by the loop
 * through emulation_request.stop. */
static volatile sig_atomic_t emulate_stop_signal = 0;

static void emulate_on_signal(int sig)
{
    emulate_stop_signal = sig;
}

/* emulation_request.on_start: the handlers, installed once the inputs are
 * loaded (until then a signal ends the process, with nothing written). */
static void emulate_install_signals(void *user)
{
    (void)user;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = emulate_on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
}

/* emulation_request.on_log: the log lines on stderr unless quiet. */
static void emulate_log_line(const char *line, void *user)
{
    const bool *quiet = user;
    if (!*quiet) {
        fprintf(stderr, "pmopt emulate: %s\n", line);
    }
}

typedef struct emulate_args {
    emulation_request rq;
    pmopt_cli_list sets; /* --set overrides of CONFIG */
    bool quiet;
    const char *format;
} emulate_args;

static void emulate_init(void *p)
{
    emulate_args *a = p;
    a->rq.speed = 1.0;
    a->rq.rt_priority = EMULATE_DEFAULT_PRIORITY;
    a->rq.lock_memory = true;
}

static const pmopt_cli_option emulate_table[] = {
    PMOPT_CLI_CONFIG_ARG(emulate_args, rq.config_path),
    {.name = "--out", .arg = "DIR", .type = PMOPT_OPT_PATH, .flags = PMOPT_OPT_REQUIRED,
     .offset = offsetof(emulate_args, rq.out_dir),
     .help = "the output directory: emulation.csv, summary.txt, emulation.log, plots"},
    {.name = "--params", .arg = "FILE.ini", .type = PMOPT_OPT_PATH,
     .offset = offsetof(emulate_args, rq.params_path),
     .default_text = "the built-in non-optimal set", .help = "the controller parameter file"},
    {.name = "--rig", .arg = "RIG.ini", .type = PMOPT_OPT_PATH,
     .offset = offsetof(emulate_args, rq.rig_path),
     .default_text = "built-in loopback instruments, in-process",
     .help = "the instruments: hosts, ports, SCPI templates, limits, loop settings"},
    {.name = "--speed", .arg = "X", .type = PMOPT_OPT_DOUBLE, .flags = PMOPT_OPT_DEFAULT,
     .offset = offsetof(emulate_args, rq.speed), .lo = 0.01, .hi = 1000.0,
     .help = "X times faster than real time"},
    {.name = "--duration", .arg = "S", .type = PMOPT_OPT_DOUBLE,
     .offset = offsetof(emulate_args, rq.duration_s), .lo = 1e-3, .hi = 1e7,
     .default_text = "the whole cycle", .help = "run the first S seconds of the cycle"},
    PMOPT_CLI_CYCLE_OPTION(emulate_args, rq.cycle_path),
    {.name = "--rt-priority", .arg = "N", .type = PMOPT_OPT_SIZE, .flags = PMOPT_OPT_DEFAULT,
     .offset = offsetof(emulate_args, rq.rt_priority), .max = 99,
     .help = "the SCHED_FIFO priority to try, 0 for none"},
    {.name = "--spin-us", .arg = "N", .type = PMOPT_OPT_DOUBLE, .flags = PMOPT_OPT_DEFAULT,
     .offset = offsetof(emulate_args, rq.spin_us), .lo = 0.0, .hi = 1e7,
     .help = "busy-wait the last N us before each period instead of sleeping (hides the wake-up "
             "latency; costs N/period of a CPU)"},
    {.name = "--no-mlock", .type = PMOPT_OPT_FLAG_OFF,
     .offset = offsetof(emulate_args, rq.lock_memory), .help = "do not lock memory (mlockall)"},
    {.name = "--quiet", .type = PMOPT_OPT_FLAG, .offset = offsetof(emulate_args, quiet),
     .help = "no log lines on stderr (DIR/emulation.log keeps them)"},
    PMOPT_CLI_SET_OPTION(emulate_args, sets),
    PMOPT_CLI_FORMAT_OPTION(emulate_args, format),
};

static int emulate_run(void *p)
{
    emulate_args *a = p;
    emulation_request rq = a->rq;
    rq.sets = a->sets.v;
    rq.n_sets = a->sets.n;
    rq.progress_period_s = a->quiet ? 0.0 : EMULATE_PROGRESS_S;
    rq.mat = PMOPT_CLI_WANTS_MAT(a->format);
    rq.stop = &emulate_stop_signal;
    rq.on_log = emulate_log_line;
    rq.on_start = emulate_install_signals;
    rq.user = &a->quiet;
    emulation_outcome out;
    pmo_err err;
    pmo_err_clear(&err);
    pmo_status st = campaign_emulate(&rq, &out, &err);
    if (!out.ran) {
        return pmopt_cli_fail("emulate", st, &err);
    }
    int rc = out.completed ? PMOPT_EXIT_OK : PMOPT_EXIT_FAIL;
    if (st != PMO_OK) {
        fprintf(stderr, "pmopt emulate: %s\n", err.msg);
        rc = PMOPT_EXIT_FAIL;
    }
    if (!out.plot_made && out.plot_note[0] != '\0' && !a->quiet) {
        fprintf(stderr, "pmopt emulate: %s\n", out.plot_note);
    }
    fputs(out.summary, stdout);
    if (!out.completed) {
        fprintf(stderr, "pmopt emulate: stopped (%s): %s; %s\n", emu_stop_name(out.res.stop),
                out.reason,
                out.res.all_off ? "all outputs zeroed and off" : "an output state is unknown");
    }
    return rc;
}

const pmopt_cli_command pmopt_cmd_emulate = {
    .name = "emulate",
    .summary = "the controller in real time against programmable sources and sinks (SCPI)",
    PMOPT_CLI_TABLE(emulate_table),
    .description =
        "Runs the controller and the fast plant in real time and drives four programmable "
        "source-sink channels over SCPI (fc q1, bat q2-s2, sc q3-s3, load q4-s4; setpoint > 0: q "
        "supplies, < 0: s sinks; the load channel gets -I_board). SIGINT or SIGTERM stops the "
        "loop safely: every output zeroed and switched off.",
    .output = "Prints key=value lines: status, reason, set (each override), j_fc_kJ, h2_g, "
              "fuel_kJ, j_fc_dev_frac (against the offline simulation of the same set), "
              "deadline_misses, lateness_p50/p99/max_us, rtt_p50/p99/max_us, i_dev_rms_A, per "
              "channel CH_i_dev_rms_A, CH_e_dev_kJ, CH_track_rms_A, samples, wall_s, sched_fifo, "
              "mlockall. Writes DIR/emulation.csv, summary.txt, emulation.log and the plots.",
    .exit_status = "0 completed, 1 stopped (signal, deadline budget, lost connection, channel "
                   "error; the outputs zeroed and off as far as the connections allowed) or an "
                   "output could not be written, 2 bad input (nothing written).",
    .args_size = sizeof(emulate_args),
    .init = emulate_init,
    .run = emulate_run,
};
