/*
 * pmfmu_pset.c -- the controller's parameter set as FMU parameters
 * (pmfmu_pset.h).
 */
#include "pmfmu_pset.h"

#include <math.h>

#include "pmfmu_model.h"
#include "pmfmu_vars.h"

#define PMFMU_N_ROW_FIELDS ((size_t)PM_N_MODES * (size_t)PM_ROW_WIDTH)

static const char *const pmfmu_field_names[PM_N_FIELDS] = {PMFMU_FIELD_NAME_LIST};

const char *pmfmu_pm_status_text(pm_status s)
{
#define PMFMU_AS_STATUS_TEXT(name, text) text,
    static const char *const texts[PM_STATUS_COUNT] = {PM_STATUS_LIST(PMFMU_AS_STATUS_TEXT)};
    return (unsigned)s < (unsigned)PM_STATUS_COUNT ? texts[s] : "unknown status";
}

const char *pmfmu_pset_name(size_t i)
{
    return i < (size_t)PM_N_FIELDS ? pmfmu_field_names[i] : "?";
}

/* Row fields mode by mode, then the boundaries, then the settings
 * (pm_core.h, "Flat view"). */
pm_real *pmfmu_pset_field(pm_params *p, size_t i)
{
    pm_real *v = NULL;
    if (i < PMFMU_N_ROW_FIELDS) {
        pm_row *r = &p->rows[i / (size_t)PM_ROW_WIDTH];
        switch (i % (size_t)PM_ROW_WIDTH) {
        case PM_COL_I_FCIN: v = &r->i_fcin_A; break;
        case PM_COL_POWERSPLIT: v = &r->powersplit; break;
        case PM_COL_I_BAT_MAX: v = &r->i_bat_max_A; break;
        case PM_COL_I_BAT_MIN: v = &r->i_bat_min_A; break;
        case PM_COL_RATELIMIT_FC: v = &r->ratelimit_fc_Aps; break;
        default: v = &r->ratelimit_bat_Aps; break;
        }
        return v;
    }
    switch (i) {
    case PM_FIELD_B_MIN: v = &p->b_min; break;
    case PM_FIELD_B_MAX: v = &p->b_max; break;
    case PM_FIELD_SC_MIN: v = &p->sc_min; break;
    case PM_FIELD_SC_MAX: v = &p->sc_max; break;
    case PM_FIELD_SC_OPT_LOW: v = &p->sc_opt_low; break;
    case PM_FIELD_SC_OPT_HIGH: v = &p->sc_opt_high; break;
    case PM_FIELD_TS: v = &p->ts_s; break;
    case PM_FIELD_DEADBAND: v = &p->i_deadband_A; break;
    case PM_FIELD_HYST_I: v = &p->i_hyst_A; break;
    case PM_FIELD_HYST_SOC: v = &p->soc_hyst; break;
    default: break;
    }
    return v;
}

size_t pmfmu_pset_locate(unsigned vr, size_t n_sets, size_t *set)
{
    unsigned k = vr / PMFMU_VR_SET_STRIDE;
    unsigned i = vr % PMFMU_VR_SET_STRIDE;
    if (k >= 1u && (size_t)(k - 1u) < n_sets && i < (unsigned)PM_N_FIELDS) {
        if (set != NULL) {
            *set = (size_t)(k - 1u);
        }
        return (size_t)i;
    }
    return (size_t)PM_N_FIELDS;
}

int pmfmu_pset_set(const pmfmu_base *b, pm_params *p, bool *changed, size_t i, double v)
{
    if (i == (size_t)PM_FIELD_TS) {
        return pmfmu_logf(b, PMFMU_ERROR,
                          "setReal: ts_s is the FMU's fixed communication step, a constant "
                          "(expected a new FMU from a parameter file with another ts_s)");
    }
    if (i >= (size_t)PM_N_VEC && b->phase == PMFMU_STEP) {
        return pmfmu_logf(b, PMFMU_ERROR,
                          "setReal: %s is a fixed parameter (expected it set before "
                          "initialization ends)",
                          pmfmu_pset_name(i));
    }
    pm_real *f = pmfmu_pset_field(p, i);
    if (f == NULL) {
        return pmfmu_logf(b, PMFMU_ERROR, "setReal: no parameter field %zu", i);
    }
    *f = (pm_real)v;
    *changed = true;
    return PMFMU_OK;
}

int pmfmu_pset_validate(const pmfmu_base *b, const pm_params *p, bool *changed,
                        const char *function)
{
    size_t bad = (size_t)PM_N_FIELDS;
    pm_status s = pm_params_validate(p, &bad);
    if (s == PM_OK) {
        *changed = false;
        return PMFMU_OK;
    }
    pm_params copy = *p;
    const pm_real *f = pmfmu_pset_field(&copy, bad);
    return pmfmu_logf(b, PMFMU_ERROR,
                      "%s: parameter %s = %.17g: %s (expected a set that pm_params_validate "
                      "accepts)",
                      function, pmfmu_pset_name(bad), f != NULL ? (double)*f : (double)NAN,
                      pmfmu_pm_status_text(s));
}
