/*
 * design.h -- what the offline design workflow varies and stores: the
 * embedded controller's parameter set (controller/pm.h, struct pm_params:
 * LUT rows, boundaries, fixed settings) together with the operating point
 * the set is evaluated from, the initial states of charge of battery and
 * supercapacitor.  The initial SoCs are plant state, not controller data:
 * they never reach the firmware, but the paper's formulation searches them
 * with the rows (section 6.1: "optimization of controller parameters along
 * with boundaries and initial conditions"), parameter files carry them in
 * [init], and front.csv has a column for each.
 *
 * Flat view, DESIGN_N_FIELDS fields, in this order (front.csv columns and
 * the parameter file follow it):
 *   0 .. PM_N_VEC-1          the controller's decision variables (pm_field 0..)
 *   PM_N_VEC, PM_N_VEC+1     soc_bat_init, soc_sc_init (section [init])
 *   DESIGN_N_VEC ..          the controller's fixed settings ts_s,
 *                            i_deadband_A, i_hyst_A, soc_hyst (pm_field
 *                            PM_N_VEC ..)
 * Fields 0 .. DESIGN_N_VEC-1 are the optimizer's decision variables.
 *
 * Nothing here allocates or prints; every function is reentrant.
 */
#ifndef PMOPT_DESIGN_H
#define PMOPT_DESIGN_H

#include <stdbool.h>
#include <stddef.h>

#include "pm.h"

#define DESIGN_N_INIT 2
#define DESIGN_N_VEC (PM_N_VEC + DESIGN_N_INIT)       /* 92 */
#define DESIGN_N_FIELDS (DESIGN_N_VEC + PM_N_SETTINGS) /* 96 */
#define DESIGN_F_SOC_BAT_INIT PM_N_VEC
#define DESIGN_F_SOC_SC_INIT (PM_N_VEC + 1)

typedef struct design {
    pm_params ctrl;      /* the firmware's parameter set */
    double soc_bat_init; /* battery SoC at the start of the cycle, fraction */
    double soc_sc_init;  /* supercap SoC at the start of the cycle, fraction */
} design;

/* One field of the flat view. */
typedef struct design_field_desc {
    const char *name;  /* unique: "<mode>.<key>" for rows, else the key */
    const char *key;   /* member name */
    const char *unit;  /* as pm_field_desc: "A", "A/s", "1", "soc", "s" */
    pm_mode mode;      /* the row's mode, PM_MODE_NONE otherwise */
    const char *group; /* "mode" (a row), "bounds", "init" or "settings" */
} design_field_desc;

/* Descriptor of field 'i' into '*out'; false (and '*out' untouched) when
 * i >= DESIGN_N_FIELDS. */
bool design_field(size_t i, design_field_desc *out);

/* The name of field 'i' (design_field_desc.name), NULL for a bad index. */
const char *design_field_name(size_t i);

/* The parameter-file section of field 'i': "mode.<name>", "bounds", "init"
 * or "settings", into 'buf' of 'n' bytes ("" for a bad index). */
void design_field_section(size_t i, char *buf, size_t n);

/* Value of field 'i' (NaN for a bad index) and its assignment (ignored for
 * a bad index). */
double design_get(const design *d, size_t i);
void design_set(design *d, size_t i, double v);

/* The DESIGN_N_VEC decision variables into / from 'x'; the settings of 'd'
 * are neither read nor changed. */
void design_to_vector(const design *d, double *x);
void design_from_vector(design *d, const double *x);

/* The built-in non-optimal set (pm_params_nonoptimal) with its operating
 * point SoC_b 0.6, SoC_sc 0.65. */
void design_nonoptimal(design *d);

/* pm_params_validate, and each initial SoC finite and in [0, 1].  On an
 * error '*bad_field' (may be NULL) is the design index of the first
 * offending field (pm_params_validate's index mapped into the flat view). */
pm_status design_validate(const design *d, size_t *bad_field);

#endif /* PMOPT_DESIGN_H */
