/*
 * cmd_rigsim.c -- 'pmopt rig-sim RIG.ini [--speed X] [--channels LIST]
 * [--port-file FILE] [--log FILE] [--max-s S]': the instrument simulator
 * (emulate/rigsim.h) as its own process.  It serves the channels of the rig
 * file on 127.0.0.1 (port 0: any free port; --port-file tells which), each
 * with the first-order response, slew limit and seeded noise of its sim_*
 * keys, until SIGINT or SIGTERM (exit 0).  --log records every command
 * received and reply sent, one line each: "T_S CHANNEL rx|tx|-- TEXT" (T_S
 * model time).  The port file and the log lines are written by
 * emulate/rigsim.c; this file parses argv, owns the signal handlers, prints
 * the ports and maps statuses to exit codes.
 */
#define _POSIX_C_SOURCE 200809L
#include <signal.h>
#include <stdio.h>
#include <string.h>

#include "cli_options.h"
#include "cli_util.h"
#include "cmds.h"
#include "rig.h"
#include "rigsim.h"

/* Set by the signal handler, read by the server loop. */
static volatile sig_atomic_t rigsim_stop_signal = 0;

static void rigsim_on_signal(int sig)
{
    rigsim_stop_signal = sig;
}

/* "fc,bat" -> serve[]; false on an unknown or repeated name. */
static bool rigsim_parse_channels(const char *text, bool serve[EMU_N_CHANNELS])
{
    for (size_t i = 0; i < EMU_N_CHANNELS; ++i) {
        serve[i] = false;
    }
    char buf[64];
    if (strlen(text) >= sizeof buf || text[0] == '\0') {
        return false;
    }
    snprintf(buf, sizeof buf, "%s", text);
    char *save = buf;
    while (save != NULL) {
        char *comma = strchr(save, ',');
        if (comma != NULL) {
            *comma = '\0';
        }
        emu_channel_id id;
        if (!emu_channel_parse(save, &id) || serve[id]) {
            return false;
        }
        serve[id] = true;
        save = comma != NULL ? comma + 1 : NULL;
    }
    return true;
}

typedef struct rigsim_args {
    const char *rig_path, *port_file, *log_path, *channels;
    double speed, max_s;
} rigsim_args;

static void rigsim_init(void *p)
{
    rigsim_args *a = p;
    a->speed = 1.0;
}

static const pmopt_cli_option rigsim_table[] = {
    {.name = "RIG.ini", .type = PMOPT_OPT_PATH, .flags = PMOPT_OPT_REQUIRED,
     .offset = offsetof(rigsim_args, rig_path),
     .help = "the rig file: channels, ports, SCPI templates, the sim_* responses"},
    {.name = "--speed", .arg = "X", .type = PMOPT_OPT_DOUBLE, .flags = PMOPT_OPT_DEFAULT,
     .offset = offsetof(rigsim_args, speed), .lo = 0.01, .hi = 1000.0,
     .help = "model time runs X times faster than the wall clock (use the emulator's --speed)"},
    {.name = "--channels", .arg = "LIST", .type = PMOPT_OPT_STRING,
     .offset = offsetof(rigsim_args, channels), .default_text = "all enabled",
     .help = "serve only these channels: distinct names out of fc, bat, sc, load, "
             "comma-separated"},
    {.name = "--port-file", .arg = "FILE", .type = PMOPT_OPT_PATH,
     .offset = offsetof(rigsim_args, port_file),
     .help = "write 'CHANNEL=PORT' lines once every port listens"},
    {.name = "--log", .arg = "FILE", .type = PMOPT_OPT_PATH,
     .offset = offsetof(rigsim_args, log_path),
     .help = "record every command and reply: 'T_S CHANNEL rx|tx|-- TEXT'"},
    {.name = "--max-s", .arg = "S", .type = PMOPT_OPT_DOUBLE,
     .offset = offsetof(rigsim_args, max_s), .lo = 0.0, .hi = 1e7, .default_text = "no limit",
     .help = "stop after S seconds of wall time (a guard for scripts)"},
};

static int rigsim_run(void *p)
{
    const rigsim_args *a = p;
    const char *rig_path = a->rig_path, *port_file = a->port_file, *log_path = a->log_path;
    double speed = a->speed, max_s = a->max_s;
    bool serve[EMU_N_CHANNELS] = {true, true, true, true};
    pmo_err err;
    pmo_err_clear(&err);
    if (a->channels != NULL && !rigsim_parse_channels(a->channels, serve)) {
        return pmopt_cli_usage_error("rig-sim", "--channels needs distinct names out of "
                                                "fc, bat, sc, load");
    }
    emu_rig rig;
    if (emu_rig_load(rig_path, true, &rig, &err) != PMO_OK) {
        return pmopt_cli_input_error(&err);
    }
    emu_rigsim_file_log lg = {NULL, 0};
    if (log_path != NULL) {
        lg.fp = fopen(log_path, "w");
        if (lg.fp == NULL) {
            fprintf(stderr, "%s:0: cannot open for writing (expected a writable log file)\n",
                    log_path);
            return PMOPT_EXIT_INPUT;
        }
    }

    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = rigsim_on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);

    emu_rigsim *rs = NULL;
    int rc = PMOPT_EXIT_OK;
    if (emu_rigsim_create(&rig, serve, speed, &rs, &err) != PMO_OK) {
        fprintf(stderr, "pmopt rig-sim: %s\n", err.msg);
        rc = PMOPT_EXIT_FAIL;
        goto done;
    }
    for (size_t i = 0; i < EMU_N_CHANNELS; ++i) {
        size_t port = emu_rigsim_port(rs, (emu_channel_id)i);
        if (port > 0) {
            printf("rig-sim: channel %s (%s) on 127.0.0.1:%zu\n",
                   emu_channel_name((emu_channel_id)i), emu_channel_label((emu_channel_id)i),
                   port);
        }
    }
    fflush(stdout);
    if (port_file != NULL) {
        pmo_status st = emu_rigsim_write_ports(rs, port_file, &err);
        if (st != PMO_OK) {
            rc = pmopt_cli_fail("rig-sim", st, &err);
            goto done;
        }
    }
    if (emu_rigsim_serve(rs, &rigsim_stop_signal, max_s, emu_rigsim_log_to_file, &lg, &err) !=
        PMO_OK) {
        fprintf(stderr, "pmopt rig-sim: %s\n", err.msg);
        rc = PMOPT_EXIT_FAIL;
    }
done:
    emu_rigsim_destroy(rs);
    if (lg.fp != NULL && fclose(lg.fp) != 0 && rc == PMOPT_EXIT_OK) {
        fprintf(stderr, "pmopt rig-sim: %s: write error\n", log_path);
        rc = PMOPT_EXIT_FAIL;
    }
    return rc;
}

const pmopt_cli_command pmopt_cmd_rigsim = {
    .name = "rig-sim",
    .summary = "simulated SCPI source-sink instruments for 'emulate'",
    PMOPT_CLI_TABLE(rigsim_table),
    .description =
        "Simulated SCPI instruments for 'pmopt emulate': one TCP port per channel of RIG.ini on "
        "127.0.0.1 (port = 0 takes any free port), speaking the rig file's command templates, "
        "with a first-order current response (sim_tau_s), a slew limit (sim_slew_Aps) and "
        "seeded measurement noise (sim_noise_A, [rig] sim_seed). Runs until SIGINT or SIGTERM.",
    .output = "Prints one line per channel served: 'rig-sim: channel NAME (LABEL) on "
              "127.0.0.1:PORT'.",
    .exit_status = "0 stopped, 1 a socket failed, 2 bad input.",
    .args_size = sizeof(rigsim_args),
    .init = rigsim_init,
    .run = rigsim_run,
};
