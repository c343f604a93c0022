#define _XOPEN_SOURCE 700
/*
 * config.c -- the pmopt configuration file (see config.h).
 *
 * Every section is one row of 'pmopt_sections' below: the INI section name,
 * where its params struct lives inside pmopt_config, the module's cfg_key
 * table, and an adapter to the module's validate function.  cfg checks each
 * key's type and range with line numbers; the validate step then checks the
 * whole struct (cross-field rules) and its message is reported at the line
 * of the section header.
 */
#include "config.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cfg.h"
#include "pmo_io.h"
#include "pmo_util.h"

/* ---- keys of the sections that belong to the program itself ---- */

static const cfg_key pmopt_meta_keys[] = {
    {"name", CFG_STRING, offsetof(pmopt_meta, name), 0, 0, false, 0, 0, 0, PMOPT_CONFIG_NAME_LEN,
     "run name used in outputs"},
};
static const size_t pmopt_meta_n_keys = sizeof pmopt_meta_keys / sizeof pmopt_meta_keys[0];

static const cfg_key pmopt_cycle_keys[] = {
    {"source", CFG_STRING, offsetof(pmopt_cycle_spec, source), 0, 0, false, 0, 0, 0,
     PMOPT_CONFIG_PATH_LEN, "nedc (built-in UNECE R83) or a CSV file relative to the config"},
    {"idle_lead_s", CFG_DOUBLE, offsetof(pmopt_cycle_spec, idle_lead_s), 0.0, 3600.0, false, 0, 0,
     0, 0, "standstill before the cycle in s"},
};
static const size_t pmopt_cycle_n_keys = sizeof pmopt_cycle_keys / sizeof pmopt_cycle_keys[0];

static const cfg_key pmopt_sim_keys[] = {
    {"ts_s", CFG_DOUBLE, offsetof(pmopt_sim, ts_s), 1e-4, 10.0, false, 0, 0, 0, 0,
     "sample period in s"},
    {"soc_bat_init_frac", CFG_DOUBLE, offsetof(pmopt_sim, soc_bat_init_frac), 0.0, 1.0, false, 0,
     0, 0, 0, "battery SoC at t = 0 where it is plant state (fraction)"},
    {"soc_sc_init_frac", CFG_DOUBLE, offsetof(pmopt_sim, soc_sc_init_frac), 0.0, 1.0, false, 0,
     0, 0, 0, "supercap SoC at t = 0 where it is plant state (fraction)"},
};
static const size_t pmopt_sim_n_keys = sizeof pmopt_sim_keys / sizeof pmopt_sim_keys[0];

static const cfg_key pmopt_objective_keys[] = {
    {"f1", CFG_STRING, offsetof(pmopt_objective, f1), 0, 0, false, 0, 0, 0, PMOPT_OBJ_NAME_LEN,
     "first objective: fuel (hydrogen energy, kJ), h2 (hydrogen mass, eq 49, g) or j_fc "
     "(fuel-cell electric energy, eq 50, kJ)"},
    {"formulation", CFG_STRING, offsetof(pmopt_objective, formulation), 0, 0, false, 0, 0, 0,
     PMOPT_OBJ_NAME_LEN, "penalty (the paper's) or sustaining (charge sustenance a constraint)"},
    {"f2", CFG_STRING, offsetof(pmopt_objective, f2), 0, 0, false, 0, 0, 0, PMOPT_OBJ_NAME_LEN,
     "second objective: penalty, or with sustaining fc_degradation, bat_wear or i_bat_rms"},
    {"sustain_tol_kJ", CFG_DOUBLE, offsetof(pmopt_objective, sustain_tol_kJ), -1e9, 1e9, false,
     0, 0, 0, 0, "allowed |dE_store| of the sustaining formulation [kJ] (> 0)"},
    {"sustain", CFG_STRING, offsetof(pmopt_objective, sustain), 0, 0, false, 0, 0, 0,
     PMOPT_OBJ_NAME_LEN, "total (the storages' summed change) or each (every storage's)"},
    {"alpha", CFG_DOUBLE, offsetof(pmopt_objective, alpha), 0.0, 1e6, false, 0, 0, 0, 0,
     "weight of |dSoC_bat| in the second objective (eq 52)"},
    {"beta", CFG_DOUBLE, offsetof(pmopt_objective, beta), 0.0, 1e6, false, 0, 0, 0, 0,
     "weight of |dSoC_sc| in the second objective (eq 53)"},
};
static const size_t pmopt_objective_n_keys =
    sizeof pmopt_objective_keys / sizeof pmopt_objective_keys[0];

static const cfg_key pmopt_optimize_keys[] = {
    {"pop", CFG_SIZE, offsetof(pmopt_optimize, pop), 4, 100000, false, 0, 0, 0, 0,
     "population size N (even)"},
    {"generations", CFG_SIZE, offsetof(pmopt_optimize, generations), 0, 1000000, false, 0, 0, 0,
     0, "generations after the initial population"},
    {"seed", CFG_SIZE, offsetof(pmopt_optimize, seed), 0, 1e15, false, 0, 0, 0, 0,
     "random seed"},
    {"threads", CFG_SIZE, offsetof(pmopt_optimize, threads), 0, 1024, false, 0, 0, 0, 0,
     "evaluation threads, 0 = all cores"},
    {"unmet_tol_kJ", CFG_DOUBLE, offsetof(pmopt_optimize, unmet_tol_kJ), 0, 1e6, false, 0, 0, 0,
     0, "load energy allowed undelivered before an individual is infeasible [kJ]"},
    {"f3", CFG_STRING, offsetof(pmopt_optimize, f3), 0, 0, false, 0, 0, 0, 16,
     "third objective: none or i_bat_rms"},
    {"hv_ref_f1", CFG_DOUBLE, offsetof(pmopt_optimize, hv_ref_f1), 0, 1e12, false, 0, 0, 0, 0,
     "hypervolume reference of f1 (0: twice the net load energy in kJ, or its H2 equivalent)"},
    {"hv_ref_f2", CFG_DOUBLE, offsetof(pmopt_optimize, hv_ref_f2), 0, 1e12, false, 0, 0, 0, 0,
     "hypervolume reference of f2 (0: alpha + beta)"},
    {"hv_ref_f3", CFG_DOUBLE, offsetof(pmopt_optimize, hv_ref_f3), 0, 1e12, false, 0, 0, 0, 0,
     "hypervolume reference of f3 (0: the battery current limit)"},
    {"seed_nonoptimal", CFG_BOOL, offsetof(pmopt_optimize, seed_nonoptimal), 0, 0, false, 0, 0,
     0, 0, "the initial population holds the built-in non-optimal set"},
    {"fix_unvisited", CFG_BOOL, offsetof(pmopt_optimize, fix_unvisited), 0, 0, false, 0, 0, 0,
     0, "fix the rows of modes the seed set never visits at its values"},
};
static const size_t pmopt_optimize_n_keys =
    sizeof pmopt_optimize_keys / sizeof pmopt_optimize_keys[0];

static const char *const pmopt_row_keys[PM_ROW_WIDTH] = {
    "i_fcin_A", "powersplit", "i_bat_max_A", "i_bat_min_A", "ratelimit_fc_Aps",
    "ratelimit_bat_Aps"};

const char *pmopt_bounds_key(size_t k)
{
    design_field_desc fd;
    if (k < DESIGN_N_VEC && design_field(k, &fd)) {
        return fd.name;
    }
    return k < PMOPT_N_BOUND_KEYS ? pmopt_row_keys[k - DESIGN_N_VEC] : NULL;
}

/* ---- validate adapters (no function-pointer casts) ---- */

static pmo_status pmopt_validate_none(const void *params, pmo_err *err)
{
    (void)params;
    (void)err;
    return PMO_OK;
}

/* The run name goes into manifests, reports and headers: printable ASCII
 * that an INI reader gives back as it is (no leading comment character). */
static pmo_status pmopt_validate_meta(const void *params, pmo_err *err)
{
    const pmopt_meta *m = params;
    for (const char *c = m->name; *c != '\0'; ++c) {
        if (*c < 0x20 || *c > 0x7e) {
            return pmo_fail(err, PMO_ERR_RANGE,
                            "name holds a control or non-ASCII character (expected printable "
                            "ASCII)");
        }
    }
    if (m->name[0] == ';' || m->name[0] == '#') {
        return pmo_fail(err, PMO_ERR_RANGE, "name '%s' starts with a comment character (expected "
                                            "a name)",
                        m->name);
    }
    return PMO_OK;
}

static pmo_status pmopt_validate_vehicle(const void *params, pmo_err *err)
{
    return veh_params_validate(params, err);
}

static pmo_status pmopt_validate_cycle(const void *params, pmo_err *err)
{
    const pmopt_cycle_spec *c = params;
    if (c->source[0] == '\0') {
        return pmo_fail(err, PMO_ERR_RANGE, "source is empty (expected nedc or a CSV path)");
    }
    return PMO_OK;
}

static pmo_status pmopt_validate_battery(const void *params, pmo_err *err)
{
    return bat_params_validate(params, err);
}

static pmo_status pmopt_validate_supercap(const void *params, pmo_err *err)
{
    return sc_params_validate(params, err);
}

static pmo_status pmopt_validate_fuelcell(const void *params, pmo_err *err)
{
    return fc_params_validate(params, err);
}

static pmo_status pmopt_validate_dcdc(const void *params, pmo_err *err)
{
    return dcdc_params_validate(params, err);
}

static pmo_status pmopt_validate_optimize(const void *params, pmo_err *err)
{
    const pmopt_optimize *o = params;
    if (o->pop % 2 != 0) {
        return pmo_fail(err, PMO_ERR_RANGE, "pop = %zu (expected an even number >= 4)", o->pop);
    }
    if (strcmp(o->f3, "none") != 0 && strcmp(o->f3, "i_bat_rms") != 0) {
        return pmo_fail(err, PMO_ERR_RANGE, "f3 = %s (expected none or i_bat_rms)", o->f3);
    }
    return PMO_OK;
}

static bool one_of(const char *s, const char *const *names, size_t n)
{
    for (size_t k = 0; k < n; ++k) {
        if (strcmp(s, names[k]) == 0) {
            return true;
        }
    }
    return false;
}

static pmo_status pmopt_validate_objective(const void *params, pmo_err *err)
{
    const pmopt_objective *o = params;
    static const char *const f1s[] = {"fuel", "h2", "j_fc"};
    static const char *const forms[] = {"penalty", "sustaining"};
    static const char *const f2s[] = {"fc_degradation", "bat_wear", "i_bat_rms"};
    if (!one_of(o->f1, f1s, 3)) {
        return pmo_fail(err, PMO_ERR_RANGE, "f1 = %s (expected fuel, h2 or j_fc)", o->f1);
    }
    if (!one_of(o->formulation, forms, 2)) {
        return pmo_fail(err, PMO_ERR_RANGE, "formulation = %s (expected penalty or sustaining)",
                        o->formulation);
    }
    bool sustaining = strcmp(o->formulation, "sustaining") == 0;
    if (!sustaining && strcmp(o->f2, "penalty") != 0) {
        return pmo_fail(err, PMO_ERR_RANGE,
                        "f2 = %s (expected penalty with formulation = penalty; fc_degradation, "
                        "bat_wear and i_bat_rms go with formulation = sustaining)",
                        o->f2);
    }
    if (sustaining && !one_of(o->f2, f2s, 3)) {
        return pmo_fail(err, PMO_ERR_RANGE,
                        "f2 = %s (expected fc_degradation, bat_wear or i_bat_rms with "
                        "formulation = sustaining)",
                        o->f2);
    }
    static const char *const sus[] = {"total", "each"};
    if (!one_of(o->sustain, sus, 2)) {
        return pmo_fail(err, PMO_ERR_RANGE, "sustain = %s (expected total or each)", o->sustain);
    }
    if (!isnan(o->sustain_tol_kJ) && !(o->sustain_tol_kJ > 0.0)) {
        return pmo_fail(err, PMO_ERR_RANGE, "sustain_tol_kJ = %g (expected > 0 kJ)",
                        o->sustain_tol_kJ);
    }
    return PMO_OK;
}

typedef struct pmopt_section {
    const char *section;       /* INI section name */
    size_t offset;             /* offsetof(pmopt_config, its params struct) */
    const cfg_key *keys;       /* the module's key table */
    const size_t *n_keys;
    bool optional;             /* the section may be absent (defaults apply) */
    pmo_status (*validate)(const void *params, pmo_err *err);
} pmopt_section;

/*
 * ===== THE SECTION TABLE =====
 * One row per INI section.  To add a section (e.g. [battery]):
 *   1. add its params struct as a field of pmopt_config in config.h,
 *   2. set its defaults in pmopt_config_defaults below,
 *   3. add one row here: section name, offsetof(pmopt_config, field), the
 *      module's cfg_key table and the address of its count, whether the
 *      section may be absent, and a three-line validate adapter like
 *      pmopt_validate_vehicle above.
 */
static const pmopt_section pmopt_sections[] = {
    {"config", offsetof(pmopt_config, meta), pmopt_meta_keys, &pmopt_meta_n_keys, true,
     pmopt_validate_meta},
    {"vehicle", offsetof(pmopt_config, veh), veh_cfg_keys, &veh_cfg_n_keys, false,
     pmopt_validate_vehicle},
    {"cycle", offsetof(pmopt_config, cycle), pmopt_cycle_keys, &pmopt_cycle_n_keys, true,
     pmopt_validate_cycle},
    {"sim", offsetof(pmopt_config, sim), pmopt_sim_keys, &pmopt_sim_n_keys, true,
     pmopt_validate_none},
    {"battery", offsetof(pmopt_config, plant.bat), bat_cfg_keys, &bat_cfg_n_keys, true,
     pmopt_validate_battery},
    {"supercap", offsetof(pmopt_config, plant.sc), sc_cfg_keys, &sc_cfg_n_keys, true,
     pmopt_validate_supercap},
    {"fuelcell", offsetof(pmopt_config, plant.fc), fc_cfg_keys, &fc_cfg_n_keys, true,
     pmopt_validate_fuelcell},
    {"dcdc_fc", offsetof(pmopt_config, plant.dcdc_fc), dcdc_cfg_keys, &dcdc_cfg_n_keys, true,
     pmopt_validate_dcdc},
    {"dcdc_bat", offsetof(pmopt_config, plant.dcdc_bat), dcdc_cfg_keys, &dcdc_cfg_n_keys, true,
     pmopt_validate_dcdc},
    {"dcdc_sc", offsetof(pmopt_config, plant.dcdc_sc), dcdc_cfg_keys, &dcdc_cfg_n_keys, true,
     pmopt_validate_dcdc},
    {"plant_solver", offsetof(pmopt_config, plant), plant_cfg_keys, &plant_cfg_n_keys, true,
     pmopt_validate_none},
    {"objective", offsetof(pmopt_config, objective), pmopt_objective_keys,
     &pmopt_objective_n_keys, true, pmopt_validate_objective},
    {"optimize", offsetof(pmopt_config, optimize), pmopt_optimize_keys, &pmopt_optimize_n_keys,
     true, pmopt_validate_optimize},
};
#define PMOPT_N_SECTIONS (sizeof pmopt_sections / sizeof pmopt_sections[0])

void pmopt_config_defaults(pmopt_config *cfg)
{
    memset(cfg, 0, sizeof *cfg);
    snprintf(cfg->meta.name, sizeof cfg->meta.name, "%s", "pmopt");
    veh_params_default(&cfg->veh);
    snprintf(cfg->cycle.source, sizeof cfg->cycle.source, "%s", "nedc");
    cfg->cycle.idle_lead_s = 0.0;
    cfg->sim.ts_s = 0.01;
    design dn;
    design_nonoptimal(&dn);
    cfg->sim.soc_bat_init_frac = dn.soc_bat_init;
    cfg->sim.soc_sc_init_frac = dn.soc_sc_init;
    plant_params_default(&cfg->plant);
    snprintf(cfg->objective.f1, sizeof cfg->objective.f1, "%s", "fuel");
    snprintf(cfg->objective.formulation, sizeof cfg->objective.formulation, "%s", "penalty");
    snprintf(cfg->objective.f2, sizeof cfg->objective.f2, "%s", "penalty");
    cfg->objective.sustain_tol_kJ = NAN;
    snprintf(cfg->objective.sustain, sizeof cfg->objective.sustain, "%s", "total");
    cfg->objective.alpha = 1.0;
    cfg->objective.beta = 1.0;
    cfg->optimize.pop = 100;
    cfg->optimize.generations = 100;
    cfg->optimize.seed = 1;
    cfg->optimize.threads = 0;
    cfg->optimize.unmet_tol_kJ = 0.01;
    snprintf(cfg->optimize.f3, sizeof cfg->optimize.f3, "%s", "none");
    cfg->optimize.seed_nonoptimal = true;
    cfg->optimize.fix_unvisited = false;
}

/* Reads a whole file; the caller frees '*data'. */
static pmo_status pmopt_read_file(const char *path, char **data, size_t *len, pmo_err *err)
{
    return pmo_read_file(path, (size_t)1 << 24, "a readable file", data, len, err);
}

pmo_status pmopt_config_file_hash(const char *path, uint64_t *hash, pmo_err *err)
{
    if (path == NULL || hash == NULL) {
        return pmo_fail(err, PMO_ERR_ARG, "pmopt_config_file_hash: NULL argument");
    }
    char *data = NULL;
    size_t len = 0;
    pmo_status st = pmopt_read_file(path, &data, &len, err);
    if (st == PMO_OK) {
        *hash = pmo_fnv1a64(PMO_FNV1A64_INIT, data, len);
    }
    free(data);
    return st;
}

/* Line of the "[section]" header in 'text' (1 when absent). */
static size_t pmopt_section_line(const char *text, size_t len, const char *section)
{
    size_t line = 1;
    size_t pos = 0;
    size_t sl = strlen(section);
    while (pos < len) {
        size_t p = pos;
        while (p < len && (text[p] == ' ' || text[p] == '\t')) {
            ++p;
        }
        if (p + sl + 2 <= len && text[p] == '[' && strncmp(text + p + 1, section, sl) == 0 &&
            text[p + 1 + sl] == ']') {
            return line;
        }
        const char *nl = memchr(text + pos, '\n', len - pos);
        if (nl == NULL) {
            break;
        }
        pos = (size_t)(nl - text) + 1;
        ++line;
    }
    return 1;
}

/* The line a validation message is about: the key it starts with ("f2 =
 * ...") when the section holds that key, else the section's header. */
static size_t pmopt_msg_line(const char *text, size_t len, const char *section, const char *msg)
{
    char key[64];
    size_t n = 0;
    while (n + 1 < sizeof key && (isalnum((unsigned char)msg[n]) || msg[n] == '_' || msg[n] == '.')) {
        key[n] = msg[n];
        ++n;
    }
    key[n] = '\0';
    size_t line = n > 0 ? cfg_find_line(text, len, section, key) : 0;
    return line > 0 ? line : pmopt_section_line(text, len, section);
}

static size_t pmopt_section_index(const char *section)
{
    for (size_t i = 0; i < PMOPT_N_SECTIONS; ++i) {
        if (strcmp(pmopt_sections[i].section, section) == 0) {
            return i;
        }
    }
    return PMOPT_N_SECTIONS;
}

const cfg_key *pmopt_config_key(const char *section, const char *key)
{
    size_t s = pmopt_section_index(section);
    if (s == PMOPT_N_SECTIONS) {
        return NULL;
    }
    for (size_t k = 0; k < *pmopt_sections[s].n_keys; ++k) {
        if (strcmp(pmopt_sections[s].keys[k].key, key) == 0) {
            return &pmopt_sections[s].keys[k];
        }
    }
    return NULL;
}

static void pmopt_dirname(const char *path, char *dir, size_t cap)
{
    const char *slash = strrchr(path, '/');
    if (slash == NULL) {
        snprintf(dir, cap, ".");
    } else if (slash == path) {
        snprintf(dir, cap, "/");
    } else {
        snprintf(dir, cap, "%.*s", (int)(slash - path), path);
    }
}

static void pmopt_base_name(const char *path, char *name, size_t cap)
{
    const char *slash = strrchr(path, '/');
    const char *base = slash != NULL ? slash + 1 : path;
    const char *dot = strrchr(base, '.');
    size_t n = dot != NULL && dot > base ? (size_t)(dot - base) : strlen(base);
    snprintf(name, cap, "%.*s", (int)n, base);
}

/* The bindings of every section into 'tmp', and [optimize.bounds]'s key
 * table in 'bkeys' (PMOPT_N_BOUND_KEYS entries, the caller's). */
static void pmopt_bind(pmopt_config *tmp, cfg_key *bkeys, cfg_binding *bind)
{
    for (size_t i = 0; i < PMOPT_N_SECTIONS; ++i) {
        bind[i].section = pmopt_sections[i].section;
        bind[i].base = (char *)tmp + pmopt_sections[i].offset;
        bind[i].keys = pmopt_sections[i].keys;
        bind[i].n_keys = *pmopt_sections[i].n_keys;
        bind[i].optional = pmopt_sections[i].optional;
    }
    /* [optimize.bounds]: one list key (1 or 2 numbers) per decision
     * variable and per row column, named after pm.h's fields. */
    for (size_t k = 0; k < PMOPT_N_BOUND_KEYS; ++k) {
        bkeys[k] = (cfg_key){.key = pmopt_bounds_key(k),
                             .type = CFG_LIST,
                             .offset = offsetof(pmopt_bounds_spec, v) + k * sizeof tmp->bounds.v[0],
                             .count_offset = offsetof(pmopt_bounds_spec, n) + k * sizeof(size_t),
                             .capacity = 2,
                             .min = -1e6,
                             .max = 1e6,
                             .help = "LO, HI (searched) or VALUE (fixed)"};
    }
    bind[PMOPT_N_SECTIONS] =
        (cfg_binding){"optimize.bounds", &tmp->bounds, bkeys, PMOPT_N_BOUND_KEYS, true};
}

/* Index of the section that 'lhs' ("SECTION.KEY") names: the longest
 * section name followed by '.' (so "optimize.bounds.b_min" is
 * [optimize.bounds]); PMOPT_N_SECTIONS for [optimize.bounds], -1 if none. */
static long pmopt_set_section(const char *lhs, size_t lhs_len, size_t *name_len)
{
    long best = -1;
    size_t best_len = 0;
    for (size_t i = 0; i <= PMOPT_N_SECTIONS; ++i) {
        const char *sec = i < PMOPT_N_SECTIONS ? pmopt_sections[i].section : "optimize.bounds";
        size_t n = strlen(sec);
        if (n + 1 < lhs_len && strncmp(lhs, sec, n) == 0 && lhs[n] == '.' && n > best_len) {
            best = (long)i;
            best_len = n;
        }
    }
    *name_len = best_len;
    return best;
}

/* Applies the --set overrides to 'tmp' (parsed from the file already),
 * marking the sections they touch.  Errors "--set: ...". */
static pmo_status pmopt_apply_sets(pmopt_config *tmp, const char *const *sets, size_t n_sets,
                                   cfg_key *bkeys, bool *touched, pmo_err *err)
{
    if (n_sets > PMOPT_MAX_SETS) {
        return pmo_fail(err, PMO_ERR_PARSE, "--set: %zu overrides (expected at most %d)", n_sets,
                        PMOPT_MAX_SETS);
    }
    cfg_binding bind[PMOPT_N_SECTIONS + 1];
    pmopt_bind(tmp, bkeys, bind);
    for (size_t i = 0; i <= PMOPT_N_SECTIONS; ++i) {
        bind[i].optional = true;
    }
    for (size_t k = 0; k < n_sets; ++k) {
        const char *arg = sets[k];
        const char *eq = strchr(arg, '=');
        size_t arg_len = strlen(arg);
        if (arg_len >= PMOPT_SET_LEN) {
            return pmo_fail(err, PMO_ERR_PARSE, "--set: '%.40s...' is %zu characters long "
                                                "(expected at most %d)",
                            arg, arg_len, PMOPT_SET_LEN - 1);
        }
        for (const char *c = arg; *c != '\0'; ++c) {
            if (*c < 0x20 || *c > 0x7e) {
                return pmo_fail(err, PMO_ERR_PARSE, "--set: '%s' holds a control or non-ASCII "
                                                    "character (expected SECTION.KEY=VALUE)",
                                arg);
            }
        }
        size_t name_len = 0;
        long sec = eq != NULL ? pmopt_set_section(arg, (size_t)(eq - arg), &name_len) : -1;
        if (eq == NULL || eq == arg || eq[1] == '\0') {
            return pmo_fail(err, PMO_ERR_PARSE, "--set: '%s' (expected SECTION.KEY=VALUE, e.g. "
                                                "supercap.r2_module_Ohm=1e9)",
                            arg);
        }
        if (sec < 0) {
            return pmo_fail(err, PMO_ERR_PARSE, "--set: '%.*s' names no section of the config "
                                                "(expected SECTION.KEY with SECTION one of "
                                                "vehicle, cycle, sim, battery, supercap, "
                                                "fuelcell, dcdc_*, plant_solver, objective, "
                                                "optimize, optimize.bounds)",
                            (int)(eq - arg), arg);
        }
        for (size_t j = 0; j < k; ++j) {
            const char *eq2 = strchr(sets[j], '=');
            if ((size_t)(eq2 - sets[j]) == (size_t)(eq - arg) &&
                strncmp(sets[j], arg, (size_t)(eq - arg)) == 0) {
                return pmo_fail(err, PMO_ERR_PARSE, "--set: %.*s given twice (expected each "
                                                    "key once)",
                                (int)(eq - arg), arg);
            }
        }
        const char *section = (size_t)sec < PMOPT_N_SECTIONS ? pmopt_sections[sec].section
                                                             : "optimize.bounds";
        char text[PMOPT_SET_LEN + 64];
        snprintf(text, sizeof text, "[%s]\n%.*s = %s\n", section,
                 (int)(eq - arg - (ptrdiff_t)name_len - 1), arg + name_len + 1, eq + 1);
        pmo_err e;
        pmo_err_clear(&e);
        if (cfg_parse_override(text, "--set", bind, PMOPT_N_SECTIONS + 1, &e) != PMO_OK) {
            /* "--set:2: [section] what" -> "--set: ARG: [section] what" */
            const char *what = e.msg;
            if (strncmp(what, "--set:", 6) == 0) {
                what += 6;
                while (*what >= '0' && *what <= '9') {
                    ++what;
                }
                what += *what == ':' ? 1 : 0;
                what += *what == ' ' ? 1 : 0;
            }
            return pmo_fail(err, PMO_ERR_PARSE, "--set: %s: %s", arg, what);
        }
        touched[sec] = true;
        snprintf(tmp->sets[tmp->n_sets++], PMOPT_SET_LEN, "%s", arg);
    }
    return PMO_OK;
}

pmo_status pmopt_config_load(const char *path, pmopt_config *cfg, pmo_err *err)
{
    return pmopt_config_load_set(path, NULL, 0, cfg, err);
}

pmo_status pmopt_config_load_set(const char *path, const char *const *sets, size_t n_sets,
                                 pmopt_config *cfg, pmo_err *err)
{
    if (path == NULL || cfg == NULL || (sets == NULL && n_sets > 0)) {
        return pmo_fail(err, PMO_ERR_ARG, "pmopt_config_load: NULL argument");
    }
    if (strlen(path) >= PMOPT_CONFIG_PATH_LEN) {
        return pmo_fail(err, PMO_ERR_ARG, "%.64s...:0: path too long (expected < %d bytes)", path,
                        PMOPT_CONFIG_PATH_LEN);
    }
    pmopt_config *tmp = malloc(sizeof *tmp);
    cfg_key *bkeys = calloc(PMOPT_N_BOUND_KEYS, sizeof *bkeys);
    if (tmp == NULL || bkeys == NULL) {
        free(tmp);
        free(bkeys);
        return pmo_fail(err, PMO_ERR_NOMEM, "%s:0: out of memory", path);
    }
    pmopt_config_defaults(tmp);
    pmopt_base_name(path, tmp->meta.name, sizeof tmp->meta.name);
    bool touched[PMOPT_N_SECTIONS + 1] = {false};
    char *text = NULL;
    size_t len = 0;
    pmo_status st = pmo_as_input_error(pmopt_read_file(path, &text, &len, err), err);
    if (st == PMO_OK) {
        tmp->content_hash = pmo_fnv1a64(PMO_FNV1A64_INIT, text, len);
        cfg_binding bind[PMOPT_N_SECTIONS + 1];
        pmopt_bind(tmp, bkeys, bind);
        st = cfg_parse_file(path, bind, PMOPT_N_SECTIONS + 1, err);
    }
    if (st == PMO_OK) {
        st = pmopt_apply_sets(tmp, sets, n_sets, bkeys, touched, err);
    }
    /* where a rule broken after the overrides is reported: at the --set
     * when one touched the section, else in the file */
#define WHERE(sec_index, line) (touched[sec_index] ? "--set" : path), \
                               (touched[sec_index] ? "" : ":"), \
                               (touched[sec_index] ? (size_t)0 : (line))
    if (st == PMO_OK) {
        /* The battery's capacity follows from energy_stored_MJ unless capacity_Ah is set. */
        pmo_err rerr;
        pmo_err_clear(&rerr);
        if (bat_params_resolve(&tmp->plant.bat, &rerr) != PMO_OK) {
            size_t bi = pmopt_section_index("battery");
            st = pmo_fail(err, PMO_ERR_PARSE, "%s%s%.0zu: [battery] %s",
                          WHERE(bi, pmopt_section_line(text, len, "battery")), rerr.msg);
        }
    }
    for (size_t i = 0; i < PMOPT_N_SECTIONS && st == PMO_OK; ++i) {
        pmo_err verr;
        pmo_err_clear(&verr);
        if (pmopt_sections[i].validate((const char *)tmp + pmopt_sections[i].offset, &verr) !=
            PMO_OK) {
            st = pmo_fail(err, PMO_ERR_PARSE, "%s%s%.0zu: [%s] %s",
                          WHERE(i, pmopt_msg_line(text, len, pmopt_sections[i].section,
                                                  verr.msg)),
                          pmopt_sections[i].section, verr.msg);
        }
    }
    if (st == PMO_OK) {
        /* Cross-section rules: one bus voltage for the vehicle and every converter. */
        pmo_err perr;
        pmo_err_clear(&perr);
        tmp->plant.u_bus_ref_V = tmp->veh.u_bus_ref_V;
        if (plant_params_validate(&tmp->plant, &perr) != PMO_OK) {
            st = pmo_fail(err, PMO_ERR_PARSE,
                          "%s:%zu: %s (expected every [dcdc_*] u_ref_V equal to [vehicle] "
                          "u_bus_ref_V)",
                          n_sets > 0 ? "--set" : path,
                          n_sets > 0 ? (size_t)0 : pmopt_section_line(text, len, "vehicle"),
                          perr.msg);
        }
    }
    if (st == PMO_OK) {
        /* The initial SoCs inside the storages' windows (the campaign would
         * start outside its own constraints). */
        const struct {
            const char *key;
            double v, lo, hi;
            const char *what;
        } socs[2] = {{"soc_bat_init_frac", tmp->sim.soc_bat_init_frac,
                      tmp->plant.bat.soc_min_frac, tmp->plant.bat.soc_max_frac, "battery"},
                     {"soc_sc_init_frac", tmp->sim.soc_sc_init_frac, tmp->plant.sc.soc_min_frac,
                      tmp->plant.sc.soc_max_frac, "supercap"}};
        size_t si = pmopt_section_index("sim");
        for (size_t k = 0; k < 2 && st == PMO_OK; ++k) {
            if (socs[k].v < socs[k].lo || socs[k].v > socs[k].hi) {
                size_t line = cfg_find_line(text, len, "sim", socs[k].key);
                st = pmo_fail(err, PMO_ERR_PARSE,
                              "%s%s%.0zu: [sim] %s = %g outside the %s's window (expected %g .. "
                              "%g, its soc_min_frac .. soc_max_frac)",
                              WHERE(si, line > 0 ? line : pmopt_section_line(text, len, "sim")),
                              socs[k].key, socs[k].v, socs[k].what, socs[k].lo, socs[k].hi);
            }
        }
    }
#undef WHERE
    if (st == PMO_OK) {
        snprintf(tmp->path, sizeof tmp->path, "%s", path);
        pmopt_dirname(path, tmp->dir, sizeof tmp->dir);
        *cfg = *tmp;
    }
    free(text);
    free(bkeys);
    free(tmp);
    return st;
}

void pmopt_config_cycle_file(const pmopt_config *cfg, const char *override_csv, char *buf,
                             size_t cap)
{
    char given[2 * PMOPT_CONFIG_PATH_LEN + 2];
    if (override_csv != NULL) {
        snprintf(given, sizeof given, "%s", override_csv);
    } else if (strcmp(cfg->cycle.source, "nedc") == 0) {
        snprintf(buf, cap, "nedc");
        return;
    } else if (cfg->cycle.source[0] == '/' || cfg->dir[0] == '\0') {
        snprintf(given, sizeof given, "%s", cfg->cycle.source);
    } else {
        snprintf(given, sizeof given, "%s/%s", cfg->dir, cfg->cycle.source);
    }
    char *abs = realpath(given, NULL);
    snprintf(buf, cap, "%s", abs != NULL ? abs : given);
    free(abs);
}

pmo_status pmopt_config_load_cycle(const pmopt_config *cfg, const char *override_csv, cycle *out,
                                   pmo_err *err)
{
    if (cfg == NULL || out == NULL) {
        return pmo_fail(err, PMO_ERR_ARG, "pmopt_config_load_cycle: NULL argument");
    }
    pmo_status st;
    if (override_csv != NULL) {
        st = pmo_as_input_error(cycle_load_csv(override_csv, out, err), err);
    } else {
        if (strcmp(cfg->cycle.source, "nedc") == 0) {
            st = cycle_nedc(0.0, out, err);
        } else {
            char resolved[2 * PMOPT_CONFIG_PATH_LEN + 2];
            if (cfg->cycle.source[0] == '/' || cfg->dir[0] == '\0') {
                snprintf(resolved, sizeof resolved, "%s", cfg->cycle.source);
            } else {
                snprintf(resolved, sizeof resolved, "%s/%s", cfg->dir, cfg->cycle.source);
            }
            st = pmo_as_input_error(cycle_load_csv(resolved, out, err), err);
        }
        if (st == PMO_OK) {
            st = cycle_prepend_idle(out, cfg->cycle.idle_lead_s, err);
            if (st != PMO_OK) {
                cycle_free(out);
            }
        }
    }
    if (st == PMO_OK) {
        /* the bus load holds two doubles per sample: bound the samples */
        double duration_s = cycle_duration_s(out);
        double samples = duration_s / cfg->sim.ts_s;
        if (samples > PMOPT_MAX_SAMPLES) {
            cycle_free(out);
            st = pmo_fail(err, PMO_ERR_PARSE,
                          "%s:%zu: [sim] ts_s = %g over the cycle's %g s gives %.3g samples "
                          "(expected at most %g, %g MB of bus load)",
                          cfg->path, cfg_find_line_in_file(cfg->path, "sim", "ts_s"),
                          cfg->sim.ts_s, duration_s, samples, PMOPT_MAX_SAMPLES,
                          PMOPT_MAX_SAMPLES * 16.0 / 1e6);
        }
    }
    return st;
}
