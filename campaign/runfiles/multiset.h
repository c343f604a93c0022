/*
 * multiset.h -- the multi-set file: N controller parameter sets, one per
 * drive-pattern class, with the online recognizer that chooses among them
 * (controller/pm_multi.h).  'pmopt patterns' writes it (with the class
 * sets still to be tuned, each named by its path), 'pmopt codegen' turns it
 * into one C header, 'pmopt evaluate' runs it in closed loop.
 *
 *   [multiset]
 *   source        = ...   free text (provenance)
 *   n_classes     = N     1 .. PM_MULTI_MAX_SETS
 *   ts_s          = 0.01  the controller's sample time (every set's ts_s)
 *   block_s       = 1     a whole number of samples
 *   window_s      = 120   a whole number of blocks, at most PM_REC_MAX_BLOCKS
 *   dwell_s       = 60    least time between two switches, whole blocks
 *   margin        = 0.5   switching hysteresis (normalised squared distance)
 *   v_stop_mps    = 0.5   standstill below this speed
 *   initial_class = 1     the class in use until the window is first full
 *   [normalisation]
 *   mean  = m0, m1, m2, m3   the training windows' feature means
 *   scale = s0, s1, s2, s3   1 / their standard deviations, > 0
 *   [class.K]             K = 1 .. N, each exactly once
 *   centroid = z0, z1, z2, z3   normalised
 *   params   = PATH       the class's parameter file (params_io.h), relative
 *                         to this file's directory unless absolute
 *   segment  = PATH       optional: its training segments (a cycle CSV)
 *   windows, seconds      optional: its training windows and their time
 *   [training]            optional: cycle_1 .. cycle_64 = "NAME HASH", the
 *                         training cycles' file names and the FNV-1a 64 of
 *                         their bytes (0x + 16 hex digits)
 * The features are those of pm_multi.h in its order (v_mean_mps,
 * v_max_mps, a_pos_mps2, stop_frac).  Numbers are written with %.17g, so
 * that a written file reads back to the same bits.
 *
 * Errors (bad input, PMO_ERR_PARSE): "FILE:LINE: what is wrong (what was
 * expected)", among them a class section missing or beyond n_classes, a
 * list of other than 4 values, times that are not whole samples or
 * blocks, a parameter file that does not load, sets whose fixed settings
 * differ or whose ts_s is not the file's, and anything pm_multi_validate
 * rejects.  Nothing here prints; reentrant.
 */
#ifndef PMOPT_MULTISET_H
#define PMOPT_MULTISET_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "params_io.h"
#include "pm_multi.h"
#include "pmo_status.h"

#define MULTISET_PATH_LEN 1024
#define MULTISET_MAX_TRAINING 64
#define MULTISET_NAME_LEN 128

/* Feature names in pm_multi.h's order (column names). */
const char *multiset_feature_name(size_t f);

typedef struct pmopt_multiset {
    char source[PMOPT_PROVENANCE_LEN];
    size_t n_classes;
    double ts_s, block_s, window_s, dwell_s;
    double margin, v_stop_mps;
    size_t initial_class;                         /* 1-based */
    double mean[PM_REC_N_FEATURES];
    double scale[PM_REC_N_FEATURES];
    double centroid[PM_MULTI_MAX_SETS][PM_REC_N_FEATURES];
    char params[PM_MULTI_MAX_SETS][MULTISET_PATH_LEN];  /* as written in the file */
    char segment[PM_MULTI_MAX_SETS][MULTISET_PATH_LEN]; /* "" if none */
    size_t windows[PM_MULTI_MAX_SETS];
    double seconds[PM_MULTI_MAX_SETS];
    size_t n_training;
    char training_name[MULTISET_MAX_TRAINING][MULTISET_NAME_LEN];
    uint64_t training_hash[MULTISET_MAX_TRAINING];
    /* filled by multiset_read */
    char path[MULTISET_PATH_LEN];                 /* the file as given */
    uint64_t file_hash;                           /* FNV-1a 64 of its bytes */
    char params_path[PM_MULTI_MAX_SETS][MULTISET_PATH_LEN]; /* resolved */
    pmopt_params_file sets[PM_MULTI_MAX_SETS];    /* the loaded parameter files */
    uint64_t set_hash[PM_MULTI_MAX_SETS];         /* FNV-1a 64 of each file's bytes */
} pmopt_multiset;

/* true when 'path' is a multi-set file (it has a [multiset] section); false
 * for anything else, including a file that cannot be read. */
bool multiset_is_file(const char *path);

/* Reads the file and every class's parameter file and checks them (above).
 * '*out' (large: allocate it) is written on success. */
pmo_status multiset_read(const char *path, pmopt_multiset *out, pmo_err *err);

/* The controller's view of a read multi-set: the sets point into 'ms' (which
 * must outlive 'mp'), the times in samples and blocks.  'ms' must have
 * passed multiset_read. */
void multiset_params(const pmopt_multiset *ms, pm_multi_params *mp);

/* The recognizer's data alone (block, window, dwell in samples and blocks;
 * no sets) from the fields of 'ms' (used before the sets exist).  Errors:
 * times that are not whole samples or blocks, a window beyond
 * PM_REC_MAX_BLOCKS (PMO_ERR_RANGE; message without a file name). */
pmo_status multiset_rec_params(const pmopt_multiset *ms, pm_rec_params *rp, pmo_err *err);

/* Writes the fields of 'ms' (not the loaded sets) as a multi-set file,
 * atomically. */
pmo_status multiset_write(const char *path, const pmopt_multiset *ms, pmo_err *err);

#endif /* PMOPT_MULTISET_H */
