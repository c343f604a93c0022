/*
 * cmd_emulate.c -- 'pmopt emulate CONFIG [--params FILE] [--rig RIG.ini]
 * [--speed X] [--duration S] --out DIR': argv into an emulation_request,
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

static void emulate_usage(FILE *out)
{
    fprintf(out,
            "usage: pmopt emulate CONFIG [--params FILE.ini] [--rig RIG.ini] [--speed X]\n"
            "                     [--duration S] [--cycle FILE.csv] [--rt-priority N]\n"
            "                     [--spin-us N] [--no-mlock] [--quiet]\n"
            "                     [--set SECTION.KEY=VALUE]... --out DIR\n\n"
            "Runs the controller and the fast plant in real time and drives four programmable\n"
            "source-sink channels over SCPI (fc q1, bat q2-s2, sc q3-s3, load q4-s4; setpoint\n"
            "> 0: q supplies, < 0: s sinks; the load channel gets -I_board).\n"
            "--params FILE   controller parameter file (default: the built-in non-optimal set)\n"
            "--rig RIG.ini   the instruments: hosts, ports, SCPI templates, limits, loop\n"
            "                settings (default: built-in loopback instruments, in-process)\n"
            "--speed X       X times faster than real time (default 1)\n"
            "--duration S    run the first S seconds of the cycle (default: all of it)\n"
            "--cycle FILE    replaces the configured cycle (used as is, without idle lead)\n"
            "--rt-priority N SCHED_FIFO priority to try, 0 for none (default 50)\n"
            "--spin-us N     busy-wait the last N us before each period instead of sleeping\n"
            "                (hides the wake-up latency; costs N/period of a CPU; default 0)\n"
            "--no-mlock      do not lock memory (mlockall)\n"
            "--quiet         no log lines on stderr (DIR/emulation.log keeps them)\n"
            "--set           override one key of CONFIG (repeatable), checked as the file is\n"
            "--out DIR       emulation.csv, summary.txt, emulation.log, plots\n\n"
            "Prints key=value lines: status, reason, set (each override), j_fc_kJ, h2_g,\n"
            "fuel_kJ, j_fc_dev_frac\n"
            "(against the offline simulation of the same set), deadline_misses,\n"
            "lateness_p50/p99/max_us, rtt_p50/p99/max_us, i_dev_rms_A, per channel\n"
            "CH_i_dev_rms_A, CH_e_dev_kJ, CH_track_rms_A, samples, wall_s, sched_fifo, mlockall.\n"
            "Exit status: 0 completed, 1 stopped (outputs zeroed and off), 2 bad input.\n");
}

typedef struct emulate_opts {
    const char *config_path;
    const char *params_path;
    const char *rig_path;
    const char *cycle_path; /* --cycle: replaces the configured cycle */
    const char *out_dir;
    double speed;
    double duration_s;      /* 0: the whole cycle */
    double spin_us;         /* busy-waited before each release */
    size_t rt_priority;
    bool lock_memory;
    bool quiet;
    pmopt_cli_sets sets;    /* --set overrides of CONFIG */
} emulate_opts;

/* Returns -1 when the options are fine, else the exit status. */
static int emulate_parse_args(int argc, char **argv, emulate_opts *o)
{
    pmo_err err;
    pmo_err_clear(&err);
    for (int i = 1; i < argc; ++i) {
        const char *value = NULL;
        bool bad = false;
        if (pmopt_cli_set_option(argc, argv, &i, "emulate", &o->sets, &bad)) {
            if (bad) {
                return PMOPT_EXIT_INPUT;
            }
        } else if (pmopt_cli_option(argc, argv, &i, "--params", &value)) {
            if (value == NULL) {
                return pmopt_cli_usage_error("emulate", "--params needs a FILE.ini");
            }
            o->params_path = value;
        } else if (pmopt_cli_option(argc, argv, &i, "--rig", &value)) {
            if (value == NULL) {
                return pmopt_cli_usage_error("emulate", "--rig needs a RIG.ini");
            }
            o->rig_path = value;
        } else if (pmopt_cli_option(argc, argv, &i, "--out", &value)) {
            if (value == NULL) {
                return pmopt_cli_usage_error("emulate", "--out needs a DIR");
            }
            o->out_dir = value;
        } else if (pmopt_cli_option(argc, argv, &i, "--cycle", &value)) {
            if (value == NULL) {
                return pmopt_cli_usage_error("emulate", "--cycle needs a FILE.csv");
            }
            o->cycle_path = value;
        } else if (pmopt_cli_option(argc, argv, &i, "--speed", &value)) {
            if (pmopt_cli_parse_double("--speed", value, 0.01, 1000.0, &o->speed, &err) !=
                PMO_OK) {
                return pmopt_cli_input_error(&err);
            }
        } else if (pmopt_cli_option(argc, argv, &i, "--duration", &value)) {
            if (pmopt_cli_parse_double("--duration", value, 1e-3, 1e7, &o->duration_s, &err) !=
                PMO_OK) {
                return pmopt_cli_input_error(&err);
            }
        } else if (pmopt_cli_option(argc, argv, &i, "--spin-us", &value)) {
            if (pmopt_cli_parse_double("--spin-us", value, 0.0, 1e7, &o->spin_us, &err) !=
                PMO_OK) {
                return pmopt_cli_input_error(&err);
            }
        } else if (pmopt_cli_option(argc, argv, &i, "--rt-priority", &value)) {
            if (pmopt_cli_parse_size("--rt-priority", value, 0, 99, &o->rt_priority, &err) !=
                PMO_OK) {
                return pmopt_cli_input_error(&err);
            }
        } else if (strcmp(argv[i], "--no-mlock") == 0) {
            o->lock_memory = false;
        } else if (strcmp(argv[i], "--quiet") == 0) {
            o->quiet = true;
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            return pmopt_cli_usage_error("emulate", "unknown option '%s'", argv[i]);
        } else if (o->config_path == NULL) {
            o->config_path = argv[i];
        } else {
            return pmopt_cli_usage_error("emulate", "unexpected argument '%s'", argv[i]);
        }
    }
    if (o->config_path == NULL) {
        return pmopt_cli_usage_error("emulate", "missing CONFIG");
    }
    if (o->out_dir == NULL) {
        return pmopt_cli_usage_error("emulate", "missing --out DIR");
    }
    return -1;
}

int pmopt_cmd_emulate(int argc, char **argv)
{
    if (pmopt_cli_wants_help(argc, argv)) {
        emulate_usage(stdout);
        return PMOPT_EXIT_OK;
    }
    emulate_opts o = {NULL, NULL, NULL, NULL, NULL, 1.0, 0.0, 0.0, EMULATE_DEFAULT_PRIORITY,
                      true, false, {{NULL}, 0}};
    int rc = emulate_parse_args(argc, argv, &o);
    if (rc >= 0) {
        return rc;
    }
    emulation_request rq = {.config_path = o.config_path,
                            .params_path = o.params_path,
                            .rig_path = o.rig_path,
                            .cycle_path = o.cycle_path,
                            .out_dir = o.out_dir,
                            .sets = o.sets.v,
                            .n_sets = o.sets.n,
                            .speed = o.speed,
                            .duration_s = o.duration_s,
                            .spin_us = o.spin_us,
                            .rt_priority = o.rt_priority,
                            .lock_memory = o.lock_memory,
                            .progress_period_s = o.quiet ? 0.0 : EMULATE_PROGRESS_S,
                            .stop = &emulate_stop_signal,
                            .on_log = emulate_log_line,
                            .on_start = emulate_install_signals,
                            .user = &o.quiet};
    emulation_outcome out;
    pmo_err err;
    pmo_err_clear(&err);
    pmo_status st = campaign_emulate(&rq, &out, &err);
    if (!out.ran) {
        return pmopt_cli_fail("emulate", st, &err);
    }
    rc = out.completed ? PMOPT_EXIT_OK : PMOPT_EXIT_FAIL;
    if (st != PMO_OK) {
        fprintf(stderr, "pmopt emulate: %s\n", err.msg);
        rc = PMOPT_EXIT_FAIL;
    }
    if (!out.plot_made && out.plot_note[0] != '\0' && !o.quiet) {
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
