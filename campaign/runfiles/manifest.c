/*
 * manifest.c -- the reader and writer of RUN/manifest.ini (manifest.h).
 */
#include "manifest.h"

#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cfg.h"
#include "pmo_io.h"

#define MANIFEST_MAX_BYTES ((size_t)1 << 20)
/* an absent integer key keeps this value (a parsed one is at most 1e15) */
#define MANIFEST_ABSENT SIZE_MAX

/* The [run] keys this version reads; the others are skipped. */
static const char *const manifest_run_keys[] = {
    "config",    "config_file", "config_hash", "pmopt_version", "seed",      "pop",
    "generations", "generation", "threads",   "evaluations",   "failures",  "dyn_runs",
    "dyn_failures", "wall_s",    "status",    "f1",            "n_obj",     "n_free_vars",
    "overrides", "cycle",       "cycle_file", "cycle_hash", "hv_ref",
    "set_1", "set_2", "set_3", "set_4", "set_5", "set_6", "set_7", "set_8", "set_9", "set_10",
    "set_11", "set_12", "set_13", "set_14", "set_15", "set_16",
    "formulation", "f2", "sustain", "sustain_tol_kJ", "demand_kJ", "sustain_quantity", "sustain_slope",
    "sustain_intercept", "sustain_r2", "sustain_points", "sustain_slope_bat", "sustain_slope_sc",
    "sustain_intercept_each", "sustain_r2_each", "nonopt_f1", "nonopt_de_store_kJ",
    "nonopt_f1_sustain", "bench_dp_f1", "bench_dp_fast_f1", "bench_ecms_f1", "bench_ecms_s",
    "seed_nonoptimal", "seeds", "fix_unvisited", "fixed_modes"};

static bool manifest_run_key_known(const char *key, size_t len)
{
    for (size_t i = 0; i < sizeof manifest_run_keys / sizeof manifest_run_keys[0]; ++i) {
        if (strlen(manifest_run_keys[i]) == len && strncmp(key, manifest_run_keys[i], len) == 0) {
            return true;
        }
    }
    return false;
}

/*
 * Blanks (in place, keeping the line count so that cfg's line numbers stay
 * right) every line of a section other than [run] and [settings], and the
 * lines of [run] keys that this version does not know, with their indented
 * continuation lines.
 */
static void manifest_filter(char *text, size_t len)
{
    enum { KEEP_ALL, DROP_ALL, RUN } where = KEEP_ALL;
    bool dropping_value = false;
    size_t pos = 0;
    while (pos < len) {
        char *line = text + pos;
        char *nl = memchr(line, '\n', len - pos);
        size_t n = nl != NULL ? (size_t)(nl - line) : len - pos;
        pos += n + (nl != NULL ? 1 : 0);
        size_t s = 0;
        while (s < n && (line[s] == ' ' || line[s] == '\t' || line[s] == '\r')) {
            ++s;
        }
        bool blank_or_comment = s == n || line[s] == ';' || line[s] == '#';
        bool drop = false;
        if (blank_or_comment) {
            drop = where == DROP_ALL;
        } else if (s > 0 && dropping_value) {
            drop = true; /* continuation of a skipped value */
        } else if (line[s] == '[') {
            const char *end = memchr(line + s, ']', n - s);
            size_t name_len = end != NULL ? (size_t)(end - line - s - 1) : 0;
            const char *sec = line + s + 1;
            if (end == NULL) {
                where = KEEP_ALL; /* let cfg report the broken header */
            } else if (name_len == 3 && strncmp(sec, "run", 3) == 0) {
                where = RUN;
            } else if (name_len == 8 && strncmp(sec, "settings", 8) == 0) {
                where = KEEP_ALL;
            } else {
                where = DROP_ALL;
                drop = true;
            }
            dropping_value = false;
        } else if (where == DROP_ALL) {
            drop = true;
            dropping_value = true;
        } else if (where == RUN) {
            size_t e = s;
            while (e < n && line[e] != '=' && line[e] != ':') {
                ++e;
            }
            size_t k = e;
            while (k > s && (line[k - 1] == ' ' || line[k - 1] == '\t')) {
                --k;
            }
            drop = e < n && !manifest_run_key_known(line + s, k - s);
            dropping_value = drop;
        } else {
            dropping_value = false;
        }
        if (drop) {
            memset(line, ' ', n);
        }
    }
}

void run_manifest_init(run_manifest *m)
{
    memset(m, 0, sizeof *m);
    pm_params_nonoptimal(&m->settings);
}

/* What the parser fills; converted into a run_manifest afterwards. */
typedef struct manifest_raw {
    char config[RUN_MANIFEST_TEXT_LEN];
    char config_file[RUN_MANIFEST_TEXT_LEN];
    char config_hash[RUN_MANIFEST_TEXT_LEN];
    char pmopt_version[RUN_MANIFEST_TEXT_LEN];
    size_t seed, pop, generations, generation, threads, evaluations, failures;
    size_t dyn_runs, dyn_failures, n_obj, n_free_vars;
    double wall_s;
    char status[RUN_MANIFEST_TEXT_LEN];
    char f1[RUN_MANIFEST_TEXT_LEN];
    char overrides[RUN_MANIFEST_TEXT_LEN];
    char cycle[RUN_MANIFEST_PATH_LEN];
    char cycle_file[RUN_MANIFEST_PATH_LEN];
    char cycle_hash[RUN_MANIFEST_TEXT_LEN];
    size_t n_hv_ref;
    double hv_ref[RUN_MANIFEST_MAX_OBJ];
    char set[RUN_MANIFEST_MAX_SETS][RUN_MANIFEST_SET_LEN];
    char formulation[RUN_MANIFEST_TEXT_LEN];
    char f2[RUN_MANIFEST_TEXT_LEN];
    char sustain[RUN_MANIFEST_TEXT_LEN];
    double sustain_tol_kJ, demand_kJ;
    char sustain_quantity[RUN_MANIFEST_TEXT_LEN];
    double sustain_slope, sustain_intercept, sustain_r2;
    size_t sustain_points;
    double sustain_slope_bat, sustain_slope_sc, sustain_intercept_each, sustain_r2_each;
    double nonopt_f1, nonopt_de_store_kJ, nonopt_f1_sustain;
    double bench_dp_f1, bench_dp_fast_f1, bench_ecms_f1, bench_ecms_s;
    size_t seed_nonoptimal, seeds, fix_unvisited;
    char fixed_modes[RUN_MANIFEST_TEXT_LEN];
} manifest_raw;

#define RAW_STR(name, req, text)                                                              \
    {                                                                                         \
        .key = #name, .type = CFG_STRING, .required = req,                                   \
        .offset = offsetof(manifest_raw, name), .capacity = sizeof(((manifest_raw *)0)->name), \
        .help = text                                                                          \
    }
#define RAW_SIZE(name, lo, text)                                                               \
    {                                                                                          \
        .key = #name, .type = CFG_SIZE, .offset = offsetof(manifest_raw, name), .min = lo,    \
        .max = 1e15, .help = text                                                              \
    }

#define RAW_SET(k)                                                                            \
    {                                                                                         \
        .key = "set_" #k, .type = CFG_STRING, .offset = offsetof(manifest_raw, set[(k) - 1]), \
        .capacity = RUN_MANIFEST_SET_LEN, .help = "a --set override"                         \
    }
#define RAW_DOUBLE(name, lo, hi, text)                                                         \
    {                                                                                          \
        .key = #name, .type = CFG_DOUBLE, .offset = offsetof(manifest_raw, name), .min = lo,  \
        .max = hi, .help = text                                                                \
    }

static const cfg_key manifest_raw_keys[] = {
    RAW_STR(config, true, "config of the run"),
    RAW_STR(config_file, false, "the config's copy in RUN"),
    RAW_STR(config_hash, false, "FNV-1a 64 of the config, 16 hex digits"),
    RAW_STR(pmopt_version, false, "pmopt version"),
    RAW_SIZE(seed, 0, "random seed"),
    RAW_SIZE(pop, 4, "population size"),
    RAW_SIZE(generations, 0, "generations of the budget"),
    RAW_SIZE(generation, 0, "generations done"),
    RAW_SIZE(threads, 0, "evaluation threads"),
    RAW_SIZE(evaluations, 0, "evaluations done"),
    RAW_SIZE(failures, 0, "failed search evaluations"),
    RAW_SIZE(dyn_runs, 0, "dynamic re-simulations"),
    RAW_SIZE(dyn_failures, 0, "failed dynamic re-simulations"),
    {.key = "wall_s",
     .type = CFG_DOUBLE,
     .offset = offsetof(manifest_raw, wall_s),
     .min = 0.0,
     .max = 1e12,
     .help = "wall time [s]"},
    RAW_STR(status, false, "running, complete or interrupted"),
    RAW_STR(f1, false, "f1 column name"),
    RAW_SIZE(n_obj, 2, "objectives"),
    RAW_SIZE(n_free_vars, 0, "searched variables"),
    RAW_STR(overrides, false, "overrides of the config"),
    RAW_STR(cycle, false, "cycle of the run"),
    RAW_STR(cycle_file, false, "the cycle file the run read"),
    RAW_STR(cycle_hash, false, "FNV-1a 64 of the cycle, 16 hex digits"),
    {.key = "hv_ref",
     .type = CFG_LIST,
     .offset = offsetof(manifest_raw, hv_ref),
     .count_offset = offsetof(manifest_raw, n_hv_ref),
     .capacity = RUN_MANIFEST_MAX_OBJ,
     .min = -1e300,
     .max = 1e300,
     .help = "hypervolume reference point"},
    RAW_SET(1),  RAW_SET(2),  RAW_SET(3),  RAW_SET(4),  RAW_SET(5),  RAW_SET(6),
    RAW_SET(7),  RAW_SET(8),  RAW_SET(9),  RAW_SET(10), RAW_SET(11), RAW_SET(12),
    RAW_SET(13), RAW_SET(14), RAW_SET(15), RAW_SET(16),
    RAW_STR(formulation, false, "penalty or sustaining"),
    RAW_STR(f2, false, "f2's name"),
    RAW_STR(sustain, false, "total or each"),
    RAW_DOUBLE(sustain_tol_kJ, 1e-12, 1e12, "charge-sustaining tolerance [kJ]"),
    RAW_DOUBLE(demand_kJ, -1e12, 1e12, "net demand energy [kJ]"),
    RAW_STR(sustain_quantity, false, "the charge balance's quantity"),
    RAW_DOUBLE(sustain_slope, -1e12, 1e12, "charge-balance slope per kJ"),
    RAW_DOUBLE(sustain_intercept, -1e12, 1e12, "charge-balance intercept"),
    RAW_DOUBLE(sustain_r2, -1e12, 1.0, "charge-balance R^2"),
    RAW_SIZE(sustain_points, 0, "charge-balance points"),
    RAW_DOUBLE(sustain_slope_bat, -1e12, 1e12, "charge-balance slope on the battery's part"),
    RAW_DOUBLE(sustain_slope_sc, -1e12, 1e12, "charge-balance slope on the supercap's part"),
    RAW_DOUBLE(sustain_intercept_each, -1e12, 1e12, "intercept with every storage balanced"),
    RAW_DOUBLE(sustain_r2_each, -1e12, 1.0, "R^2 of the fit on both parts"),
    RAW_DOUBLE(nonopt_f1, -1e12, 1e12, "the non-optimal set's f1"),
    RAW_DOUBLE(nonopt_de_store_kJ, -1e12, 1e12, "the non-optimal set's dE_store [kJ]"),
    RAW_DOUBLE(nonopt_f1_sustain, -1e12, 1e12, "the non-optimal set's corrected f1"),
    RAW_DOUBLE(bench_dp_f1, -1e12, 1e12, "the DP optimum on its model"),
    RAW_DOUBLE(bench_dp_fast_f1, -1e12, 1e12, "the DP policy on the fast plant"),
    RAW_DOUBLE(bench_ecms_f1, -1e12, 1e12, "ECMS on the fast plant"),
    RAW_DOUBLE(bench_ecms_s, -1e12, 1e12, "ECMS's equivalence factor"),
    RAW_SIZE(seed_nonoptimal, 0, "1 when the non-optimal set seeds the population"),
    RAW_SIZE(seeds, 0, "seeds of the initial population"),
    RAW_SIZE(fix_unvisited, 0, "1 when unvisited modes were fixed"),
    RAW_STR(fixed_modes, false, "the fixed modes"),
};

/* 16 hex digits, all of the text. */
static bool parse_hash(const char *s, uint64_t *out)
{
    uint64_t v = 0;
    size_t n = 0;
    for (; s[n] != '\0'; ++n) {
        char c = s[n];
        unsigned d;
        if (c >= '0' && c <= '9') {
            d = (unsigned)(c - '0');
        } else if (c >= 'a' && c <= 'f') {
            d = (unsigned)(c - 'a') + 10u;
        } else if (c >= 'A' && c <= 'F') {
            d = (unsigned)(c - 'A') + 10u;
        } else {
            return false;
        }
        v = (v << 4) | d;
    }
    if (n != 16) {
        return false;
    }
    *out = v;
    return true;
}

static pmo_status manifest_check_settings(const char *text, size_t len, const char *name,
                                          const pm_params *settings, pmo_err *err)
{
    /* each setting's own range, checked with the non-optimal set's
     * variables; the windows against soc_hyst (PM_ERR_ORDER) depend on the
     * row they are combined with and are checked when it is built */
    pm_params probe;
    pm_params_nonoptimal(&probe);
    for (size_t i = PM_N_VEC; i < PM_N_FIELDS; ++i) {
        const pm_field_desc *fd = pm_field(i);
        memcpy((char *)&probe + fd->offset, (const char *)settings + fd->offset, sizeof(pm_real));
    }
    size_t bad_field = 0;
    pm_status ps = pm_params_validate(&probe, &bad_field);
    if (ps != PM_OK && ps != PM_ERR_ORDER && bad_field >= PM_N_VEC) {
        const char *key = pm_field(bad_field)->key;
        size_t line = cfg_find_line(text, len, "settings", key);
        return pmo_fail(err, PMO_ERR_PARSE,
                        "%s:%zu: [settings] %s: %s (expected ts_s > 0, i_deadband_A >= 0, 0 "
                        "<= i_hyst_A <= i_deadband_A, soc_hyst >= 0)",
                        name, line != 0 ? line : 1, key, pm_status_str(ps));
    }
    return PMO_OK;
}

pmo_status run_manifest_parse(const char *text_in, size_t len, const char *name, run_manifest *m,
                              pmo_err *err)
{
    if (memchr(text_in, '\0', len) != NULL) {
        return pmo_fail(err, PMO_ERR_PARSE, "%s:1: NUL byte (expected an INI text file)", name);
    }
    char *text = malloc(len + 1);
    manifest_raw *raw = calloc(1, sizeof *raw);
    run_manifest *out = malloc(sizeof *out);
    pmo_status st = PMO_OK;
    if (text == NULL || raw == NULL || out == NULL) {
        st = pmo_fail(err, PMO_ERR_NOMEM, "%s:0: out of memory", name);
        goto done;
    }
    memcpy(text, text_in, len);
    text[len] = '\0';
    manifest_filter(text, len);
    size_t *sizes[] = {&raw->seed,         &raw->pop,         &raw->generations,
                       &raw->generation,   &raw->threads,     &raw->evaluations,
                       &raw->failures,     &raw->dyn_runs,    &raw->dyn_failures,
                       &raw->n_obj,        &raw->n_free_vars, &raw->sustain_points,
                       &raw->seed_nonoptimal, &raw->seeds,    &raw->fix_unvisited};
    for (size_t i = 0; i < sizeof sizes / sizeof sizes[0]; ++i) {
        *sizes[i] = MANIFEST_ABSENT;
    }
    raw->wall_s = NAN;
    double *doubles[] = {&raw->sustain_tol_kJ, &raw->demand_kJ,    &raw->sustain_slope,
                         &raw->sustain_intercept, &raw->sustain_r2, &raw->nonopt_f1,
                         &raw->sustain_slope_bat, &raw->sustain_slope_sc,
                         &raw->sustain_intercept_each, &raw->sustain_r2_each,
                         &raw->bench_dp_f1, &raw->bench_dp_fast_f1, &raw->bench_ecms_f1,
                         &raw->bench_ecms_s,
                         &raw->nonopt_de_store_kJ, &raw->nonopt_f1_sustain};
    for (size_t i = 0; i < sizeof doubles / sizeof doubles[0]; ++i) {
        *doubles[i] = NAN;
    }
    run_manifest_init(out);

    cfg_key set_keys[PM_N_SETTINGS];
    memset(set_keys, 0, sizeof set_keys);
    for (size_t i = 0; i < PM_N_SETTINGS; ++i) {
        const pm_field_desc *fd = pm_field(PM_N_VEC + i);
        bool ts = strcmp(fd->key, "ts_s") == 0;
        set_keys[i] = (cfg_key){.key = fd->key,
                                .type = CFG_DOUBLE,
                                .offset = offsetof(run_manifest, settings) + fd->offset,
                                .min = ts ? 1e-6 : -1e6,
                                .max = ts ? 10.0 : 1e6,
                                .help = fd->name};
    }
    cfg_binding bind[2] = {
        {"run", raw, manifest_raw_keys, sizeof manifest_raw_keys / sizeof manifest_raw_keys[0],
         false},
        {"settings", out, set_keys, PM_N_SETTINGS, true},
    };
    st = cfg_parse_string(text, name, bind, 2, err);
    /* a text that starts with a comment character would not read back as
     * written ("key = ;x" is an empty value): no writer of ours makes one */
    const struct {
        const char *key;
        const char *value;
        size_t max_len; /* what a writer of ours can write (see manifest.h) */
    } texts[] = {{"config", raw->config, RUN_MANIFEST_NAME_MAX},
                 {"config_file", raw->config_file, RUN_MANIFEST_NAME_MAX},
                 {"pmopt_version", raw->pmopt_version, RUN_MANIFEST_NAME_MAX},
                 {"status", raw->status, RUN_MANIFEST_NAME_MAX},
                 {"f1", raw->f1, RUN_MANIFEST_NAME_MAX},
                 {"overrides", raw->overrides, RUN_MANIFEST_NAME_MAX},
                 {"cycle", raw->cycle, RUN_MANIFEST_CYCLE_MAX},
                 {"cycle_file", raw->cycle_file, RUN_MANIFEST_CYCLE_MAX},
                 {"formulation", raw->formulation, RUN_MANIFEST_NAME_MAX},
                 {"f2", raw->f2, RUN_MANIFEST_NAME_MAX},
                 {"sustain", raw->sustain, RUN_MANIFEST_NAME_MAX},
                 {"sustain_quantity", raw->sustain_quantity, RUN_MANIFEST_NAME_MAX},
                 {"fixed_modes", raw->fixed_modes, RUN_MANIFEST_NAME_MAX}};
    for (size_t i = 0; st == PMO_OK && i < sizeof texts / sizeof texts[0]; ++i) {
        size_t line = cfg_find_line(text, len, "run", texts[i].key);
        if (texts[i].value[0] == ';' || texts[i].value[0] == '#') {
            st = pmo_fail(err, PMO_ERR_PARSE,
                          "%s:%zu: [run] %s starts with a comment character (expected a value "
                          "that reads back as written)",
                          name, line, texts[i].key);
        } else if (strlen(texts[i].value) > texts[i].max_len) {
            st = pmo_fail(err, PMO_ERR_PARSE, "%s:%zu: [run] %s is longer than %zu characters "
                                              "(expected what pmopt writes)",
                          name, line, texts[i].key, texts[i].max_len);
        }
    }
    if (st == PMO_OK && raw->config_hash[0] != '\0' &&
        !parse_hash(raw->config_hash, &out->config_hash)) {
        st = pmo_fail(err, PMO_ERR_PARSE,
                      "%s:%zu: [run] config_hash '%.40s' (expected 16 hexadecimal digits)", name,
                      cfg_find_line(text, len, "run", "config_hash"), raw->config_hash);
    }
    if (st == PMO_OK && raw->cycle_hash[0] != '\0' &&
        !parse_hash(raw->cycle_hash, &out->cycle_hash)) {
        st = pmo_fail(err, PMO_ERR_PARSE,
                      "%s:%zu: [run] cycle_hash '%.40s' (expected 16 hexadecimal digits)", name,
                      cfg_find_line(text, len, "run", "cycle_hash"), raw->cycle_hash);
    }
    if (st == PMO_OK && raw->status[0] != '\0' && strcmp(raw->status, "running") != 0 &&
        strcmp(raw->status, "complete") != 0 && strcmp(raw->status, "interrupted") != 0) {
        st = pmo_fail(err, PMO_ERR_PARSE,
                      "%s:%zu: [run] status '%.40s' (expected running, complete or interrupted)",
                      name, cfg_find_line(text, len, "run", "status"), raw->status);
    }
    if (st == PMO_OK) {
        st = manifest_check_settings(text, len, name, &out->settings, err);
    }
    if (st != PMO_OK) {
        goto done;
    }
    snprintf(out->config, sizeof out->config, "%s", raw->config);
    snprintf(out->config_file, sizeof out->config_file, "%s", raw->config_file);
    out->has_config_hash = raw->config_hash[0] != '\0';
    snprintf(out->pmopt_version, sizeof out->pmopt_version, "%s", raw->pmopt_version);
#define TAKE(field, flag)                                                                      \
    do {                                                                                       \
        out->flag = raw->field != MANIFEST_ABSENT;                                             \
        out->field = out->flag ? raw->field : 0;                                               \
    } while (0)
    TAKE(seed, has_seed);
    TAKE(pop, has_pop);
    TAKE(generations, has_generations);
    TAKE(generation, has_generation);
    TAKE(threads, has_threads);
    TAKE(evaluations, has_evaluations);
    TAKE(failures, has_failures);
    TAKE(n_obj, has_n_obj);
    TAKE(n_free_vars, has_n_free_vars);
#undef TAKE
    out->has_dyn = raw->dyn_runs != MANIFEST_ABSENT && raw->dyn_failures != MANIFEST_ABSENT;
    out->dyn_runs = out->has_dyn ? raw->dyn_runs : 0;
    out->dyn_failures = out->has_dyn ? raw->dyn_failures : 0;
    out->has_wall_s = !isnan(raw->wall_s);
    out->wall_s = out->has_wall_s ? raw->wall_s : 0.0;
    snprintf(out->status, sizeof out->status, "%s", raw->status);
    snprintf(out->f1, sizeof out->f1, "%s", raw->f1);
    snprintf(out->overrides, sizeof out->overrides, "%s", raw->overrides);
    snprintf(out->cycle, sizeof out->cycle, "%s", raw->cycle);
    out->has_cycle_hash = raw->cycle_hash[0] != '\0';
    snprintf(out->cycle_file, sizeof out->cycle_file, "%s", raw->cycle_file);
    out->n_hv_ref = raw->n_hv_ref;
    memcpy(out->hv_ref, raw->hv_ref, sizeof out->hv_ref);
    /* the overrides: set_1 .. set_K without a gap */
    for (size_t k = 0; k < RUN_MANIFEST_MAX_SETS; ++k) {
        if (raw->set[k][0] == '\0') {
            continue;
        }
        if (out->n_sets != k) {
            char key[16];
            snprintf(key, sizeof key, "set_%zu", k + 1);
            st = pmo_fail(err, PMO_ERR_PARSE, "%s:%zu: [run] %s without set_%zu (expected "
                                              "set_1, set_2, ... in order)",
                          name, cfg_find_line(text, len, "run", key), key, out->n_sets + 1);
            goto done;
        }
        snprintf(out->sets[out->n_sets++], RUN_MANIFEST_SET_LEN, "%s", raw->set[k]);
    }
    snprintf(out->formulation, sizeof out->formulation, "%s", raw->formulation);
    snprintf(out->f2, sizeof out->f2, "%s", raw->f2);
    snprintf(out->sustain, sizeof out->sustain, "%s", raw->sustain);
    out->has_sustain_tol = !isnan(raw->sustain_tol_kJ);
    out->sustain_tol_kJ = raw->sustain_tol_kJ;
    out->demand_kJ = raw->demand_kJ;
    out->has_charge_balance = !isnan(raw->sustain_slope) && !isnan(raw->sustain_intercept);
    snprintf(out->sustain_quantity, sizeof out->sustain_quantity, "%s", raw->sustain_quantity);
    out->sustain_slope = raw->sustain_slope;
    out->sustain_intercept = raw->sustain_intercept;
    out->sustain_r2 = raw->sustain_r2;
    out->sustain_points = raw->sustain_points != MANIFEST_ABSENT ? raw->sustain_points : 0;
    out->has_charge_balance_each = !isnan(raw->sustain_intercept_each);
    out->sustain_slope_bat = raw->sustain_slope_bat;
    out->sustain_slope_sc = raw->sustain_slope_sc;
    out->sustain_intercept_each = raw->sustain_intercept_each;
    out->sustain_r2_each = raw->sustain_r2_each;
    out->nonopt_f1 = raw->nonopt_f1;
    out->nonopt_de_store_kJ = raw->nonopt_de_store_kJ;
    out->nonopt_f1_sustain = raw->nonopt_f1_sustain;
    out->bench_dp_f1 = raw->bench_dp_f1;
    out->bench_dp_fast_f1 = raw->bench_dp_fast_f1;
    out->bench_ecms_f1 = raw->bench_ecms_f1;
    out->bench_ecms_s = raw->bench_ecms_s;
    out->has_bench = !isnan(raw->bench_dp_f1) || !isnan(raw->bench_ecms_f1);
    out->has_seeds = raw->seeds != MANIFEST_ABSENT;
    out->seeds = out->has_seeds ? raw->seeds : 0;
    out->seed_nonoptimal = raw->seed_nonoptimal != MANIFEST_ABSENT && raw->seed_nonoptimal != 0;
    out->fix_unvisited = raw->fix_unvisited != MANIFEST_ABSENT && raw->fix_unvisited != 0;
    snprintf(out->fixed_modes, sizeof out->fixed_modes, "%s", raw->fixed_modes);
    *m = *out;
done:
    free(out);
    free(raw);
    free(text);
    return st;
}

pmo_status run_manifest_read(const char *path, run_manifest *m, pmo_err *err)
{
    char *text = NULL;
    size_t len = 0;
    pmo_status st = pmo_read_file(path, MANIFEST_MAX_BYTES,
                                  "the manifest.ini of a 'pmopt optimize' run", &text, &len, err);
    if (st != PMO_OK) {
        /* an input that is missing or unreadable is bad input */
        return pmo_as_input_error(st, err);
    }
    st = run_manifest_parse(text, len, path, m, err);
    free(text);
    return st;
}

pmo_status run_manifest_write(const char *path, const run_manifest *m, pmo_err *err)
{
    pmo_atomic_file f;
    pmo_status st = pmo_atomic_open(&f, path, err);
    if (st != PMO_OK) {
        return st;
    }
    fprintf(f.fp,
            "; pmopt optimize run manifest\n[run]\nconfig = %s\nconfig_file = %s\n"
            "config_hash = %016" PRIx64 "\npmopt_version = %s\nseed = %zu\npop = %zu\n"
            "generations = %zu\ngeneration = %zu\nthreads = %zu\nevaluations = %zu\n"
            "failures = %zu\ndyn_runs = %zu\ndyn_failures = %zu\nwall_s = %.3f\nstatus = %s\n"
            "f1 = %s\nn_obj = %zu\nn_free_vars = %zu\noverrides = %s\ncycle = %s\nhv_ref = ",
            m->config, m->config_file, m->config_hash, m->pmopt_version, m->seed, m->pop,
            m->generations, m->generation, m->threads, m->evaluations, m->failures, m->dyn_runs,
            m->dyn_failures, m->wall_s, m->status, m->f1, m->n_obj, m->n_free_vars,
            m->overrides[0] != '\0' ? m->overrides : "none",
            m->cycle[0] != '\0' ? m->cycle : "config");
    for (size_t k = 0; k < m->n_hv_ref; ++k) {
        fprintf(f.fp, "%s%.17g", k ? ", " : "", m->hv_ref[k]);
    }
    fprintf(f.fp, "\n");
    if (m->cycle_file[0] != '\0' && strlen(m->cycle_file) <= RUN_MANIFEST_CYCLE_MAX &&
        m->cycle_file[0] != ';' && m->cycle_file[0] != '#') {
        fprintf(f.fp, "cycle_file = %s\n", m->cycle_file);
    }
    if (m->has_cycle_hash) {
        fprintf(f.fp, "cycle_hash = %016" PRIx64 "\n", m->cycle_hash);
    }
    for (size_t k = 0; k < m->n_sets && k < RUN_MANIFEST_MAX_SETS; ++k) {
        fprintf(f.fp, "set_%zu = %s\n", k + 1, m->sets[k]);
    }
    if (m->formulation[0] != '\0') {
        fprintf(f.fp, "formulation = %s\nf2 = %s\nsustain = %s\n", m->formulation, m->f2,
                m->sustain[0] != '\0' ? m->sustain : "total");
    }
    if (m->has_sustain_tol) {
        fprintf(f.fp, "sustain_tol_kJ = %.17g\ndemand_kJ = %.17g\n", m->sustain_tol_kJ,
                m->demand_kJ);
    }
    if (m->has_charge_balance) {
        fprintf(f.fp,
                "sustain_quantity = %s\nsustain_slope = %.17g\nsustain_intercept = %.17g\n"
                "sustain_r2 = %.17g\nsustain_points = %zu\nnonopt_f1 = %.17g\n"
                "nonopt_de_store_kJ = %.17g\nnonopt_f1_sustain = %.17g\n",
                m->sustain_quantity, m->sustain_slope, m->sustain_intercept, m->sustain_r2,
                m->sustain_points, m->nonopt_f1, m->nonopt_de_store_kJ, m->nonopt_f1_sustain);
    }
    if (m->has_charge_balance && m->has_charge_balance_each) {
        fprintf(f.fp,
                "sustain_slope_bat = %.17g\nsustain_slope_sc = %.17g\n"
                "sustain_intercept_each = %.17g\nsustain_r2_each = %.17g\n",
                m->sustain_slope_bat, m->sustain_slope_sc, m->sustain_intercept_each,
                m->sustain_r2_each);
    }
    if (m->has_bench) {
        const char *keys[4] = {"bench_dp_f1", "bench_dp_fast_f1", "bench_ecms_f1", "bench_ecms_s"};
        const double vals[4] = {m->bench_dp_f1, m->bench_dp_fast_f1, m->bench_ecms_f1,
                                m->bench_ecms_s};
        for (size_t k = 0; k < 4; ++k) {
            if (!isnan(vals[k])) {
                fprintf(f.fp, "%s = %.17g\n", keys[k], vals[k]);
            }
        }
    }
    if (m->has_seeds) {
        fprintf(f.fp, "seed_nonoptimal = %d\nseeds = %zu\nfix_unvisited = %d\nfixed_modes = %s\n",
                m->seed_nonoptimal ? 1 : 0, m->seeds, m->fix_unvisited ? 1 : 0,
                m->fixed_modes[0] != '\0' ? m->fixed_modes : "none");
    }
    fprintf(f.fp, "\n[settings]\nts_s = %.17g\ni_deadband_A = %.17g\ni_hyst_A = %.17g\n"
                  "soc_hyst = %.17g\n",
            m->settings.ts_s, m->settings.i_deadband_A, m->settings.i_hyst_A,
            m->settings.soc_hyst);
    return pmo_atomic_commit(&f, err);
}
