/*
 * params_io.c -- read and write the controller parameter file (params_io.h).
 * The key tables are built from the design's field descriptors (design.h),
 * so a new field in the controller needs no change here.
 */
#include "params_io.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cfg.h"
#include "pmo_io.h"

#define PARAMS_SECTION_LEN 64
#define PARAMS_N_BINDINGS (PM_N_MODES + 4)

typedef struct params_tables {
    char section[PM_N_MODES][PARAMS_SECTION_LEN];
    cfg_key row_keys[PM_N_MODES][PM_ROW_WIDTH];
    cfg_key bounds[6];
    cfg_key init[2];
    cfg_key settings[PM_N_SETTINGS];
    cfg_key prov[1];
    cfg_binding bind[PARAMS_N_BINDINGS];
} params_tables;

/* Accepted ranges in the file; design_validate checks the rest. */
static void field_range(const design_field_desc *fd, double *lo, double *hi)
{
    if (strcmp(fd->unit, "soc") == 0) {
        *lo = 0.0;
        *hi = 1.0;
    } else if (strcmp(fd->key, "powersplit") == 0) {
        *lo = -100.0;
        *hi = 100.0;
    } else if (strcmp(fd->key, "ts_s") == 0) {
        *lo = 1e-6;
        *hi = 10.0;
    } else {
        *lo = -1e6;
        *hi = 1e6;
    }
}

static cfg_key key_for(const design_field_desc *fd, size_t offset, bool required)
{
    cfg_key k;
    memset(&k, 0, sizeof k);
    k.key = fd->key;
    k.type = CFG_DOUBLE;
    k.offset = offset;
    field_range(fd, &k.min, &k.max);
    k.required = required;
    k.help = fd->name;
    return k;
}

/* Byte offset of design field 'i' inside 'base' (the struct the section
 * is bound to). */
static size_t field_offset(const pmopt_params_file *pf, size_t i, const void *base)
{
    const unsigned char *slot;
    if (i == DESIGN_F_SOC_BAT_INIT) {
        slot = (const unsigned char *)&pf->design.soc_bat_init;
    } else if (i == DESIGN_F_SOC_SC_INIT) {
        slot = (const unsigned char *)&pf->design.soc_sc_init;
    } else {
        size_t pm_i = i < PM_N_VEC ? i : i - DESIGN_N_INIT;
        slot = (const unsigned char *)&pf->design.ctrl + pm_field(pm_i)->offset;
    }
    return (size_t)(slot - (const unsigned char *)base);
}

bool pmopt_params_range(size_t i, double *lo, double *hi)
{
    design_field_desc fd;
    if (!design_field(i, &fd)) {
        return false;
    }
    field_range(&fd, lo, hi);
    return true;
}

bool pmopt_params_in_range(const pmopt_params_file *pf, size_t *bad, double *lo, double *hi)
{
    for (size_t i = 0; i < DESIGN_N_FIELDS; ++i) {
        design_field_desc fd;
        if (!design_field(i, &fd)) {
            continue;
        }
        double a, b, v = design_get(&pf->design, i);
        field_range(&fd, &a, &b);
        if (!(v >= a && v <= b)) {
            *bad = i;
            *lo = a;
            *hi = b;
            return false;
        }
    }
    return true;
}

static void build_tables(params_tables *t, pmopt_params_file *pf)
{
    memset(t, 0, sizeof *t);
    size_t nb = 0, nbounds = 0, ninit = 0, nset = 0;
    for (size_t i = 0; i < DESIGN_N_FIELDS; ++i) {
        design_field_desc fd;
        design_field(i, &fd);
        if (fd.mode != PM_MODE_NONE) {
            size_t m = (size_t)fd.mode - 1;
            size_t j = i - m * PM_ROW_WIDTH;
            t->row_keys[m][j] = key_for(&fd, field_offset(pf, i, &pf->design.ctrl.rows[m]), true);
        } else if (strcmp(fd.group, "settings") == 0) {
            t->settings[nset++] = key_for(&fd, field_offset(pf, i, pf), false);
        } else if (strcmp(fd.group, "init") == 0) {
            t->init[ninit++] = key_for(&fd, field_offset(pf, i, pf), true);
        } else {
            t->bounds[nbounds++] = key_for(&fd, field_offset(pf, i, pf), true);
        }
    }
    for (size_t m = 0; m < PM_N_MODES; ++m) {
        snprintf(t->section[m], sizeof t->section[m], "mode.%s",
                 pm_mode_describe((pm_mode)(m + 1))->name);
        t->bind[nb++] = (cfg_binding){t->section[m], &pf->design.ctrl.rows[m], t->row_keys[m],
                                      PM_ROW_WIDTH, false};
    }
    t->bind[nb++] = (cfg_binding){"bounds", pf, t->bounds, nbounds, false};
    t->bind[nb++] = (cfg_binding){"init", pf, t->init, ninit, false};
    t->bind[nb++] = (cfg_binding){"settings", pf, t->settings, nset, true};
    t->prov[0] = (cfg_key){.key = "source",
                           .type = CFG_STRING,
                           .offset = offsetof(pmopt_params_file, provenance),
                           .capacity = PMOPT_PROVENANCE_LEN,
                           .help = "where the parameter set comes from"};
    t->bind[nb++] = (cfg_binding){"provenance", pf, t->prov, 1, true};
}

pmo_status pmopt_params_read(const char *path, const pm_params *settings_from,
                             pmopt_params_file *out, pmo_err *err)
{
    pmopt_params_file *pf = calloc(1, sizeof *pf);
    params_tables *t = calloc(1, sizeof *t);
    pmo_status st = PMO_ERR_NOMEM;
    if (pf == NULL || t == NULL) {
        pmo_fail(err, st, "%s: out of memory", path);
        goto done;
    }
    design_nonoptimal(&pf->design);
    if (settings_from != NULL) {
        pf->design.ctrl = *settings_from;
    }
    build_tables(t, pf);
    st = pmo_as_input_error(cfg_parse_file(path, t->bind, PARAMS_N_BINDINGS, err), err);
    if (st != PMO_OK) {
        goto done;
    }
    size_t bad = 0;
    pm_status ps = design_validate(&pf->design, &bad);
    if (ps != PM_OK) {
        design_field_desc fd;
        bool known = design_field(bad, &fd);
        char section[PARAMS_SECTION_LEN];
        design_field_section(bad, section, sizeof section);
        if (!known) {
            snprintf(section, sizeof section, "?");
        }
        size_t line = known ? cfg_find_line_in_file(path, section, fd.key) : 0;
        st = pmo_fail(err, PMO_ERR_PARSE,
                      "%s:%zu: [%s] %s: %s (expected i_bat_min_A <= i_bat_max_A, positive rate "
                      "limits, b_min < b_max, sc_min <= sc_opt_low < sc_opt_high <= sc_max)",
                      path, line != 0 ? line : 1, section, known ? fd.key : "?",
                      pm_status_str(ps));
        goto done;
    }
    *out = *pf;
    st = PMO_OK;
done:
    free(t);
    free(pf);
    return st;
}

/* The provenance is one INI value: it may not contain a newline (it would
 * end the value) nor ';' or '#' (they would start a comment), and the line
 * must fit the INI reader's line length.  Control characters become blanks,
 * comment characters ',', and a longer text is cut with "...". */
#define PARAMS_PROVENANCE_WRITE_MAX 180

static void write_clean(FILE *fp, const char *s)
{
    size_t n = 0;
    for (; *s != '\0'; ++s, ++n) {
        if (n == PARAMS_PROVENANCE_WRITE_MAX) {
            fputs("...", fp);
            return;
        }
        unsigned char c = (unsigned char)*s;
        if (c < 0x20 || c == 0x7f) {
            c = ' ';
        } else if (c == ';' || c == '#') {
            c = ',';
        }
        fputc(c, fp);
    }
}

pmo_status pmopt_params_write(const char *path, const pmopt_params_file *pf, pmo_err *err)
{
    pmo_atomic_file f;
    pmo_status st = pmo_atomic_open(&f, path, err);
    if (st != PMO_OK) {
        return st;
    }
    fprintf(f.fp, "; pmopt controller parameters (pm.h): one [mode.*] row per mode,\n"
                  "; the mode-independent boundaries and the initial SoCs.\n");
    if (pf->provenance[0] != '\0') {
        fprintf(f.fp, "[provenance]\nsource = ");
        write_clean(f.fp, pf->provenance);
        fprintf(f.fp, "\n");
    }
    char prev[PARAMS_SECTION_LEN] = "";
    char section[PARAMS_SECTION_LEN];
    for (size_t i = 0; i < DESIGN_N_FIELDS; ++i) {
        design_field_desc fd;
        design_field(i, &fd);
        design_field_section(i, section, sizeof section);
        if (strcmp(section, prev) != 0) {
            snprintf(prev, sizeof prev, "%s", section);
            fprintf(f.fp, "\n[%s]\n", section);
            if (fd.mode != PM_MODE_NONE) {
                fprintf(f.fp, "; %s: %s\n", pm_mode_describe(fd.mode)->condition,
                        pm_mode_describe(fd.mode)->intent);
            }
        }
        fprintf(f.fp, "%s = %.17g\n", fd.key, design_get(&pf->design, i));
    }
    return pmo_atomic_commit(&f, err);
}

pmo_status pmopt_params_load_for(const char *path, double ts_s, pmopt_params_file *pf,
                                 pmo_err *err)
{
    memset(pf, 0, sizeof *pf);
    design_nonoptimal(&pf->design);
    pf->design.ctrl.ts_s = ts_s;
    snprintf(pf->provenance, sizeof pf->provenance, "built-in non-optimal set");
    if (path == NULL) {
        return PMO_OK;
    }
    pm_params base = pf->design.ctrl;
    pmo_status st = pmopt_params_read(path, &base, pf, err);
    if (st != PMO_OK) {
        return pmo_as_input_error(st, err);
    }
    if (!(fabs(pf->design.ctrl.ts_s - ts_s) <= 1e-12)) {
        /* only a parameter file can set a ts_s other than the config's */
        return pmo_fail(err, PMO_ERR_PARSE,
                        "%s:%zu: [settings] ts_s = %g differs from the config's [sim] ts_s = %g "
                        "(expected the same sample time)",
                        path, cfg_find_line_in_file(path, "settings", "ts_s"), pf->design.ctrl.ts_s,
                        ts_s);
    }
    return PMO_OK;
}
