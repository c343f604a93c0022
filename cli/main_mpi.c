/*
 * main_mpi.c -- the pmopt-mpi program (make mpi): pmopt on the ranks of an
 * MPI job.  Rank 0 runs the command line exactly as pmopt does, with every
 * campaign's evaluations handed to the job (mpi/mpi_eval.h); ranks >= 1
 * only evaluate and print nothing.  The MPI state is the job object this
 * main owns.
 *
 * PMOPT_MPI_TEST_DIE=RANK:BATCH (tests only): the worker of rank RANK kills
 * itself when it gets work of evaluation batch BATCH of a campaign (a new
 * run's batch g is generation g) -- a lost rank at a known moment.
 * PMOPT_MPI_STATS=1: rank 0 prints what it measured at the end (the
 * README's gather cost).
 */
#define _POSIX_C_SOURCE 200809L
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli_campaign.h"
#include "cli_util.h"
#include "cmds.h"
#include "mpi_eval.h"

/* "RANK:BATCH" with RANK >= 1 (the numbers as the option parser reads
 * them, cli_util.h); false for anything else. */
static bool parse_test_die(const char *text, int *rank, size_t *batch)
{
    const char *colon = strchr(text, ':');
    char rank_s[16];
    if (colon == NULL || (size_t)(colon - text) >= sizeof rank_s) {
        return false;
    }
    memcpy(rank_s, text, (size_t)(colon - text));
    rank_s[colon - text] = '\0';
    size_t r = 0;
    pmo_err err;
    if (pmopt_cli_parse_size("RANK", rank_s, 1, 1000000, &r, &err) != PMO_OK ||
        pmopt_cli_parse_size("BATCH", colon + 1, 0, SIZE_MAX, batch, &err) != PMO_OK) {
        return false;
    }
    *rank = (int)r;
    return true;
}

/* PMOPT_MPI_STATS: one line on stderr with what rank 0 measured. */
static void print_stats(const mpev_job *job)
{
    mpev_stats s;
    mpev_get_stats(job, &s);
    const double gather_s = s.batch_s - s.own_s - s.wait_s;
    fprintf(stderr,
            "pmopt-mpi: %d ranks, %zu batches, %zu rows, %zu chunks to workers (%.3f MB); rank "
            "0: %.3f s in batches, %.3f s evaluating, %.3f s waiting, %.3f s handing out and "
            "gathering (%.3f ms per batch; CPU %.1f us per chunk), %.3f s between batches\n",
            mpev_size(job), s.batches, s.rows, s.chunks, (double)s.bytes / 1e6, s.batch_s,
            s.own_s, s.wait_s, gather_s, s.batches > 0 ? 1e3 * gather_s / (double)s.batches : 0.0,
            s.chunks > 0 ? 1e6 * s.gather_cpu_s / (double)s.chunks : 0.0, s.between_s);
}

int main(int argc, char **argv)
{
    mpev_job *job = NULL;
    pmo_err err;
    pmo_err_clear(&err);
    if (mpev_create(&job, &argc, &argv, &err) != PMO_OK) {
        fprintf(stderr, "pmopt-mpi: %s\n", err.msg);
        return PMOPT_EXIT_FAIL;
    }
    const char *die = getenv("PMOPT_MPI_TEST_DIE");
    if (die != NULL && die[0] != '\0') {
        int rank = 0;
        size_t batch = 0;
        if (!parse_test_die(die, &rank, &batch)) {
            if (mpev_rank(job) == 0) {
                fprintf(stderr, "PMOPT_MPI_TEST_DIE: '%s' (expected RANK:BATCH, RANK >= 1)\n",
                        die);
            }
            mpev_destroy(job);
            return PMOPT_EXIT_INPUT;
        }
        mpev_set_test_die(job, rank, batch);
    }
    int rc = PMOPT_EXIT_OK;
    if (mpev_rank(job) == 0) {
        mpev_set_stop(job, pmopt_cli_stop_flag());
        pmopt_cli_set_evaluator(mpev_evaluator(job));
        rc = pmopt_cli_main(argc, argv);
        pmopt_cli_set_evaluator(NULL);
        const char *stats = getenv("PMOPT_MPI_STATS");
        if (stats != NULL && stats[0] != '\0') {
            print_stats(job);
        }
    } else {
        /* A worker outlives the launcher's SIGTERM, so that rank 0, which
         * gets it too, reports and exits first: mpirun sends SIGKILL as
         * soon as one of its processes has exited after the SIGTERM, and a
         * worker that died at once would take rank 0 with it before its
         * message.  The launcher's SIGKILL ends the workers. */
        struct sigaction sa;
        memset(&sa, 0, sizeof sa);
        sa.sa_handler = SIG_IGN;
        sigemptyset(&sa.sa_mask);
        sigaction(SIGTERM, &sa, NULL);
    }
    if (mpev_rank(job) > 0 && mpev_serve(job, &err) != PMO_OK) {
        fprintf(stderr, "pmopt-mpi rank %d: %s\n", mpev_rank(job), err.msg);
        rc = PMOPT_EXIT_FAIL;
    }
    mpev_destroy(job);
    return rc;
}
