/*
 * multiset.c -- read and write the multi-set file (multiset.h) with the cfg
 * layer's table-driven INI parser, then load the class sets and check the
 * whole with pm_multi_validate, mapping its findings back to file lines.
 */
#include "multiset.h"

#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cfg.h"
#include "config.h"
#include "pmo_io.h"

#define MS_N_SECTION_KEYS 9
#define MS_N_CLASS_KEYS 5
#define MS_TRAIN_LEN 256
#define MS_SECTION_LEN 32
#define MS_KEY_LEN 16
#define MS_N_BINDINGS (3 + PM_MULTI_MAX_SETS)

const char *multiset_feature_name(size_t f)
{
    static const char *const names[PM_REC_N_FEATURES] = {"v_mean_mps", "v_max_mps",
                                                         "a_pos_mps2", "stop_frac"};
    return f < PM_REC_N_FEATURES ? names[f] : "?";
}

/* What the parser fills; converted into pmopt_multiset afterwards. */
typedef struct ms_scratch {
    pmopt_multiset ms;
    size_t n_mean, n_scale, n_centroid[PM_MULTI_MAX_SETS];
    char training[MULTISET_MAX_TRAINING][MS_TRAIN_LEN];
    /* the key tables and their names */
    char class_section[PM_MULTI_MAX_SETS][MS_SECTION_LEN];
    char train_key[MULTISET_MAX_TRAINING][MS_KEY_LEN];
    cfg_key head_keys[MS_N_SECTION_KEYS];
    cfg_key norm_keys[2];
    cfg_key class_keys[PM_MULTI_MAX_SETS][MS_N_CLASS_KEYS];
    cfg_key train_keys[MULTISET_MAX_TRAINING];
    cfg_binding bind[MS_N_BINDINGS];
} ms_scratch;

static cfg_key ms_double(const char *key, size_t offset, double lo, double hi, const char *help)
{
    return (cfg_key){.key = key, .type = CFG_DOUBLE, .offset = offset, .min = lo, .max = hi,
                     .required = true, .help = help};
}

static cfg_key ms_size(const char *key, size_t offset, double lo, double hi, bool required,
                       const char *help)
{
    return (cfg_key){.key = key, .type = CFG_SIZE, .offset = offset, .min = lo, .max = hi,
                     .required = required, .help = help};
}

static cfg_key ms_string(const char *key, size_t offset, size_t cap, bool required,
                         const char *help)
{
    return (cfg_key){.key = key, .type = CFG_STRING, .offset = offset, .capacity = cap,
                     .required = required, .help = help};
}

static cfg_key ms_list(const char *key, size_t offset, size_t count_offset, double lo, double hi,
                       const char *help)
{
    return (cfg_key){.key = key, .type = CFG_LIST, .offset = offset, .count_offset = count_offset,
                     .capacity = PM_REC_N_FEATURES, .min = lo, .max = hi, .required = true,
                     .help = help};
}

static size_t ms_bind(ms_scratch *s)
{
    const size_t M = offsetof(ms_scratch, ms);
    size_t nk = 0;
    s->head_keys[nk++] = ms_string("source", M + offsetof(pmopt_multiset, source),
                                   PMOPT_PROVENANCE_LEN, false, "provenance");
    s->head_keys[nk++] = ms_size("n_classes", M + offsetof(pmopt_multiset, n_classes), 1,
                                 PM_MULTI_MAX_SETS, true, "classes, one parameter set each");
    s->head_keys[nk++] = ms_double("ts_s", M + offsetof(pmopt_multiset, ts_s), 1e-6, 10.0,
                                   "the controller's sample time");
    s->head_keys[nk++] = ms_double("block_s", M + offsetof(pmopt_multiset, block_s), 1e-6, 1e4,
                                   "recognizer block");
    s->head_keys[nk++] = ms_double("window_s", M + offsetof(pmopt_multiset, window_s), 1e-6, 1e6,
                                   "recognizer window");
    s->head_keys[nk++] = ms_double("dwell_s", M + offsetof(pmopt_multiset, dwell_s), 0.0, 1e6,
                                   "least time between two switches");
    s->head_keys[nk++] = ms_double("margin", M + offsetof(pmopt_multiset, margin), 0.0, 1e6,
                                   "switching hysteresis");
    s->head_keys[nk++] = ms_double("v_stop_mps", M + offsetof(pmopt_multiset, v_stop_mps), 0.0,
                                   PM_REC_V_MAX_MPS, "standstill below this speed");
    s->head_keys[nk++] = ms_size("initial_class", M + offsetof(pmopt_multiset, initial_class), 1,
                                 PM_MULTI_MAX_SETS, true, "the class in use at the start");
    size_t nb = 0;
    s->bind[nb++] = (cfg_binding){"multiset", s, s->head_keys, nk, false};
    s->norm_keys[0] = ms_list("mean", M + offsetof(pmopt_multiset, mean),
                              offsetof(ms_scratch, n_mean), -1e9, 1e9, "feature means");
    s->norm_keys[1] = ms_list("scale", M + offsetof(pmopt_multiset, scale),
                              offsetof(ms_scratch, n_scale), 1e-12, 1e12, "1 / feature spread");
    s->bind[nb++] = (cfg_binding){"normalisation", s, s->norm_keys, 2, false};
    for (size_t c = 0; c < PM_MULTI_MAX_SETS; ++c) {
        snprintf(s->class_section[c], sizeof s->class_section[c], "class.%zu", c + 1);
        cfg_key *k = s->class_keys[c];
        k[0] = ms_list("centroid", M + offsetof(pmopt_multiset, centroid) + c * sizeof s->ms.centroid[0],
                       offsetof(ms_scratch, n_centroid) + c * sizeof s->n_centroid[0], -1e9, 1e9,
                       "normalised centroid");
        k[1] = ms_string("params", M + offsetof(pmopt_multiset, params) + c * MULTISET_PATH_LEN,
                         MULTISET_PATH_LEN, true, "the class's parameter file");
        k[2] = ms_string("segment", M + offsetof(pmopt_multiset, segment) + c * MULTISET_PATH_LEN,
                         MULTISET_PATH_LEN, false, "its training segments");
        k[3] = ms_size("windows", M + offsetof(pmopt_multiset, windows) + c * sizeof(size_t), 0,
                       1e9, false, "training windows");
        k[4] = (cfg_key){.key = "seconds", .type = CFG_DOUBLE,
                         .offset = M + offsetof(pmopt_multiset, seconds) + c * sizeof(double),
                         .min = 0.0, .max = 1e12, .help = "training time"};
        s->bind[nb++] = (cfg_binding){s->class_section[c], s, k, MS_N_CLASS_KEYS, true};
    }
    for (size_t t = 0; t < MULTISET_MAX_TRAINING; ++t) {
        snprintf(s->train_key[t], sizeof s->train_key[t], "cycle_%zu", t + 1);
        s->train_keys[t] = ms_string(s->train_key[t], offsetof(ms_scratch, training) + t * MS_TRAIN_LEN,
                                     MS_TRAIN_LEN, false, "a training cycle: NAME HASH");
    }
    s->bind[nb++] = (cfg_binding){"training", s, s->train_keys, MULTISET_MAX_TRAINING, true};
    return nb;
}

bool multiset_is_file(const char *path)
{
    return path != NULL && cfg_find_line_in_file(path, "multiset", NULL) > 0;
}

/* Whole multiple: x / unit within 1e-9 of an integer >= 1 (or >= 0). */
static bool ms_whole(double x, double unit, bool zero_ok, uint32_t *n)
{
    double q = x / unit;
    double r = floor(q + 0.5);
    if (!(fabs(q - r) <= 1e-9 * (r > 1.0 ? r : 1.0)) || r > 4e9 || r < (zero_ok ? 0.0 : 1.0)) {
        return false;
    }
    *n = (uint32_t)r;
    return true;
}

pmo_status multiset_rec_params(const pmopt_multiset *ms, pm_rec_params *rp, pmo_err *err)
{
    memset(rp, 0, sizeof *rp);
    uint32_t block = 0, window = 0, dwell = 0;
    if (!ms_whole(ms->block_s, ms->ts_s, false, &block) || block > PM_REC_MAX_BLOCK_SAMPLES) {
        return pmo_fail(err, PMO_ERR_RANGE,
                        "block_s = %g is not a whole number of %g s samples (expected 1 .. %d "
                        "samples)",
                        ms->block_s, ms->ts_s, PM_REC_MAX_BLOCK_SAMPLES);
    }
    if (!ms_whole(ms->window_s, ms->block_s, false, &window) || window > PM_REC_MAX_BLOCKS) {
        return pmo_fail(err, PMO_ERR_RANGE,
                        "window_s = %g is not a whole number of %g s blocks (expected 1 .. %d "
                        "blocks)",
                        ms->window_s, ms->block_s, PM_REC_MAX_BLOCKS);
    }
    if (!ms_whole(ms->dwell_s, ms->block_s, true, &dwell)) {
        return pmo_fail(err, PMO_ERR_RANGE,
                        "dwell_s = %g is not a whole number of %g s blocks (expected a multiple "
                        "of block_s)",
                        ms->dwell_s, ms->block_s);
    }
    rp->block_samples = block;
    rp->window_blocks = window;
    rp->dwell_blocks = dwell;
    rp->initial_set = ms->initial_class >= 1 ? (uint32_t)(ms->initial_class - 1) : 0u;
    rp->ts_s = ms->ts_s;
    rp->v_stop_mps = ms->v_stop_mps;
    rp->margin = ms->margin;
    for (size_t f = 0; f < PM_REC_N_FEATURES; ++f) {
        rp->feat_mean[f] = ms->mean[f];
        rp->feat_scale[f] = ms->scale[f];
        for (size_t c = 0; c < ms->n_classes && c < PM_MULTI_MAX_SETS; ++c) {
            rp->centroid[c][f] = ms->centroid[c][f];
        }
    }
    return PMO_OK;
}

void multiset_params(const pmopt_multiset *ms, pm_multi_params *mp)
{
    memset(mp, 0, sizeof *mp);
    mp->n_sets = (uint32_t)ms->n_classes;
    for (size_t c = 0; c < ms->n_classes; ++c) {
        mp->sets[c] = &ms->sets[c].design.ctrl;
    }
    (void)multiset_rec_params(ms, &mp->rec, NULL);
}

/* The directory part of 'path' ("." when none) into 'dir'. */
static void ms_dirname(const char *path, char *dir, size_t n)
{
    const char *slash = strrchr(path, '/');
    if (slash == NULL) {
        snprintf(dir, n, ".");
    } else if (slash == path) {
        snprintf(dir, n, "/");
    } else {
        snprintf(dir, n, "%.*s", (int)(slash - path), path);
    }
}

/* Line of 'key' in '[section]', or of the section, or 0. */
static size_t ms_line(const char *path, const char *section, const char *key)
{
    size_t l = cfg_find_line_in_file(path, section, key);
    return l > 0 ? l : cfg_find_line_in_file(path, section, NULL);
}

/* The recognizer field index of pm_multi_validate as a section and key. */
static void ms_rec_field(size_t field, const char **section, const char **key, char *buf,
                         size_t n)
{
    *section = "multiset";
    *key = NULL;
    if (field == PM_REC_FIELD_N_SETS) {
        *key = "n_classes";
    } else if (field == PM_REC_FIELD_BLOCK) {
        *key = "block_s";
    } else if (field == PM_REC_FIELD_WINDOW) {
        *key = "window_s";
    } else if (field == PM_REC_FIELD_INITIAL) {
        *key = "initial_class";
    } else if (field == PM_REC_FIELD_TS) {
        *key = "ts_s";
    } else if (field == PM_REC_FIELD_V_STOP) {
        *key = "v_stop_mps";
    } else if (field == PM_REC_FIELD_MARGIN) {
        *key = "margin";
    } else if (field >= PM_REC_FIELD_MEAN && field < PM_REC_FIELD_SCALE) {
        *section = "normalisation";
        *key = "mean";
    } else if (field >= PM_REC_FIELD_SCALE && field < PM_REC_FIELD_CENTROID) {
        *section = "normalisation";
        *key = "scale";
    } else {
        size_t c = (field - PM_REC_FIELD_CENTROID) / PM_REC_N_FEATURES;
        snprintf(buf, n, "class.%zu", c + 1);
        *section = buf;
        *key = "centroid";
    }
}

/* The structure of the file: classes, lists, times, training lines. */
static pmo_status ms_check(const char *path, ms_scratch *s, pmo_err *err)
{
    pmopt_multiset *ms = &s->ms;
    for (size_t c = 0; c < PM_MULTI_MAX_SETS; ++c) {
        size_t line = cfg_find_line_in_file(path, s->class_section[c], NULL);
        if (c < ms->n_classes && line == 0) {
            return pmo_fail(err, PMO_ERR_PARSE,
                            "%s:%zu: no [class.%zu] section (expected one per class 1 .. "
                            "n_classes = %zu)",
                            path, ms_line(path, "multiset", "n_classes"), c + 1, ms->n_classes);
        }
        if (c >= ms->n_classes && line > 0) {
            return pmo_fail(err, PMO_ERR_PARSE,
                            "%s:%zu: [class.%zu] beyond n_classes = %zu (expected classes 1 .. "
                            "%zu)",
                            path, line, c + 1, ms->n_classes, ms->n_classes);
        }
        if (c < ms->n_classes && s->n_centroid[c] != PM_REC_N_FEATURES) {
            return pmo_fail(err, PMO_ERR_PARSE,
                            "%s:%zu: [class.%zu] centroid has %zu values (expected %d: v_mean_mps, "
                            "v_max_mps, a_pos_mps2, stop_frac, normalised)",
                            path, ms_line(path, s->class_section[c], "centroid"), c + 1,
                            s->n_centroid[c], PM_REC_N_FEATURES);
        }
    }
    const size_t lists[2] = {s->n_mean, s->n_scale};
    for (size_t i = 0; i < 2; ++i) {
        if (lists[i] != PM_REC_N_FEATURES) {
            const char *key = i == 0 ? "mean" : "scale";
            return pmo_fail(err, PMO_ERR_PARSE,
                            "%s:%zu: [normalisation] %s has %zu values (expected %d, one per "
                            "feature)",
                            path, ms_line(path, "normalisation", key), key, lists[i],
                            PM_REC_N_FEATURES);
        }
    }
    if (ms->initial_class > ms->n_classes) {
        return pmo_fail(err, PMO_ERR_PARSE,
                        "%s:%zu: [multiset] initial_class = %zu (expected 1 .. n_classes = %zu)",
                        path, ms_line(path, "multiset", "initial_class"), ms->initial_class,
                        ms->n_classes);
    }
    pm_rec_params rp;
    pmo_err e;
    pmo_err_clear(&e);
    if (multiset_rec_params(ms, &rp, &e) != PMO_OK) {
        const char *key = strncmp(e.msg, "block_s", 7) == 0    ? "block_s"
                          : strncmp(e.msg, "window_s", 8) == 0 ? "window_s"
                                                               : "dwell_s";
        return pmo_fail(err, PMO_ERR_PARSE, "%s:%zu: [multiset] %s", path,
                        ms_line(path, "multiset", key), e.msg);
    }
    for (size_t t = 0; t < MULTISET_MAX_TRAINING; ++t) {
        if (s->training[t][0] == '\0') {
            continue;
        }
        char name[MULTISET_NAME_LEN];
        char hex[40];
        char extra[8];
        int got = sscanf(s->training[t], "%127s %39s %7s", name, hex, extra);
        char *end = NULL;
        uint64_t h = got >= 2 ? strtoull(hex, &end, 16) : 0;
        if (got != 2 || strncmp(hex, "0x", 2) != 0 || strlen(hex) != 18 || end == NULL ||
            *end != '\0' || ms->n_training != t) {
            return pmo_fail(err, PMO_ERR_PARSE,
                            "%s:%zu: [training] %s = %s (expected 'NAME 0x<16 hex digits>', "
                            "cycle_1, cycle_2, ... in order)",
                            path, ms_line(path, "training", s->train_key[t]), s->train_key[t],
                            s->training[t]);
        }
        snprintf(ms->training_name[t], sizeof ms->training_name[t], "%s", name);
        ms->training_hash[t] = h;
        ms->n_training = t + 1;
    }
    return PMO_OK;
}

/* Loads the class sets and checks the whole with the controller's rules. */
static pmo_status ms_load_sets(const char *path, pmopt_multiset *ms, pmo_err *err)
{
    char dir[MULTISET_PATH_LEN];
    ms_dirname(path, dir, sizeof dir);
    pm_params base;
    pm_params_nonoptimal(&base);
    base.ts_s = ms->ts_s;
    for (size_t c = 0; c < ms->n_classes; ++c) {
        char section[MS_SECTION_LEN];
        snprintf(section, sizeof section, "class.%zu", c + 1);
        if (ms->params[c][0] == '/') {
            snprintf(ms->params_path[c], sizeof ms->params_path[c], "%s", ms->params[c]);
        } else {
            int n = snprintf(ms->params_path[c], sizeof ms->params_path[c], "%s/%s", dir,
                             ms->params[c]);
            if (n < 0 || (size_t)n >= sizeof ms->params_path[c]) {
                return pmo_fail(err, PMO_ERR_PARSE, "%s:%zu: [%s] params: path too long "
                                "(expected at most %d characters)",
                                path, ms_line(path, section, "params"), section,
                                MULTISET_PATH_LEN - 1);
            }
        }
        pmo_err e;
        pmo_err_clear(&e);
        if (pmopt_params_read(ms->params_path[c], &base, &ms->sets[c], &e) != PMO_OK ||
            pmopt_config_file_hash(ms->params_path[c], &ms->set_hash[c], &e) != PMO_OK) {
            return pmo_fail(err, PMO_ERR_PARSE, "%s:%zu: [%s] params = %s: %.300s", path,
                            ms_line(path, section, "params"), section, ms->params[c], e.msg);
        }
    }
    pm_multi_params mp;
    multiset_params(ms, &mp);
    uint32_t bad_set = 0;
    size_t bad_field = 0;
    pm_status ps = pm_multi_validate(&mp, &bad_set, &bad_field);
    if (ps == PM_OK) {
        return PMO_OK;
    }
    if (bad_set < PM_MULTI_MAX_SETS) {
        char section[MS_SECTION_LEN];
        snprintf(section, sizeof section, "class.%u", (unsigned)bad_set + 1u);
        const pm_field_desc *fd = pm_field(bad_field);
        bool setting = bad_field >= PM_N_VEC && bad_field < PM_N_FIELDS && ps == PM_ERR_RANGE &&
                       pm_params_validate(mp.sets[bad_set], NULL) == PM_OK;
        return pmo_fail(err, PMO_ERR_PARSE,
                        "%s:%zu: [%s] params = %s: %s %s (expected %s)", path,
                        ms_line(path, section, "params"), section, ms->params[bad_set],
                        fd != NULL ? fd->name : "set", setting ? "differs from class 1's" : pm_status_str(ps),
                        setting ? "the same fixed settings ts_s, i_deadband_A, i_hyst_A, soc_hyst "
                                  "in every class's set"
                                : "a valid parameter set");
    }
    const char *section = NULL, *key = NULL;
    char buf[MS_SECTION_LEN];
    ms_rec_field(bad_field, &section, &key, buf, sizeof buf);
    if (bad_field == PM_REC_FIELD_TS) {
        return pmo_fail(err, PMO_ERR_PARSE,
                        "%s:%zu: [multiset] ts_s = %g differs from the sets' ts_s = %g (expected "
                        "the sample time of the parameter files)",
                        path, ms_line(path, "multiset", "ts_s"), ms->ts_s,
                        mp.sets[0]->ts_s);
    }
    return pmo_fail(err, PMO_ERR_PARSE, "%s:%zu: [%s] %s: %s (expected %s)", path,
                    ms_line(path, section, key), section, key, pm_status_str(ps),
                    "the recognizer's data of pm_multi.h: finite values, scale > 0, margin >= 0");
}

pmo_status multiset_read(const char *path, pmopt_multiset *out, pmo_err *err)
{
    ms_scratch *s = calloc(1, sizeof *s);
    if (s == NULL) {
        return pmo_fail(err, PMO_ERR_NOMEM, "%s: out of memory", path);
    }
    size_t nb = ms_bind(s);
    pmo_status st = cfg_parse_file(path, s->bind, nb, err);
    if (st == PMO_OK) {
        st = ms_check(path, s, err);
    }
    if (st == PMO_OK) {
        snprintf(s->ms.path, sizeof s->ms.path, "%s", path);
        st = pmopt_config_file_hash(path, &s->ms.file_hash, err);
    }
    if (st == PMO_OK) {
        st = ms_load_sets(path, &s->ms, err);
    }
    if (st == PMO_OK) {
        *out = s->ms;
    }
    free(s);
    return pmo_as_input_error(st, err);
}

static void ms_print_list(FILE *fp, const char *key, const double *v, size_t n)
{
    fprintf(fp, "%s =", key);
    for (size_t i = 0; i < n; ++i) {
        fprintf(fp, "%s %.17g", i > 0 ? "," : "", v[i]);
    }
    fputc('\n', fp);
}

pmo_status multiset_write(const char *path, const pmopt_multiset *ms, pmo_err *err)
{
    pmo_atomic_file f;
    pmo_status st = pmo_atomic_open(&f, path, err);
    if (st != PMO_OK) {
        return st;
    }
    FILE *fp = f.fp;
    fprintf(fp, "; The drive-pattern classes and their parameter sets (pmopt patterns).\n"
                "; Each [class.K] names the parameter file that 'pmopt optimize' and 'pmopt pick'\n"
                "; make for it on its training segments; then 'pmopt codegen' of this file\n"
                "; writes the multi-set header and 'pmopt evaluate --params' runs it.\n"
                "[multiset]\n");
    fprintf(fp, "source = %s\n", ms->source);
    fprintf(fp, "n_classes = %zu\nts_s = %.17g\nblock_s = %.17g\nwindow_s = %.17g\n",
            ms->n_classes, ms->ts_s, ms->block_s, ms->window_s);
    fprintf(fp, "dwell_s = %.17g\nmargin = %.17g\nv_stop_mps = %.17g\ninitial_class = %zu\n\n",
            ms->dwell_s, ms->margin, ms->v_stop_mps, ms->initial_class);
    fprintf(fp, "; features: v_mean_mps, v_max_mps, a_pos_mps2, stop_frac; z = (f - mean) * "
                "scale\n[normalisation]\n");
    ms_print_list(fp, "mean", ms->mean, PM_REC_N_FEATURES);
    ms_print_list(fp, "scale", ms->scale, PM_REC_N_FEATURES);
    for (size_t c = 0; c < ms->n_classes; ++c) {
        fprintf(fp, "\n[class.%zu]\n", c + 1);
        ms_print_list(fp, "centroid", ms->centroid[c], PM_REC_N_FEATURES);
        fprintf(fp, "params = %s\n", ms->params[c]);
        if (ms->segment[c][0] != '\0') {
            fprintf(fp, "segment = %s\n", ms->segment[c]);
        }
        fprintf(fp, "windows = %zu\nseconds = %.17g\n", ms->windows[c], ms->seconds[c]);
    }
    if (ms->n_training > 0) {
        fprintf(fp, "\n[training]\n");
        for (size_t t = 0; t < ms->n_training; ++t) {
            fprintf(fp, "cycle_%zu = %s 0x%016" PRIx64 "\n", t + 1, ms->training_name[t],
                    ms->training_hash[t]);
        }
    }
    if (ferror(fp)) {
        pmo_atomic_abort(&f);
        return pmo_fail(err, PMO_ERR_IO, "%s: write failed", path);
    }
    return pmo_atomic_commit(&f, err);
}
