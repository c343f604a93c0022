/*
 * config.h -- the whole-program configuration of pmopt: one INI file
 * (configs/reference.ini is the reference) parsed by common/cfg into the
 * params structs of the modules.
 *
 * Sections so far:
 *   [config]  name                      (optional; default: the file's base name)
 *   [vehicle] veh_cfg_keys (plant/vehicle.h)
 *   [cycle]   source = nedc | FILE.csv  (a relative path is taken from the
 *             config file's directory), idle_lead_s (s of standstill before it)
 *   [sim]     ts_s (demand / controller sample period, s), soc_bat_init_frac,
 *             soc_sc_init_frac (the storages' SoCs at t = 0 where they are plant
 *             state: the sustaining formulation, simulate --charge-balance's
 *             reference)
 *   [battery] [supercap] [fuelcell]     component models (plant/battery.h, ...)
 *   [dcdc_fc] [dcdc_bat] [dcdc_sc]      the three converters (plant/dcdc.h)
 *   [plant_solver]                      CVODE tolerances (plant/plant.h)
 *   [objective] f1 = fuel | h2 | j_fc, formulation = penalty | sustaining,
 *             f2 = penalty | fc_degradation | bat_wear | i_bat_rms,
 *             sustain_tol_kJ, alpha, beta   (paper eq 49-53; campaign.h)
 *   [optimize] pop, generations, seed, threads, unmet_tol_kJ, f3, hv_ref_*,
 *             seed_nonoptimal, fix_unvisited
 *   [optimize.bounds] per decision variable: LO, HI or a fixed VALUE
 * Other modules add their sections in the one table in config.c.
 *
 * Errors: "FILE:LINE: what is wrong (what was expected)" in err->msg,
 * PMO_ERR_PARSE (also when the file cannot be read: bad input).  Nothing is
 * written to the output on error.  Not thread-affine; a loaded config is
 * read-only and may be shared.
 */
#ifndef PMOPT_CONFIG_H
#define PMOPT_CONFIG_H

#include <stdint.h>

#include "cfg.h"
#include "cycle.h"
#include "design.h"
#include "plant.h"
#include "pm.h"
#include "pmo_status.h"
#include "vehicle.h"

#define PMOPT_CONFIG_PATH_LEN 1024
/* Controller samples of one cycle at most (cycle duration / ts_s). */
#define PMOPT_MAX_SAMPLES 1.0e7
#define PMOPT_CONFIG_NAME_LEN 64

typedef struct pmopt_meta {
    char name[PMOPT_CONFIG_NAME_LEN];    /* run name for outputs and provenance */
} pmopt_meta;

typedef struct pmopt_cycle_spec {
    char source[PMOPT_CONFIG_PATH_LEN];  /* "nedc" or a CSV path as written in the file */
    double idle_lead_s;                  /* standstill prepended to the cycle */
} pmopt_cycle_spec;

typedef struct pmopt_sim {
    double ts_s;                         /* sample period of the demand and the controller */
    double soc_bat_init_frac;            /* battery SoC at t = 0 (inside its window) */
    double soc_sc_init_frac;             /* supercap SoC at t = 0 (inside its window) */
} pmopt_sim;

#define PMOPT_OBJ_NAME_LEN 16

/* [objective]: what the optimizer minimises (paper eq 49-53, campaign.h). */
typedef struct pmopt_objective {
    char f1[PMOPT_OBJ_NAME_LEN];  /* "fuel" (the hydrogen's energy, kJ; default), "h2" (eq 49,
                                     g) or "j_fc" (eq 50, the fuel cell's electric energy, kJ) */
    char formulation[PMOPT_OBJ_NAME_LEN]; /* "penalty" (the paper's: f2 the SoC penalty, the
                                     initial SoCs searched) or "sustaining" (|dE_store| <=
                                     sustain_tol_kJ a constraint, the SoCs from [sim]) */
    char f2[PMOPT_OBJ_NAME_LEN];  /* "penalty" (eq 51-53; the penalty formulation's only one),
                                     "fc_degradation", "bat_wear" or "i_bat_rms" (sustaining) */
    double sustain_tol_kJ;        /* |dE_store| allowed; NaN (absent): 0.5 % of the cycle's net
                                     demand energy */
    char sustain[PMOPT_OBJ_NAME_LEN]; /* "total" (SAE J1711: the storages' summed change) or
                                     "each" (every storage within the tolerance: a cycle that
                                     repeats, no energy moved from one storage to the other) */
    double alpha;  /* weight of |dSoC_bat| in f2 (eq 52) */
    double beta;   /* weight of |dSoC_sc| in f2 (eq 53) */
} pmopt_objective;

/* [optimize]: the campaign's budget and settings ('pmopt optimize'). */
typedef struct pmopt_optimize {
    size_t pop;            /* population N (even, >= 4) */
    size_t generations;    /* generations after the initial population */
    size_t seed;           /* random seed */
    size_t threads;        /* 0: all cores */
    double unmet_tol_kJ;   /* load energy allowed to go undelivered */
    char f3[16];           /* "none" or "i_bat_rms" (battery current RMS, an ageing proxy) */
    double hv_ref_f1;      /* hypervolume reference point; 0: automatic (see campaign.h) */
    double hv_ref_f2;
    double hv_ref_f3;
    bool seed_nonoptimal;  /* the initial population holds the built-in non-optimal set */
    bool fix_unvisited;    /* rows of modes the seed set never visits on the cycle are fixed
                              at the seed set's values */
} pmopt_optimize;

/* [optimize.bounds]: per decision variable 'LO, HI' (searched) or 'VALUE'
 * (fixed).  Keys: a field name of pm.h ("drive_normal.i_fcin_A", "b_min",
 * ...) or a row key ("i_fcin_A", ...) that applies to that column of every
 * mode; a field name wins over its row key.  Absent: the default bounds of
 * campaign.c.  n[k] is 0 (absent), 1 (fixed) or 2 (bounds). */
#define PMOPT_N_BOUND_KEYS (DESIGN_N_VEC + PM_ROW_WIDTH)
typedef struct pmopt_bounds_spec {
    double v[PMOPT_N_BOUND_KEYS][2];
    size_t n[PMOPT_N_BOUND_KEYS];
} pmopt_bounds_spec;

/* Key name of bounds entry k: the design field's name for k < DESIGN_N_VEC, then the
 * row keys in row order. */
const char *pmopt_bounds_key(size_t k);

/* --set overrides: at most PMOPT_MAX_SETS of "SECTION.KEY=VALUE", each
 * shorter than PMOPT_SET_LEN (so that a manifest records each on one line). */
#define PMOPT_MAX_SETS 16
#define PMOPT_SET_LEN 160

typedef struct pmopt_config {
    pmopt_meta meta;                     /* [config] */
    veh_params veh;                      /* [vehicle] */
    pmopt_cycle_spec cycle;              /* [cycle] */
    pmopt_sim sim;                       /* [sim] */
    plant_params plant;                  /* [battery] [supercap] [fuelcell] [dcdc_fc]
                                            [dcdc_bat] [dcdc_sc] [plant_solver] */
    pmopt_objective objective;           /* [objective] */
    pmopt_optimize optimize;             /* [optimize] */
    pmopt_bounds_spec bounds;            /* [optimize.bounds] */
    /* provenance, filled by pmopt_config_load */
    char path[PMOPT_CONFIG_PATH_LEN];    /* the file as given */
    char dir[PMOPT_CONFIG_PATH_LEN];     /* its directory ("." if none) */
    uint64_t content_hash;               /* FNV-1a 64 of the file's bytes */
    size_t n_sets;                       /* the --set overrides applied, as given */
    char sets[PMOPT_MAX_SETS][PMOPT_SET_LEN];
} pmopt_config;

/* The key table's entry of 'key' in [section] (cfg.h: type, range, unit,
 * meaning), NULL when the section or the key is not there: the one source
 * of the range of a command-line option that overrides a key (pmopt
 * optimize --pop is [optimize] pop).  Sections with a dot in their name
 * ([optimize.bounds], [mode.*]) are not in the table. */
const cfg_key *pmopt_config_key(const char *section, const char *key);

/* Built-in defaults (the reference values of every section). */
void pmopt_config_defaults(pmopt_config *cfg);

/* Defaults, then the file at 'path', then every section's validation.
 * '*cfg' is written only on success. */
pmo_status pmopt_config_load(const char *path, pmopt_config *cfg, pmo_err *err);

/* The same with overrides applied after the file and before the validation:
 * each sets[k] is "SECTION.KEY=VALUE" (the section named by the longest
 * prefix, so "optimize.bounds.b_min=0.3, 0.45" is [optimize.bounds]),
 * parsed and range-checked as the file's keys are.  Errors about an
 * override read "--set: SECTION.KEY=VALUE: what (expected ...)"; a rule of
 * a section that an override touched is reported as "--set: [section] ..."
 * (PMO_ERR_PARSE).  cfg->sets records them in order. */
pmo_status pmopt_config_load_set(const char *path, const char *const *sets, size_t n_sets,
                                 pmopt_config *cfg, pmo_err *err);

/* The cycle to run: 'override_csv' (a CSV path taken as given, used as is,
 * without idle lead) when not NULL, else the config's [cycle] (NEDC or CSV
 * relative to the config's directory, then idle_lead_s prepended).  More
 * than PMOPT_MAX_SAMPLES samples at [sim] ts_s: PMO_ERR_PARSE at ts_s.  The
 * caller frees '*out' with cycle_free.  CSV errors as in cycle_load_csv. */
pmo_status pmopt_config_load_cycle(const pmopt_config *cfg, const char *override_csv, cycle *out,
                                   pmo_err *err);

/* The cycle file pmopt_config_load_cycle reads, as an absolute path when it
 * can be resolved ("nedc" for the built-in cycle) into 'buf' of 'cap' bytes:
 * a run records it, so that a study finds the cycle from anywhere. */
void pmopt_config_cycle_file(const pmopt_config *cfg, const char *override_csv, char *buf,
                             size_t cap);

/* FNV-1a 64-bit hash of the bytes of the file at 'path' (provenance of
 * generated files and reports). */
pmo_status pmopt_config_file_hash(const char *path, uint64_t *hash, pmo_err *err);

#endif /* PMOPT_CONFIG_H */
