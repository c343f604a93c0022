/*
 * cmd_patterns.c -- 'pmopt patterns CYCLE.csv... --out DIR [options]': the
 * drive-pattern classes of the training cycles (campaign/workflows/patterns.h):
 * windows, online-computable features, seeded k-means, centroids, per-class
 * training segments and the multi-set file.  Parses argv, prints the
 * summary as key=value lines, maps the status to the exit code.
 */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli_util.h"
#include "cmds.h"
#include "patterns.h"

#define PATTERNS_CMD "patterns"

static void patterns_usage(FILE *out)
{
    fprintf(out,
            "usage: pmopt patterns CYCLE.csv... --out DIR [--k K] [--seed S] [--window-s W]\n"
            "                      [--block-s B] [--ts-s T] [--v-stop-mps V] [--dwell-s D]\n"
            "                      [--margin M]\n\n"
            "Drive-pattern classes from training cycles: each cycle is cut into windows of\n"
            "W s (default %g), the controller's own recognizer (controller/pm_multi.h)\n"
            "computes four features per window (mean speed, highest %g s block mean,\n"
            "mean positive acceleration, standstill share below V m/s, default %g), the\n"
            "normalised features are clustered by k-means++ (seed S, default 1; K given, or\n"
            "2 .. %d by the highest silhouette), classes numbered by mean speed.\n"
            "--ts-s        the controller's sample time (default %g s)\n"
            "--dwell-s, --margin  the switching rule written into multiset.ini (least time\n"
            "              between two switches, default %g s; hysteresis in normalised\n"
            "              squared distance, default %g)\n\n"
            "Writes DIR/windows.csv, centroids.csv, class_K.csv (the class's training\n"
            "segments, a cycle for 'pmopt optimize --cycle'), segments.csv, multiset.ini\n"
            "(the recognizer; [class.K] params = class_K/picked.ini) and features.png/.svg.\n"
            "Prints key=value lines: cycles, windows, k, silhouette_K, sse, class_K_windows,\n"
            "class_K_seconds, class_K_segment_s, class_K_<feature> (the raw centroid),\n"
            "initial_class, out.\n"
            "Exit status: 0 ok, 1 a file could not be written, 2 bad input (nothing written).\n",
            PATTERNS_WINDOW_S, PATTERNS_BLOCK_S, PATTERNS_V_STOP_MPS, PATTERNS_K_AUTO_MAX,
            PATTERNS_TS_S, PATTERNS_DWELL_S, PATTERNS_MARGIN);
}

static void patterns_print(const patterns_request *rq, const patterns_result *r)
{
    printf("cycles=%zu\nwindows=%zu\nwindow_s=%g\nk=%zu\nk_chosen=%s\n", rq->n_cycles,
           r->n_windows, rq->window_s, r->k, r->k_auto ? "silhouette" : "given");
    for (size_t k = 2; k <= PATTERNS_K_AUTO_MAX; ++k) {
        if (r->silhouette[k] == r->silhouette[k]) {
            printf("silhouette_%zu=%.6f\n", k, r->silhouette[k]);
        }
    }
    printf("sse=%.6f\n", r->sse);
    for (size_t c = 0; c < r->k; ++c) {
        printf("class_%zu_windows=%zu\nclass_%zu_seconds=%g\nclass_%zu_segment_s=%g\n", c + 1,
               r->ms.windows[c], c + 1, r->ms.seconds[c], c + 1, r->segment_s[c]);
        for (size_t f = 0; f < PM_REC_N_FEATURES; ++f) {
            printf("class_%zu_%s=%.6g\n", c + 1, multiset_feature_name(f), r->centroid_raw[c][f]);
        }
    }
    printf("initial_class=%zu\nout=%s\n", r->ms.initial_class, rq->out_dir);
    if (!r->plot_made && r->plot_note[0] != '\0') {
        fprintf(stderr, "pmopt patterns: %s\n", r->plot_note);
    }
}

int pmopt_cmd_patterns(int argc, char **argv)
{
    if (pmopt_cli_wants_help(argc, argv)) {
        patterns_usage(stdout);
        return PMOPT_EXIT_OK;
    }
    patterns_request rq;
    patterns_request_defaults(&rq);
    rq.generator = "pmopt " PMOPT_VERSION;
    const char **cycles = calloc((size_t)argc, sizeof *cycles);
    if (cycles == NULL) {
        fprintf(stderr, "pmopt patterns: out of memory\n");
        return PMOPT_EXIT_FAIL;
    }
    pmo_err err;
    pmo_err_clear(&err);
    int rc = PMOPT_EXIT_OK;
    static const struct {
        const char *name;
        double lo, hi;
    } reals[] = {{"--window-s", 1e-3, 1e6}, {"--block-s", 1e-3, 1e4}, {"--ts-s", 1e-6, 10.0},
                 {"--v-stop-mps", 0.0, 100.0}, {"--dwell-s", 0.0, 1e6}, {"--margin", 0.0, 1e6}};
    double *dst[] = {&rq.window_s, &rq.block_s, &rq.ts_s, &rq.v_stop_mps, &rq.dwell_s,
                     &rq.margin};
    for (int i = 1; i < argc && rc == PMOPT_EXIT_OK; ++i) {
        const char *v = NULL;
        bool done = false;
        for (size_t r = 0; r < sizeof reals / sizeof reals[0] && !done; ++r) {
            if (pmopt_cli_option(argc, argv, &i, reals[r].name, &v)) {
                done = true;
                if (pmopt_cli_parse_double(reals[r].name, v != NULL ? v : "", reals[r].lo,
                                           reals[r].hi, dst[r], &err) != PMO_OK) {
                    rc = pmopt_cli_input_error(&err);
                }
            }
        }
        if (done) {
            continue;
        }
        if (pmopt_cli_option(argc, argv, &i, "--out", &v)) {
            if (v == NULL || v[0] == '\0') {
                rc = pmopt_cli_usage_error(PATTERNS_CMD, "--out needs a DIR");
            }
            rq.out_dir = v;
        } else if (pmopt_cli_option(argc, argv, &i, "--k", &v)) {
            if (pmopt_cli_parse_size("--k", v != NULL ? v : "", 1, 1000, &rq.k, &err) != PMO_OK) {
                rc = pmopt_cli_input_error(&err);
            }
        } else if (pmopt_cli_option(argc, argv, &i, "--seed", &v)) {
            size_t s = 0;
            if (pmopt_cli_parse_size("--seed", v != NULL ? v : "", 0, SIZE_MAX, &s, &err) !=
                PMO_OK) {
                rc = pmopt_cli_input_error(&err);
            }
            rq.seed = (uint64_t)s;
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            rc = pmopt_cli_usage_error(PATTERNS_CMD, "unknown option '%s'", argv[i]);
        } else {
            cycles[rq.n_cycles++] = argv[i];
        }
    }
    if (rc == PMOPT_EXIT_OK && rq.out_dir == NULL) {
        rc = pmopt_cli_usage_error(PATTERNS_CMD, "--out DIR is required");
    }
    if (rc == PMOPT_EXIT_OK && rq.n_cycles == 0) {
        rc = pmopt_cli_usage_error(PATTERNS_CMD, "no training cycle given (expected one or more "
                                                 "CYCLE.csv)");
    }
    if (rc != PMOPT_EXIT_OK) {
        free(cycles);
        return rc;
    }
    rq.cycles = cycles;
    patterns_result *res = calloc(1, sizeof *res);
    if (res == NULL) {
        free(cycles);
        fprintf(stderr, "pmopt patterns: out of memory\n");
        return PMOPT_EXIT_FAIL;
    }
    pmo_status st = campaign_patterns(&rq, res, &err);
    if (st == PMO_OK) {
        patterns_print(&rq, res);
    } else if (st == PMO_ERR_ARG) {
        fprintf(stderr, "pmopt patterns: %s\n", err.msg);
        rc = PMOPT_EXIT_INPUT;
    } else {
        rc = pmopt_cli_fail(PATTERNS_CMD, st, &err);
    }
    patterns_result_free(res);
    free(res);
    free(cycles);
    return rc;
}
