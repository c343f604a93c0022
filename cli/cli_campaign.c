/*
 * cli_campaign.c -- the command line that the campaign commands share
 * (cli_campaign.h): the signal handlers and their stop flag, the evaluator
 * pmopt-mpi sets, the progress display and the summary of one campaign.
 */
#define _POSIX_C_SOURCE 200809L
#include "cli_campaign.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

/* Set by the signal handler, read by the campaign between generations: the
 * one piece of process state of the campaign commands (cli/ only). */
static volatile sig_atomic_t cli_stop_signal = 0;
/* The handlers before pmopt_cli_signals_install (process state, cli/ only). */
static struct sigaction cli_old_int, cli_old_term;
/* The evaluator pmopt-mpi's main sets before it runs a command (NULL: the
 * threads of this process): process state of the program, cli/ only. */
static const optimize_evaluator *cli_evaluator = NULL;

static void cli_on_signal(int sig)
{
    if (cli_stop_signal != 0) {
        signal(sig, SIG_DFL);
        raise(sig);
        return;
    }
    cli_stop_signal = sig;
}

void pmopt_cli_signals_install(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = cli_on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &cli_old_int);
    sigaction(SIGTERM, &sa, &cli_old_term);
}

void pmopt_cli_signals_restore(void)
{
    sigaction(SIGINT, &cli_old_int, NULL);
    sigaction(SIGTERM, &cli_old_term, NULL);
}

const volatile sig_atomic_t *pmopt_cli_stop_flag(void)
{
    return &cli_stop_signal;
}

void pmopt_cli_set_evaluator(const optimize_evaluator *evaluator)
{
    cli_evaluator = evaluator;
}

static void print_progress(const optimize_progress *p, void *user)
{
    const optimize_view *v = user;
    if (v->quiet) {
        return;
    }
    double done = p->generations > 0 ? (double)p->generation / (double)p->generations : 1.0;
    double eta_s = done > 0.0 ? p->elapsed_s * (1.0 - done) / done : NAN;
    if (v->tty) {
        char bar[31];
        size_t filled = (size_t)(done * 30.0 + 0.5);
        for (size_t i = 0; i < 30; ++i) {
            bar[i] = i < filled ? '#' : '.';
        }
        bar[30] = '\0';
        fprintf(stderr, "\r[%s] gen %zu/%zu  %.0f eval/s  ETA %4.0f s  HV %.6g  front %zu ", bar,
                p->generation, p->generations, p->evals_per_s, isnan(eta_s) ? 0.0 : eta_s, p->hv,
                p->front_size);
        if (p->generation >= p->generations) {
            fputc('\n', stderr);
        }
    } else {
        fprintf(stderr,
                "generation %zu/%zu evaluations %zu eval/s %.0f feasible %zu front %zu "
                "hypervolume %.9g\n",
                p->generation, p->generations, p->evaluations, p->evals_per_s, p->feasible,
                p->front_size, p->hv);
    }
    fflush(stderr);
}

static void print_note(const char *text, void *user)
{
    const optimize_view *v = user;
    if (!v->quiet) {
        fprintf(stderr, "%s\n", text);
    }
}

static void print_warning(const char *text, void *user)
{
    const optimize_view *v = user;
    fprintf(stderr, "pmopt %s: %s\n", v->cmd, text);
}

void pmopt_cli_optimize_view(const char *cmd, bool quiet, optimize_view *view)
{
    *view = (optimize_view){quiet, isatty(STDERR_FILENO) != 0, cmd};
}

void pmopt_cli_optimize_hooks(optimize_view *view, optimize_hooks *hooks)
{
    *hooks = (optimize_hooks){print_progress, print_note,   print_warning,
                              &cli_stop_signal, view, cli_evaluator};
}

void pmopt_cli_print_optimize_summary(const optimize_request *rq, const optimize_summary *sum)
{
    printf("run=%s\nstatus=%s\ngeneration=%zu\nevaluations=%zu\nfailures=%zu\nfront_size=%zu\n",
           rq->out_dir, sum->complete ? "complete" : "interrupted", sum->generation,
           sum->evaluations, sum->failures, sum->front_size);
    printf("hypervolume=%.9g\nwall_s=%.2f\nevals_per_s=%.1f\n", sum->hv, sum->wall_s,
           sum->wall_s > 0 ? (double)sum->evaluations / sum->wall_s : 0.0);
    if (sum->front_size > 0) {
        printf("best_%s=%.6f\nbest_%s=%.6g\n", sum->f1_name, sum->best_f1, sum->f2_name,
               sum->best_f2);
    }
    printf("nonopt_f1_sustain=%.6f\nnonopt_f1_sustain_each=%.6f\nsustain_tol_kJ=%.6g\n",
           sum->nonopt_f1_sustain, sum->nonopt_f1_sustain_each, sum->sustain_tol_kJ);
    if (sum->sustain_row != SIZE_MAX) {
        printf("sustain_row=%zu\nsustain_f1=%.6f\nsustain_de_store_kJ=%.6f\n"
               "sustain_de_bat_kJ=%.6f\nsustain_de_sc_kJ=%.6f\nsustain_f1_sustain=%.6f\n"
               "sustain_f1_sustain_each=%.6f\n",
               sum->sustain_row, sum->sustain_f1, sum->sustain_de_store_kJ,
               sum->sustain_de_bat_kJ, sum->sustain_de_sc_kJ, sum->sustain_f1_sustain,
               sum->sustain_f1_sustain_each);
        printf("sustain_fuel_kJ=%.6f\nsustain_h2_g=%.6f\nsustain_j_fc_kJ=%.6f\n"
               "sustain_e_total_kJ=%.6f\n",
               sum->sustain_fuel_kJ, sum->sustain_h2_g, sum->sustain_j_fc_kJ,
               sum->sustain_e_total_kJ);
    } else {
        printf("sustain_row=none\n");
    }
    if (!isnan(sum->dp_f1) || !isnan(sum->ecms_f1)) {
        printf("dp_f1=%.6f\ndp_fast_f1=%.6f\necms_f1=%.6f\n", sum->dp_f1, sum->dp_fast_f1,
               sum->ecms_f1);
    }
    printf("front=%s\nmanifest=%s\nreport=%s\n", sum->front_path, sum->manifest_path,
           sum->report_path);
}
