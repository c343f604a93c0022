/*
 * design.c -- the controller parameter set with its operating point, as one
 * flat view (design.h).  Controller fields are read and written through
 * pm.h's field descriptors, so a new controller field needs no change here.
 */
#include "design.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* The non-optimal set's operating point: the middle of both windows' upper
 * halves, so that the hand-set rows can both charge and discharge. */
#define DESIGN_NONOPT_SOC_BAT 0.6
#define DESIGN_NONOPT_SOC_SC 0.65

static const design_field_desc design_init_fields[DESIGN_N_INIT] = {
    {"soc_bat_init", "soc_bat_init", "soc", PM_MODE_NONE, "init"},
    {"soc_sc_init", "soc_sc_init", "soc", PM_MODE_NONE, "init"},
};

/* pm_field index of design field i (i outside the init fields). */
static size_t design_pm_index(size_t i)
{
    return i < PM_N_VEC ? i : i - DESIGN_N_INIT;
}

bool design_field(size_t i, design_field_desc *out)
{
    if (i >= DESIGN_N_FIELDS) {
        return false;
    }
    if (i == DESIGN_F_SOC_BAT_INIT || i == DESIGN_F_SOC_SC_INIT) {
        *out = design_init_fields[i - PM_N_VEC];
        return true;
    }
    const pm_field_desc *fd = pm_field(design_pm_index(i));
    out->name = fd->name;
    out->key = fd->key;
    out->unit = fd->unit;
    out->mode = fd->mode;
    out->group = fd->mode != PM_MODE_NONE ? "mode" : (i >= DESIGN_N_VEC ? "settings" : "bounds");
    return true;
}

const char *design_field_name(size_t i)
{
    design_field_desc fd;
    return design_field(i, &fd) ? fd.name : NULL;
}

void design_field_section(size_t i, char *buf, size_t n)
{
    design_field_desc fd;
    if (!design_field(i, &fd)) {
        snprintf(buf, n, "%s", "");
    } else if (fd.mode != PM_MODE_NONE) {
        snprintf(buf, n, "mode.%s", pm_mode_describe(fd.mode)->name);
    } else {
        snprintf(buf, n, "%s", fd.group);
    }
}

static pm_real *design_pm_slot(pm_params *p, size_t pm_i)
{
    return (pm_real *)(void *)((unsigned char *)p + pm_field(pm_i)->offset);
}

double design_get(const design *d, size_t i)
{
    if (i >= DESIGN_N_FIELDS) {
        return NAN;
    }
    if (i == DESIGN_F_SOC_BAT_INIT) {
        return d->soc_bat_init;
    }
    if (i == DESIGN_F_SOC_SC_INIT) {
        return d->soc_sc_init;
    }
    pm_real v;
    memcpy(&v, (const unsigned char *)&d->ctrl + pm_field(design_pm_index(i))->offset, sizeof v);
    return v;
}

void design_set(design *d, size_t i, double v)
{
    if (i >= DESIGN_N_FIELDS) {
        return;
    }
    if (i == DESIGN_F_SOC_BAT_INIT) {
        d->soc_bat_init = v;
    } else if (i == DESIGN_F_SOC_SC_INIT) {
        d->soc_sc_init = v;
    } else {
        *design_pm_slot(&d->ctrl, design_pm_index(i)) = v;
    }
}

void design_to_vector(const design *d, double *x)
{
    for (size_t i = 0; i < DESIGN_N_VEC; ++i) {
        x[i] = design_get(d, i);
    }
}

void design_from_vector(design *d, const double *x)
{
    for (size_t i = 0; i < DESIGN_N_VEC; ++i) {
        design_set(d, i, x[i]);
    }
}

void design_nonoptimal(design *d)
{
    pm_params_nonoptimal(&d->ctrl);
    d->soc_bat_init = DESIGN_NONOPT_SOC_BAT;
    d->soc_sc_init = DESIGN_NONOPT_SOC_SC;
}

static pm_status design_bad(size_t *bad_field, size_t i, pm_status s)
{
    if (bad_field != NULL) {
        *bad_field = i;
    }
    return s;
}

/* The order of pm_params_validate over the flat view: non-finite values
 * first (in field order), then ranges (rows, boundaries, the initial SoCs,
 * the settings), then the ordering rules. */
pm_status design_validate(const design *d, size_t *bad_field)
{
    size_t bad = 0;
    pm_status ps = pm_params_validate(&d->ctrl, &bad);
    const double init[DESIGN_N_INIT] = {d->soc_bat_init, d->soc_sc_init};
    if ((ps == PM_ERR_NONFINITE || ps == PM_ERR_RANGE) && bad < PM_N_VEC) {
        return design_bad(bad_field, bad, ps);
    }
    for (size_t k = 0; k < DESIGN_N_INIT; ++k) {
        if (!isfinite(init[k])) {
            return design_bad(bad_field, PM_N_VEC + k, PM_ERR_NONFINITE);
        }
    }
    if (ps == PM_ERR_NONFINITE) {
        return design_bad(bad_field, bad + DESIGN_N_INIT, ps);
    }
    for (size_t k = 0; k < DESIGN_N_INIT; ++k) {
        if (init[k] < 0.0 || init[k] > 1.0) {
            return design_bad(bad_field, PM_N_VEC + k, PM_ERR_RANGE);
        }
    }
    if (ps != PM_OK) {
        return design_bad(bad_field, bad < PM_N_VEC ? bad : bad + DESIGN_N_INIT, ps);
    }
    return PM_OK;
}
