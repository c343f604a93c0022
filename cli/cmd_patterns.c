/*
 * cmd_patterns.c -- 'pmopt patterns CYCLE.csv... --out DIR [options]': the
 * drive-pattern classes of the training cycles (campaign/workflows/patterns.h):
 * windows, online-computable features, seeded k-means, centroids, per-class
 * training segments and the multi-set file.  Parses argv, prints the
 * summary as key=value lines, maps the status to the exit code (the
 * option table below).
 */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli_options.h"
#include "cli_util.h"
#include "cmds.h"
#include "patterns.h"

#define PATTERNS_CMD "patterns"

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

typedef struct patterns_args {
    patterns_request rq;
    pmopt_cli_list cycles;
} patterns_args;

static void patterns_init(void *p)
{
    patterns_args *a = p;
    patterns_request_defaults(&a->rq);
    a->rq.generator = "pmopt " PMOPT_VERSION;
}

static const pmopt_cli_option patterns_table[] = {
    {.name = "CYCLE.csv", .type = PMOPT_OPT_PATH, .flags = PMOPT_OPT_REQUIRED | PMOPT_OPT_REPEAT,
     .offset = offsetof(patterns_args, cycles), .max = PATTERNS_MAX_CYCLES,
     .help = "a training cycle"},
    {.name = "--out", .arg = "DIR", .type = PMOPT_OPT_PATH, .flags = PMOPT_OPT_REQUIRED,
     .offset = offsetof(patterns_args, rq.out_dir), .help = "the output directory"},
    {.name = "--k", .arg = "K", .type = PMOPT_OPT_SIZE, .offset = offsetof(patterns_args, rq.k),
     .min = 1, .max = 1000,
     .default_text = "the highest silhouette of 2 .. " PMOPT_CLI_STR(PATTERNS_K_AUTO_MAX),
     .help = "the number of classes"},
    {.name = "--seed", .arg = "S", .type = PMOPT_OPT_INT, .flags = PMOPT_OPT_DEFAULT,
     .offset = offsetof(patterns_args, rq.seed), .max = SIZE_MAX,
     .help = "the seed of k-means++"},
    {.name = "--window-s", .arg = "W", .type = PMOPT_OPT_DOUBLE, .flags = PMOPT_OPT_DEFAULT,
     .offset = offsetof(patterns_args, rq.window_s), .lo = 1e-3, .hi = 1e6,
     .help = "the window length [s]"},
    {.name = "--block-s", .arg = "B", .type = PMOPT_OPT_DOUBLE, .flags = PMOPT_OPT_DEFAULT,
     .offset = offsetof(patterns_args, rq.block_s), .lo = 1e-3, .hi = 1e4,
     .help = "the block of the peak-speed feature (the highest B s block mean) [s]"},
    {.name = "--ts-s", .arg = "T", .type = PMOPT_OPT_DOUBLE, .flags = PMOPT_OPT_DEFAULT,
     .offset = offsetof(patterns_args, rq.ts_s), .lo = 1e-6, .hi = 10.0,
     .help = "the controller's sample time [s]"},
    {.name = "--v-stop-mps", .arg = "V", .type = PMOPT_OPT_DOUBLE, .flags = PMOPT_OPT_DEFAULT,
     .offset = offsetof(patterns_args, rq.v_stop_mps), .lo = 0.0, .hi = 100.0,
     .help = "the standstill speed of the standstill-share feature [m/s]"},
    {.name = "--dwell-s", .arg = "D", .type = PMOPT_OPT_DOUBLE, .flags = PMOPT_OPT_DEFAULT,
     .offset = offsetof(patterns_args, rq.dwell_s), .lo = 0.0, .hi = 1e6,
     .help = "the switching rule written into multiset.ini: the least time between two "
             "switches [s]"},
    {.name = "--margin", .arg = "M", .type = PMOPT_OPT_DOUBLE, .flags = PMOPT_OPT_DEFAULT,
     .offset = offsetof(patterns_args, rq.margin), .lo = 0.0, .hi = 1e6,
     .help = "the switching rule's hysteresis, in normalised squared distance"},
};

static int patterns_run(void *p)
{
    patterns_args *a = p;
    patterns_request *rq = &a->rq;
    rq->cycles = a->cycles.v;
    rq->n_cycles = a->cycles.n;
    patterns_result *res = calloc(1, sizeof *res);
    if (res == NULL) {
        fprintf(stderr, "pmopt patterns: out of memory\n");
        return PMOPT_EXIT_FAIL;
    }
    pmo_err err;
    pmo_err_clear(&err);
    int rc = PMOPT_EXIT_OK;
    pmo_status st = campaign_patterns(rq, res, &err);
    if (st == PMO_OK) {
        patterns_print(rq, res);
    } else if (st == PMO_ERR_ARG) {
        fprintf(stderr, "pmopt patterns: %s\n", err.msg);
        rc = PMOPT_EXIT_INPUT;
    } else {
        rc = pmopt_cli_fail(PATTERNS_CMD, st, &err);
    }
    patterns_result_free(res);
    free(res);
    return rc;
}

const pmopt_cli_command pmopt_cmd_patterns = {
    .name = PATTERNS_CMD,
    .summary = "drive-pattern classes of training cycles: windows, features, k-means",
    PMOPT_CLI_TABLE(patterns_table),
    .description =
        "Drive-pattern classes from training cycles: each cycle is cut into windows of W s, the "
        "controller's own recognizer (controller/pm_multi.h) computes four features per window "
        "(mean speed, highest B s block mean, mean positive acceleration, standstill share below "
        "V m/s), the normalised features are clustered by k-means++ (seed S; K given, or chosen "
        "by the highest silhouette), the classes numbered by mean speed.",
    .output = "Writes DIR/windows.csv, centroids.csv, class_K.csv (the class's training segments, "
              "a cycle for 'pmopt optimize --cycle'), segments.csv, multiset.ini (the recognizer; "
              "[class.K] params = class_K/picked.ini) and features.png/.svg. Prints key=value "
              "lines: cycles, windows, k, silhouette_K, sse, class_K_windows, class_K_seconds, "
              "class_K_segment_s, class_K_<feature> (the raw centroid), initial_class, out.",
    .exit_status = "0 ok, 1 a file could not be written, 2 bad input (nothing written).",
    .args_size = sizeof(patterns_args),
    .init = patterns_init,
    .run = patterns_run,
};
