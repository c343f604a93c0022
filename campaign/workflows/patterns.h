/*
 * patterns.h -- drive-pattern classes from data ('pmopt patterns'): the
 * offline half of the multi-set controller (controller/pm_multi.h).
 *
 * 1. Windows.  Each training cycle (a CSV of cycle.h) is sampled at the
 *    controller's ts_s and fed, sample by sample, to the controller's own
 *    recognizer (pm_rec_push), so that the training features are exactly
 *    those the vehicle computes online.  The cycle is cut into consecutive,
 *    non-overlapping windows of window_s; a tail shorter than a window is
 *    left out.  Features per window: v_mean_mps, v_max_mps (the highest
 *    block mean), a_pos_mps2 (the rise of the block means per second),
 *    stop_frac (pm_multi.h gives the definitions).
 * 2. Normalisation: every feature minus its mean over the windows, times 1
 *    / its standard deviation (1 when a feature does not vary).
 * 3. Clustering: k-means (Lloyd) with the k-means++ seeding of Arthur &
 *    Vassilvitskii ("k-means++: the advantages of careful seeding", SODA
 *    2007), PATTERNS_RESTARTS restarts from one splitmix64 stream of the
 *    seed, the least within-class sum of squares kept.  Without a given k,
 *    k in 2 .. PATTERNS_K_AUTO_MAX (and below the number of windows) with
 *    the highest mean silhouette (Rousseeuw, "Silhouettes: a graphical aid
 *    to the interpretation and validation of cluster analysis", J. Comput.
 *    Appl. Math. 20, 1987) is taken.  Classes are numbered by their
 *    centroid's mean speed, slowest first.  Everything is a pure function of
 *    the inputs and the seed: the same bytes on every run.
 * 4. Per-class training segments: the windows of a class in input order,
 *    one after another; windows that follow each other in a cycle join
 *    seamlessly, others through a ramp at PATTERNS_JOIN_MPS2 (whole
 *    seconds; none when the speeds already agree), so the joined trace has
 *    no speed step.
 *
 * Output directory:
 *   windows.csv     cycle, t0_s, t1_s, the four features, class, distance
 *                   (normalised, to its class's centroid)
 *   centroids.csv   class, windows, seconds, the raw and the normalised
 *                   centroid
 *   class_K.csv     the class's training segments (time_s,speed_mps), a
 *                   cycle for 'pmopt optimize --cycle'
 *   segments.csv    class, piece, cycle, t0_s, t1_s, start_s (in class_K.csv),
 *                   join_s (the ramp before it)
 *   multiset.ini    the recognizer (multiset.h) with [class.K] params =
 *                   class_K/picked.ini: where the class's campaign and pick
 *                   put its set
 *   features.{gp,png,svg}   the windows in feature space by class
 * Every file is written to a temporary name and renamed; nothing is written
 * on bad input (everything is read and checked first).
 *
 * Errors (bad input, PMO_ERR_PARSE / PMO_ERR_ARG): no cycle, a cycle that
 * does not load, a cycle shorter than one window ("no window"), k larger
 * than the windows or than PM_MULTI_MAX_SETS, recognizer times that are
 * not whole samples or blocks.  Nothing here prints.
 */
#ifndef PMOPT_PATTERNS_H
#define PMOPT_PATTERNS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "multiset.h"
#include "pmo_status.h"

#define PATTERNS_MAX_CYCLES MULTISET_MAX_TRAINING
#define PATTERNS_K_AUTO_MAX 6
#define PATTERNS_RESTARTS 20
#define PATTERNS_MAX_ITER 300
#define PATTERNS_JOIN_MPS2 1.0

/* Defaults of the request (patterns_request_defaults). */
#define PATTERNS_WINDOW_S 120.0
#define PATTERNS_BLOCK_S 1.0
#define PATTERNS_TS_S 0.01
#define PATTERNS_V_STOP_MPS 0.5
#define PATTERNS_DWELL_S 60.0
#define PATTERNS_MARGIN 0.5

typedef struct patterns_request {
    const char *const *cycles;  /* CSV paths, n_cycles of them */
    size_t n_cycles;
    const char *out_dir;
    double window_s, block_s, ts_s, v_stop_mps;
    double dwell_s, margin;     /* the switching rule written into multiset.ini */
    size_t k;                   /* 0: chosen by the silhouette */
    uint64_t seed;
    const char *generator;      /* e.g. "pmopt 0.3.0", for the provenance */
} patterns_request;

void patterns_request_defaults(patterns_request *rq);

typedef struct patterns_window {
    size_t cycle;               /* index into the request's cycles */
    double t0_s, t1_s;
    double feat[PM_REC_N_FEATURES];
    size_t cls;                 /* 0-based */
    double dist;                /* normalised distance to its centroid */
} patterns_window;

typedef struct patterns_result {
    size_t n_windows;
    patterns_window *windows;   /* owned: patterns_result_free */
    size_t k;
    bool k_auto;
    double silhouette[PATTERNS_K_AUTO_MAX + 1]; /* per k tried (NaN otherwise) */
    double sse;                 /* within-class sum of squares, normalised */
    pmopt_multiset ms;          /* as written to multiset.ini */
    double centroid_raw[PM_MULTI_MAX_SETS][PM_REC_N_FEATURES];
    double segment_s[PM_MULTI_MAX_SETS];  /* duration of class_K.csv */
    size_t pieces[PM_MULTI_MAX_SETS];     /* pieces joined into it */
    bool plot_made;
    char plot_note[PMO_ERR_MSG_LEN];
} patterns_result;

/* Runs the whole of the above into '*out' (free with patterns_result_free,
 * also after an error). */
pmo_status campaign_patterns(const patterns_request *rq, patterns_result *out, pmo_err *err);
void patterns_result_free(patterns_result *r);

/* k-means on n points of dimension PM_REC_N_FEATURES (row-major 'z'):
 * the seeding and restarts above; 'cls' [n] gets each point's class,
 * 'centroid' [k][PM_REC_N_FEATURES] the means.  Returns the sum of squared
 * distances; NaN when k is 0 or above n (nothing written then).  Exposed for
 * the tests. */
double patterns_kmeans(const double *z, size_t n, size_t k, uint64_t seed, size_t *cls,
                       double *centroid);

/* Mean silhouette of a clustering (Euclidean distances; a point alone in
 * its class counts 0).  NaN for fewer than 2 classes in use. */
double patterns_silhouette(const double *z, size_t n, const size_t *cls, size_t k);

#endif /* PMOPT_PATTERNS_H */
