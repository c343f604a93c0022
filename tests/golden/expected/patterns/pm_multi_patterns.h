/*
 * pm_patterns_multi -- 2 controller parameter sets and their drive-pattern
 * recognizer for controller/pm_multi.h (struct pm_multi_params), generated
 * by pmopt codegen (version), multi-set header format 1.  Do not edit: regenerate
 * it from the multi-set file with 'pmopt codegen'.
 *
 * Provenance
 *   multi-set file: multiset.ini
 *   file hash:      0xdbf5a5c752853966 (FNV-1a 64 of the file's bytes)
 *   source:         pmopt (version) patterns: 2 cycles, 20 windows of 120 s, k = 2
 *                   (given), seed 1
 *   class 1 set:    class_1/picked.ini
 *                   file hash 0xe98d04bbf0b7efae
 *                   run=reference/run row=2 by=sustaining=1000
 *                   f1_fuel_kJ=10113.39109 f2_penalty=0.09924415418 config=reference
 *                   config_hash=c9b2e30487d46737 seed=1 dyn_f1_fuel_kJ=10113.37792
 *                   dyn_f2_pe...
 *   class 2 set:    class_2/picked.ini
 *                   file hash 0xe98d04bbf0b7efae
 *                   run=reference/run row=2 by=sustaining=1000
 *                   f1_fuel_kJ=10113.39109 f2_penalty=0.09924415418 config=reference
 *                   config_hash=c9b2e30487d46737 seed=1 dyn_f1_fuel_kJ=10113.37792
 *                   dyn_f2_pe...
 *
 * Use: include "pm_multi.h" and this header in one translation unit, then
 *     pm_multi_state st; uint32_t bad_set; size_t bad_field;
 *     if (pm_multi_init(&st, &pm_patterns_multi, &bad_set, &bad_field) == PM_OK) {
 *         every ts_s: pm_multi_step(&st, &pm_patterns_multi, &in, v_mps, &out);
 *     }
 * with v_mps the vehicle speed.  Recognizer (pm_multi.h): blocks of 100
 * samples (1 s), a window of 120 blocks (120 s), features v_mean_mps,
 * v_max_mps, a_pos_mps2, stop_frac (standstill below 0.5 m/s), normalised,
 * the nearest of the 2 centroids; the set switches at a block end when the
 * nearest class is another, at least 60 blocks (60 s) have passed since the
 * last switch and its squared distance plus the margin 0.5 is below the
 * active class's.  Set 1 is in use until the window is first full.
 * Every value is a C99 hexadecimal floating constant (exact).
 *
 * PM_PATTERNS_CHECKSUM: FNV-1a 64 from 0xcbf29ce484222325 over the binary64 bit
 * patterns (8 bytes each, least significant first) of every set's 94
 * values in pm_field() order, set 1 first; then n_sets, block_samples,
 * window_blocks, dwell_blocks, initial_set (4 bytes each); then ts_s,
 * v_stop_mps, margin, feat_mean[0..3], feat_scale[0..3] and the centroids
 * row by row, as the sets' values:
 *     for each byte b: h = (h ^ b) * 0x100000001b3  (modulo 2^64).
 * PM_PATTERNS_SET_K_CHECKSUM: set K's own checksum (that of its single-set header).
 */
#ifndef PM_PATTERNS_H
#define PM_PATTERNS_H

#include "pm_multi.h"

#define PM_PATTERNS_FORMAT_VERSION 1
#define PM_PATTERNS_LAYOUT_VERSION 2
#define PM_PATTERNS_MULTI_LAYOUT_VERSION 1
#if !defined(PM_PARAMS_LAYOUT_VERSION) || PM_PARAMS_LAYOUT_VERSION != 2 || \
    PM_N_MODES != 14 || PM_ROW_WIDTH != 6 || PM_N_VEC != 90 || PM_N_FIELDS != 94 || \
    !defined(PM_MULTI_LAYOUT_VERSION) || PM_MULTI_LAYOUT_VERSION != 1 || \
    PM_REC_N_FEATURES != 4 || PM_MULTI_MAX_SETS < 2 || PM_REC_MAX_BLOCKS < 120 || \
    PM_REC_MAX_BLOCK_SAMPLES < 100
#error "pm_patterns_multi was generated for another pm_params or pm_multi_params layout: regenerate it with pmopt codegen"
#endif

#define PM_PATTERNS_N_SETS 2          /* parameter sets, one per class */
#define PM_PATTERNS_N_FEATURES 4      /* recognizer features */
#define PM_PATTERNS_BLOCK_SAMPLES 100u /* samples per block */
#define PM_PATTERNS_WINDOW_BLOCKS 120u /* blocks per window */
#define PM_PATTERNS_DWELL_BLOCKS 60u  /* least blocks between switches */

#define PM_PATTERNS_CHECKSUM 0xd70fdbd355d9b971u
#define PM_PATTERNS_SET_1_CHECKSUM 0xdef89303b896dd9eu
#define PM_PATTERNS_SET_2_CHECKSUM 0xdef89303b896dd9eu

/* class 1 */
static const pm_params pm_patterns_set_1 = {
    .rows = {
        /* mode 1 drive_both_low (drive, bat_low and sc_low): FC maximum power, charges both storages */
        [0] = {
            .i_fcin_A           = 0x1.6p+3,                /* 11 [A] */
            .powersplit         = 0x1p-1,                  /* 0.5 [1] */
            .i_bat_max_A        = 0x1.ep+4,                /* 30 [A] */
            .i_bat_min_A        = -0x1.ep+4,               /* -30 [A] */
            .ratelimit_fc_Aps   = 0x1p-1,                  /* 0.5 [A/s] */
            .ratelimit_bat_Aps  = 0x1.4p+3,                /* 10 [A/s] */
        },
        /* mode 2 drive_bat_low (drive, bat_low): FC high, battery recharged, supercap covers the peaks */
        [1] = {
            .i_fcin_A           = 0x1.4p+3,                /* 10 [A] */
            .powersplit         = 0x1p-1,                  /* 0.5 [1] */
            .i_bat_max_A        = 0x1.4p+3,                /* 10 [A] */
            .i_bat_min_A        = -0x1.ep+4,               /* -30 [A] */
            .ratelimit_fc_Aps   = 0x1p-1,                  /* 0.5 [A/s] */
            .ratelimit_bat_Aps  = 0x1.4p+3,                /* 10 [A/s] */
        },
        /* mode 3 drive_sc_low (drive, sc_low): battery (Powersplit > 1) and FC recharge the supercap */
        [2] = {
            .i_fcin_A           = 0x1.2p+3,                /* 9 [A] */
            .powersplit         = 0x1.3333333333333p+0,    /* 1.2 [1] */
            .i_bat_max_A        = 0x1.ep+4,                /* 30 [A] */
            .i_bat_min_A        = -0x1.ep+4,               /* -30 [A] */
            .ratelimit_fc_Aps   = 0x1p-1,                  /* 0.5 [A/s] */
            .ratelimit_bat_Aps  = 0x1.4p+3,                /* 10 [A/s] */
        },
        /* mode 4 drive_high (drive, bat_high or sc_high): FC low, the storages deliver */
        [3] = {
            .i_fcin_A           = 0x1.8p+1,                /* 3 [A] */
            .powersplit         = 0x1p-1,                  /* 0.5 [1] */
            .i_bat_max_A        = 0x1.ep+4,                /* 30 [A] */
            .i_bat_min_A        = -0x1.4p+3,               /* -10 [A] */
            .ratelimit_fc_Aps   = 0x1p-1,                  /* 0.5 [A/s] */
            .ratelimit_bat_Aps  = 0x1.4p+3,                /* 10 [A/s] */
        },
        /* mode 5 drive_normal (drive, otherwise): FC near its efficient point, storages share the rest */
        [4] = {
            .i_fcin_A           = 0x1.2p+3,                /* 9 [A] */
            .powersplit         = 0x1.999999999999ap-2,    /* 0.40000000000000002 [1] */
            .i_bat_max_A        = 0x1.ep+4,                /* 30 [A] */
            .i_bat_min_A        = -0x1.ep+4,               /* -30 [A] */
            .ratelimit_fc_Aps   = 0x1p-1,                  /* 0.5 [A/s] */
            .ratelimit_bat_Aps  = 0x1.4p+3,                /* 10 [A/s] */
        },
        /* mode 6 brake_sc (brake, not sc_above): recuperation and FC surplus into the supercap first */
        [5] = {
            .i_fcin_A           = 0x1.4p+2,                /* 5 [A] */
            .powersplit         = 0x0p+0,                  /* 0 [1] */
            .i_bat_max_A        = 0x1.ep+4,                /* 30 [A] */
            .i_bat_min_A        = -0x1.ep+4,               /* -30 [A] */
            .ratelimit_fc_Aps   = 0x1p-1,                  /* 0.5 [A/s] */
            .ratelimit_bat_Aps  = 0x1.4p+3,                /* 10 [A/s] */
        },
        /* mode 7 brake_sc_top (brake, sc_above and not sc_high): FC ramps down, supercap takes recuperation up to SC_max */
        [6] = {
            .i_fcin_A           = 0x1p+1,                  /* 2 [A] */
            .powersplit         = 0x1.999999999999ap-3,    /* 0.20000000000000001 [1] */
            .i_bat_max_A        = 0x1.ep+4,                /* 30 [A] */
            .i_bat_min_A        = -0x1.ep+4,               /* -30 [A] */
            .ratelimit_fc_Aps   = 0x1p-1,                  /* 0.5 [A/s] */
            .ratelimit_bat_Aps  = 0x1.4p+3,                /* 10 [A/s] */
        },
        /* mode 8 brake_bat (brake, sc_high and not bat_high): supercap full: recuperation into the battery */
        [7] = {
            .i_fcin_A           = 0x0p+0,                  /* 0 [A] */
            .powersplit         = 0x1p+0,                  /* 1 [1] */
            .i_bat_max_A        = 0x1.ep+4,                /* 30 [A] */
            .i_bat_min_A        = -0x1.ep+4,               /* -30 [A] */
            .ratelimit_fc_Aps   = 0x1p-1,                  /* 0.5 [A/s] */
            .ratelimit_bat_Aps  = 0x1.4p+3,                /* 10 [A/s] */
        },
        /* mode 9 brake_full (brake, sc_high and bat_high): both full: FC off, the rest shared */
        [8] = {
            .i_fcin_A           = 0x0p+0,                  /* 0 [A] */
            .powersplit         = 0x1p-1,                  /* 0.5 [1] */
            .i_bat_max_A        = 0x1.ep+4,                /* 30 [A] */
            .i_bat_min_A        = -0x1.ep+4,               /* -30 [A] */
            .ratelimit_fc_Aps   = 0x1p-1,                  /* 0.5 [A/s] */
            .ratelimit_bat_Aps  = 0x1.4p+3,                /* 10 [A/s] */
        },
        /* mode 10 stand_sc_low (stand, sc_below): FC charges the supercap into its optimal window */
        [9] = {
            .i_fcin_A           = 0x1p+3,                  /* 8 [A] */
            .powersplit         = 0x0p+0,                  /* 0 [1] */
            .i_bat_max_A        = 0x1.ep+4,                /* 30 [A] */
            .i_bat_min_A        = -0x1.ep+4,               /* -30 [A] */
            .ratelimit_fc_Aps   = 0x1p-1,                  /* 0.5 [A/s] */
            .ratelimit_bat_Aps  = 0x1.4p+3,                /* 10 [A/s] */
        },
        /* mode 11 stand_sc_high (stand, sc_above and not bat_high): supercap discharged into the battery down to its optimal window */
        [10] = {
            .i_fcin_A           = 0x1p+0,                  /* 1 [A] */
            .powersplit         = 0x1.8p+1,                /* 3 [1] */
            .i_bat_max_A        = 0x1.ep+4,                /* 30 [A] */
            .i_bat_min_A        = -0x1.ep+4,               /* -30 [A] */
            .ratelimit_fc_Aps   = 0x1p-1,                  /* 0.5 [A/s] */
            .ratelimit_bat_Aps  = 0x1.4p+3,                /* 10 [A/s] */
        },
        /* mode 12 stand_bat_low (stand, bat_low): FC recharges the battery */
        [11] = {
            .i_fcin_A           = 0x1p+3,                  /* 8 [A] */
            .powersplit         = 0x1p+0,                  /* 1 [1] */
            .i_bat_max_A        = 0x1.ep+4,                /* 30 [A] */
            .i_bat_min_A        = -0x1.ep+4,               /* -30 [A] */
            .ratelimit_fc_Aps   = 0x1p-1,                  /* 0.5 [A/s] */
            .ratelimit_bat_Aps  = 0x1.4p+3,                /* 10 [A/s] */
        },
        /* mode 13 stand_normal (stand, not bat_high): FC at a low efficient current, the split decides where it goes */
        [12] = {
            .i_fcin_A           = 0x1.8p+1,                /* 3 [A] */
            .powersplit         = 0x1p+0,                  /* 1 [1] */
            .i_bat_max_A        = 0x1.ep+4,                /* 30 [A] */
            .i_bat_min_A        = -0x1.ep+4,               /* -30 [A] */
            .ratelimit_fc_Aps   = 0x1p-1,                  /* 0.5 [A/s] */
            .ratelimit_bat_Aps  = 0x1.4p+3,                /* 10 [A/s] */
        },
        /* mode 14 stand_hold (stand, otherwise (bat_high)): FC off, nothing moves */
        [13] = {
            .i_fcin_A           = 0x0p+0,                  /* 0 [A] */
            .powersplit         = 0x1p-1,                  /* 0.5 [1] */
            .i_bat_max_A        = 0x1.ep+4,                /* 30 [A] */
            .i_bat_min_A        = -0x1.ep+4,               /* -30 [A] */
            .ratelimit_fc_Aps   = 0x1p-1,                  /* 0.5 [A/s] */
            .ratelimit_bat_Aps  = 0x1.4p+3,                /* 10 [A/s] */
        },
    },
    /* mode-independent boundaries, SoC fractions */
    .b_min              = 0x1.999999999999ap-2,    /* 0.40000000000000002 [soc] */
    .b_max              = 0x1.999999999999ap-1,    /* 0.80000000000000004 [soc] */
    .sc_min             = 0x1.3333333333333p-2,    /* 0.29999999999999999 [soc] */
    .sc_max             = 0x1.ccccccccccccdp-1,    /* 0.90000000000000002 [soc] */
    .sc_opt_low         = 0x1p-1,                  /* 0.5 [soc] */
    .sc_opt_high        = 0x1.8p-1,                /* 0.75 [soc] */
    /* fixed settings (not decision variables) */
    .ts_s               = 0x1.47ae147ae147bp-7,    /* 0.01 [s] */
    .i_deadband_A       = 0x1p-1,                  /* 0.5 [A] */
    .i_hyst_A           = 0x1p-2,                  /* 0.25 [A] */
    .soc_hyst           = 0x1.47ae147ae147bp-6,    /* 0.02 [soc] */
};

/* class 2 */
static const pm_params pm_patterns_set_2 = {
    .rows = {
        /* mode 1 drive_both_low (drive, bat_low and sc_low): FC maximum power, charges both storages */
        [0] = {
            .i_fcin_A           = 0x1.6p+3,                /* 11 [A] */
            .powersplit         = 0x1p-1,                  /* 0.5 [1] */
            .i_bat_max_A        = 0x1.ep+4,                /* 30 [A] */
            .i_bat_min_A        = -0x1.ep+4,               /* -30 [A] */
            .ratelimit_fc_Aps   = 0x1p-1,                  /* 0.5 [A/s] */
            .ratelimit_bat_Aps  = 0x1.4p+3,                /* 10 [A/s] */
        },
        /* mode 2 drive_bat_low (drive, bat_low): FC high, battery recharged, supercap covers the peaks */
        [1] = {
            .i_fcin_A           = 0x1.4p+3,                /* 10 [A] */
            .powersplit         = 0x1p-1,                  /* 0.5 [1] */
            .i_bat_max_A        = 0x1.4p+3,                /* 10 [A] */
            .i_bat_min_A        = -0x1.ep+4,               /* -30 [A] */
            .ratelimit_fc_Aps   = 0x1p-1,                  /* 0.5 [A/s] */
            .ratelimit_bat_Aps  = 0x1.4p+3,                /* 10 [A/s] */
        },
        /* mode 3 drive_sc_low (drive, sc_low): battery (Powersplit > 1) and FC recharge the supercap */
        [2] = {
            .i_fcin_A           = 0x1.2p+3,                /* 9 [A] */
            .powersplit         = 0x1.3333333333333p+0,    /* 1.2 [1] */
            .i_bat_max_A        = 0x1.ep+4,                /* 30 [A] */
            .i_bat_min_A        = -0x1.ep+4,               /* -30 [A] */
            .ratelimit_fc_Aps   = 0x1p-1,                  /* 0.5 [A/s] */
            .ratelimit_bat_Aps  = 0x1.4p+3,                /* 10 [A/s] */
        },
        /* mode 4 drive_high (drive, bat_high or sc_high): FC low, the storages deliver */
        [3] = {
            .i_fcin_A           = 0x1.8p+1,                /* 3 [A] */
            .powersplit         = 0x1p-1,                  /* 0.5 [1] */
            .i_bat_max_A        = 0x1.ep+4,                /* 30 [A] */
            .i_bat_min_A        = -0x1.4p+3,               /* -10 [A] */
            .ratelimit_fc_Aps   = 0x1p-1,                  /* 0.5 [A/s] */
            .ratelimit_bat_Aps  = 0x1.4p+3,                /* 10 [A/s] */
        },
        /* mode 5 drive_normal (drive, otherwise): FC near its efficient point, storages share the rest */
        [4] = {
            .i_fcin_A           = 0x1.2p+3,                /* 9 [A] */
            .powersplit         = 0x1.999999999999ap-2,    /* 0.40000000000000002 [1] */
            .i_bat_max_A        = 0x1.ep+4,                /* 30 [A] */
            .i_bat_min_A        = -0x1.ep+4,               /* -30 [A] */
            .ratelimit_fc_Aps   = 0x1p-1,                  /* 0.5 [A/s] */
            .ratelimit_bat_Aps  = 0x1.4p+3,                /* 10 [A/s] */
        },
        /* mode 6 brake_sc (brake, not sc_above): recuperation and FC surplus into the supercap first */
        [5] = {
            .i_fcin_A           = 0x1.4p+2,                /* 5 [A] */
            .powersplit         = 0x0p+0,                  /* 0 [1] */
            .i_bat_max_A        = 0x1.ep+4,                /* 30 [A] */
            .i_bat_min_A        = -0x1.ep+4,               /* -30 [A] */
            .ratelimit_fc_Aps   = 0x1p-1,                  /* 0.5 [A/s] */
            .ratelimit_bat_Aps  = 0x1.4p+3,                /* 10 [A/s] */
        },
        /* mode 7 brake_sc_top (brake, sc_above and not sc_high): FC ramps down, supercap takes recuperation up to SC_max */
        [6] = {
            .i_fcin_A           = 0x1p+1,                  /* 2 [A] */
            .powersplit         = 0x1.999999999999ap-3,    /* 0.20000000000000001 [1] */
            .i_bat_max_A        = 0x1.ep+4,                /* 30 [A] */
            .i_bat_min_A        = -0x1.ep+4,               /* -30 [A] */
            .ratelimit_fc_Aps   = 0x1p-1,                  /* 0.5 [A/s] */
            .ratelimit_bat_Aps  = 0x1.4p+3,                /* 10 [A/s] */
        },
        /* mode 8 brake_bat (brake, sc_high and not bat_high): supercap full: recuperation into the battery */
        [7] = {
            .i_fcin_A           = 0x0p+0,                  /* 0 [A] */
            .powersplit         = 0x1p+0,                  /* 1 [1] */
            .i_bat_max_A        = 0x1.ep+4,                /* 30 [A] */
            .i_bat_min_A        = -0x1.ep+4,               /* -30 [A] */
            .ratelimit_fc_Aps   = 0x1p-1,                  /* 0.5 [A/s] */
            .ratelimit_bat_Aps  = 0x1.4p+3,                /* 10 [A/s] */
        },
        /* mode 9 brake_full (brake, sc_high and bat_high): both full: FC off, the rest shared */
        [8] = {
            .i_fcin_A           = 0x0p+0,                  /* 0 [A] */
            .powersplit         = 0x1p-1,                  /* 0.5 [1] */
            .i_bat_max_A        = 0x1.ep+4,                /* 30 [A] */
            .i_bat_min_A        = -0x1.ep+4,               /* -30 [A] */
            .ratelimit_fc_Aps   = 0x1p-1,                  /* 0.5 [A/s] */
            .ratelimit_bat_Aps  = 0x1.4p+3,                /* 10 [A/s] */
        },
        /* mode 10 stand_sc_low (stand, sc_below): FC charges the supercap into its optimal window */
        [9] = {
            .i_fcin_A           = 0x1p+3,                  /* 8 [A] */
            .powersplit         = 0x0p+0,                  /* 0 [1] */
            .i_bat_max_A        = 0x1.ep+4,                /* 30 [A] */
            .i_bat_min_A        = -0x1.ep+4,               /* -30 [A] */
            .ratelimit_fc_Aps   = 0x1p-1,                  /* 0.5 [A/s] */
            .ratelimit_bat_Aps  = 0x1.4p+3,                /* 10 [A/s] */
        },
        /* mode 11 stand_sc_high (stand, sc_above and not bat_high): supercap discharged into the battery down to its optimal window */
        [10] = {
            .i_fcin_A           = 0x1p+0,                  /* 1 [A] */
            .powersplit         = 0x1.8p+1,                /* 3 [1] */
            .i_bat_max_A        = 0x1.ep+4,                /* 30 [A] */
            .i_bat_min_A        = -0x1.ep+4,               /* -30 [A] */
            .ratelimit_fc_Aps   = 0x1p-1,                  /* 0.5 [A/s] */
            .ratelimit_bat_Aps  = 0x1.4p+3,                /* 10 [A/s] */
        },
        /* mode 12 stand_bat_low (stand, bat_low): FC recharges the battery */
        [11] = {
            .i_fcin_A           = 0x1p+3,                  /* 8 [A] */
            .powersplit         = 0x1p+0,                  /* 1 [1] */
            .i_bat_max_A        = 0x1.ep+4,                /* 30 [A] */
            .i_bat_min_A        = -0x1.ep+4,               /* -30 [A] */
            .ratelimit_fc_Aps   = 0x1p-1,                  /* 0.5 [A/s] */
            .ratelimit_bat_Aps  = 0x1.4p+3,                /* 10 [A/s] */
        },
        /* mode 13 stand_normal (stand, not bat_high): FC at a low efficient current, the split decides where it goes */
        [12] = {
            .i_fcin_A           = 0x1.8p+1,                /* 3 [A] */
            .powersplit         = 0x1p+0,                  /* 1 [1] */
            .i_bat_max_A        = 0x1.ep+4,                /* 30 [A] */
            .i_bat_min_A        = -0x1.ep+4,               /* -30 [A] */
            .ratelimit_fc_Aps   = 0x1p-1,                  /* 0.5 [A/s] */
            .ratelimit_bat_Aps  = 0x1.4p+3,                /* 10 [A/s] */
        },
        /* mode 14 stand_hold (stand, otherwise (bat_high)): FC off, nothing moves */
        [13] = {
            .i_fcin_A           = 0x0p+0,                  /* 0 [A] */
            .powersplit         = 0x1p-1,                  /* 0.5 [1] */
            .i_bat_max_A        = 0x1.ep+4,                /* 30 [A] */
            .i_bat_min_A        = -0x1.ep+4,               /* -30 [A] */
            .ratelimit_fc_Aps   = 0x1p-1,                  /* 0.5 [A/s] */
            .ratelimit_bat_Aps  = 0x1.4p+3,                /* 10 [A/s] */
        },
    },
    /* mode-independent boundaries, SoC fractions */
    .b_min              = 0x1.999999999999ap-2,    /* 0.40000000000000002 [soc] */
    .b_max              = 0x1.999999999999ap-1,    /* 0.80000000000000004 [soc] */
    .sc_min             = 0x1.3333333333333p-2,    /* 0.29999999999999999 [soc] */
    .sc_max             = 0x1.ccccccccccccdp-1,    /* 0.90000000000000002 [soc] */
    .sc_opt_low         = 0x1p-1,                  /* 0.5 [soc] */
    .sc_opt_high        = 0x1.8p-1,                /* 0.75 [soc] */
    /* fixed settings (not decision variables) */
    .ts_s               = 0x1.47ae147ae147bp-7,    /* 0.01 [s] */
    .i_deadband_A       = 0x1p-1,                  /* 0.5 [A] */
    .i_hyst_A           = 0x1p-2,                  /* 0.25 [A] */
    .soc_hyst           = 0x1.47ae147ae147bp-6,    /* 0.02 [soc] */
};

static const pm_multi_params pm_patterns_multi = {
    .n_sets = 2u,
    .sets = { &pm_patterns_set_1, &pm_patterns_set_2 },
    .rec = {
        .block_samples = 100u, /* 1 s */
        .window_blocks = 120u, /* 120 s */
        .dwell_blocks = 60u, /* 60 s */
        .initial_set = 0u, /* class 1 */
        .ts_s         = 0x1.47ae147ae147bp-7,    /* 0.01 [s] */
        .v_stop_mps   = 0x1p-1,                  /* 0.5 [m/s] */
        .margin       = 0x1p-1,                  /* 0.5 [normalised squared distance] */
        .feat_mean = { 0x1.14bbb9ecaea2cp+3, 0x1.f22253111f0c5p+3, 0x1.56f0c30485593p-3, 0x1.c2ceb622adf18p-3 }, /* v_mean_mps, v_max_mps, a_pos_mps2, stop_frac */
            /* = 8.6479158041666651 15.566690000000003 0.16745140416666668 0.22012083333333332 */
        .feat_scale = { 0x1.c3da3d07da965p-3, 0x1.8bef6d6bea53bp-3, 0x1.0463d02a6dc06p+4, 0x1.f1e6506d600d2p+2 }, /* 1 / the training windows' spread */
            /* = 0.22063110046594683 0.193327765327277 16.274368444192099 7.7796822612874212 */
        .centroid = {
            [0] = { -0x1.a7a322f9e9a8fp-2, -0x1.20b8d8b74836ap-2, 0x1.5b9ee764a8069p-2, 0x1.6937c8d8c54bbp-2 }, /* class 1, normalised: -0.41370825434061315 -0.28195513361611424 0.33947335769517523 0.35275186369956274 */
            [1] = { 0x1.a7a322f9e9a9ap+0, 0x1.20b8d8b748363p+0, -0x1.5b9ee764a8068p+0, -0x1.6937c8d8c54bap+0 }, /* class 2, normalised: 1.654833017362455 1.1278205344644554 -1.3578934307807007 -1.4110074547982507 */
        },
    },
};

#endif /* PM_PATTERNS_H */
