/*
 * pmfmu_ctrl.c -- the controller FMU's model (pmfmu.h): the firmware core
 * of controller/ (pm_core.h: pm_init, pm_step; Moulik & Soeffker 2016,
 * section 6.1, figs 16-19) with the parameter set of the generated header
 * that pmfmu_model.h includes, behind value references (pmfmu_vars.h).
 *
 * Semantics of a step.  doStep(t, ts_s) samples the inputs set before it
 * (i_board_A, soc_bat, soc_sc: the values at t) and runs one pm_step; the
 * outputs after it are that sample's requests, which the converters hold
 * over [t, t + ts_s).  Before the first step they are pm_init's state: 0 A,
 * mode 0.  The communication step is fixed at the set's ts_s (PMFMU_STEP_S,
 * binary64 in both builds): pm_step's rate limits are per sample, so
 * another step would change the controller.
 *
 * Parameters: the set's fields, tunable, fixed or constant (pmfmu_pset.h).
 *
 * The multi-set FMU (PMFMU_MULTI, from a multi-set file): the N sets of
 * controller/pm_multi.h and the drive-pattern recognizer, which reads the
 * speed input v_mps every step and chooses the set (output active_set,
 * 1..N); pm_multi_step in place of pm_step.  Set K's fields are at
 * PMFMU_VR_SET(K - 1) + i, named "setK.<field>"; all sets are validated
 * together (pm_multi_validate: the same fixed settings) when a step starts
 * after a change.
 * In the float build (PM_REAL_FLOAT) every output is a binary32 value
 * widened exactly.
 */
#include "pmfmu.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pm_core.h"
#if defined(PMFMU_MULTI)
#include "pm_multi.h"
#endif
#include "pmfmu_base.h"
#include "pmfmu_model.h"
#include "pmfmu_pset.h"
#include "pmfmu_vars.h"

struct pmfmu {
    pmfmu_base b;
    pm_params p[PMFMU_N_SETS]; /* the working sets: the generated ones, then what was set */
    bool p_changed;       /* validated at the next step */
#if defined(PMFMU_MULTI)
    pm_multi_params mp;   /* its sets point at p[] */
    pm_multi_state ms;
    pm_real v_mps;        /* the recognizer's input */
#else
    pm_state st;
#endif
    pm_inputs in;
    pm_outputs out;
    pm_status last;       /* pm_step's status of the last step */
    char exact[3][48];    /* the requests as "%a" */
};

/* The multi-set parameters point at the instance's own sets. */
static void pmfmu_bind_sets(pmfmu *m)
{
#if defined(PMFMU_MULTI)
    for (size_t k = 0; k < (size_t)PMFMU_N_SETS; ++k) {
        m->mp.sets[k] = &m->p[k];
    }
#else
    (void)m;
#endif
}

static void pmfmu_start_values(pmfmu *m)
{
#if defined(PMFMU_MULTI)
    m->mp = PMFMU_MULTI_PARAMS;
    for (size_t k = 0; k < (size_t)PMFMU_N_SETS; ++k) {
        m->p[k] = *PMFMU_MULTI_PARAMS.sets[k];
    }
    memset(&m->ms, 0, sizeof m->ms);
    m->v_mps = (pm_real)0;
#else
    m->p[0] = PMFMU_PARAMS;
    memset(&m->st, 0, sizeof m->st);
#endif
    pmfmu_bind_sets(m);
    m->p_changed = false;
    m->in.i_board_A = (pm_real)0;
    m->in.soc_bat = (pm_real)PMFMU_SOC_BAT_START;
    m->in.soc_sc = (pm_real)PMFMU_SOC_SC_START;
    memset(&m->out, 0, sizeof m->out);
    m->out.mode = PM_MODE_NONE;
    m->last = PM_OK;
}

pmfmu *pmfmu_new(const char *instance_name, const char *token, pmfmu_log_fn log, void *env)
{
    pmfmu_base probe;
    if (pmfmu_base_new(&probe, instance_name, token, log, env, PMFMU_STEP_S) != PMFMU_OK) {
        return NULL;
    }
    pmfmu *m = calloc(1, sizeof *m);
    if (m == NULL) {
        (void)pmfmu_logf(&probe, PMFMU_FATAL, "instantiate: out of memory");
        return NULL;
    }
    m->b = probe;
    pmfmu_start_values(m);
    return m;
}

void pmfmu_free(pmfmu *m)
{
    free(m);
}

int pmfmu_reset(pmfmu *m)
{
    pmfmu_base_reset(&m->b);
    pmfmu_start_values(m);
    return PMFMU_OK;
}

int pmfmu_enter_init(pmfmu *m, double t_start_s)
{
    return pmfmu_base_enter_init(&m->b, t_start_s);
}

/* Every set validated (and, for several, pm_multi_validate); clears
 * p_changed. */
static int pmfmu_validate_sets(pmfmu *m, const char *function)
{
    for (size_t k = 0; k < (size_t)PMFMU_N_SETS; ++k) {
        char what[96];
        if (PMFMU_N_SETS > 1) {
            (void)snprintf(what, sizeof what, "%s (set %zu)", function, k + 1u);
        } else {
            (void)snprintf(what, sizeof what, "%s", function);
        }
        bool changed = true;
        if (pmfmu_pset_validate(&m->b, &m->p[k], &changed, what) != PMFMU_OK) {
            return PMFMU_ERROR;
        }
    }
#if defined(PMFMU_MULTI)
    uint32_t bad_set = 0;
    size_t bad_field = 0;
    pm_status s = pm_multi_validate(&m->mp, &bad_set, &bad_field);
    if (s != PM_OK) {
        return pmfmu_logf(&m->b, PMFMU_ERROR,
                          "%s: set %u, field %s: %s (expected sets with the same fixed settings "
                          "ts_s, i_deadband_A, i_hyst_A, soc_hyst)",
                          function, (unsigned)bad_set + 1u, pmfmu_pset_name(bad_field),
                          pmfmu_pm_status_text(s));
    }
#endif
    m->p_changed = false;
    return PMFMU_OK;
}

int pmfmu_exit_init(pmfmu *m)
{
    int st = pmfmu_base_phase(&m->b, PMFMU_IN(PMFMU_INIT), "exitInitializationMode");
    if (st != PMFMU_OK) {
        return st;
    }
    if (pmfmu_validate_sets(m, "exitInitializationMode") != PMFMU_OK) {
        return pmfmu_base_fail(&m->b);
    }
#if defined(PMFMU_MULTI)
    (void)pm_multi_init(&m->ms, &m->mp, NULL, NULL);
#else
    (void)pm_init(&m->st, &m->p[0], NULL);
#endif
    m->b.phase = PMFMU_STEP;
    return PMFMU_OK;
}

int pmfmu_terminate(pmfmu *m)
{
    return pmfmu_base_terminate(&m->b);
}

double pmfmu_time_s(const pmfmu *m)
{
    return pmfmu_base_time_s(&m->b);
}

int pmfmu_do_step(pmfmu *m, double t_s, double h_s)
{
    int st = pmfmu_base_step_check(&m->b, t_s, h_s);
    if (st != PMFMU_OK) {
        return st;
    }
    if (m->p_changed && pmfmu_validate_sets(m, "doStep") != PMFMU_OK) {
        return pmfmu_base_fail(&m->b);
    }
#if defined(PMFMU_MULTI)
    m->last = pm_multi_step(&m->ms, &m->mp, &m->in, m->v_mps, &m->out);
#else
    m->last = pm_step(&m->st, &m->p[0], &m->in, &m->out);
#endif
    m->b.k += 1u;
    if (m->last != PM_OK) {
        return pmfmu_logf(&m->b, PMFMU_WARNING,
                          "doStep at t = %.17g s: %s in the inputs (i_board_A = %g, soc_bat = %g, "
                          "soc_sc = %g): the requests are NaN, the controller's state is kept",
                          t_s, pmfmu_pm_status_text(m->last), (double)m->in.i_board_A,
                          (double)m->in.soc_bat, (double)m->in.soc_sc);
    }
    return PMFMU_OK;
}

static int pmfmu_unknown(const pmfmu *m, const char *function, unsigned vr)
{
    return pmfmu_base_unknown(&m->b, function, vr);
}

int pmfmu_get_real(pmfmu *m, unsigned vr, double *v)
{
    size_t set = 0;
    size_t i = pmfmu_pset_locate(vr, (size_t)PMFMU_N_SETS, &set);
    if (i < (size_t)PM_N_FIELDS) {
        *v = (double)*pmfmu_pset_field(&m->p[set], i);
        return PMFMU_OK;
    }
    switch (vr) {
    case PMFMU_VR_TIME: *v = pmfmu_base_time_s(&m->b); break;
#if defined(PMFMU_MULTI)
    case PMFMU_VR_V: *v = (double)m->v_mps; break;
#endif
    case PMFMU_VR_I_BOARD: *v = (double)m->in.i_board_A; break;
    case PMFMU_VR_SOC_BAT: *v = (double)m->in.soc_bat; break;
    case PMFMU_VR_SOC_SC: *v = (double)m->in.soc_sc; break;
    case PMFMU_VR_I_FC: *v = (double)m->out.i_fc_A; break;
    case PMFMU_VR_I_BAT: *v = (double)m->out.i_bat_A; break;
    case PMFMU_VR_I_SC: *v = (double)m->out.i_sc_A; break;
    default: return pmfmu_unknown(m, "getReal", vr);
    }
    return PMFMU_OK;
}

int pmfmu_set_real(pmfmu *m, unsigned vr, double v)
{
    int st = pmfmu_base_phase(&m->b, PMFMU_IN(PMFMU_INSTANTIATED) | PMFMU_IN(PMFMU_INIT) |
                                         PMFMU_IN(PMFMU_STEP),
                              "setReal");
    if (st != PMFMU_OK) {
        return st;
    }
    size_t set = 0;
    size_t i = pmfmu_pset_locate(vr, (size_t)PMFMU_N_SETS, &set);
    if (i < (size_t)PM_N_FIELDS) {
        return pmfmu_pset_set(&m->b, &m->p[set], &m->p_changed, i, v);
    }
    switch (vr) {
#if defined(PMFMU_MULTI)
    case PMFMU_VR_V: m->v_mps = (pm_real)v; break;
#endif
    case PMFMU_VR_I_BOARD: m->in.i_board_A = (pm_real)v; break;
    case PMFMU_VR_SOC_BAT: m->in.soc_bat = (pm_real)v; break;
    case PMFMU_VR_SOC_SC: m->in.soc_sc = (pm_real)v; break;
    default: return pmfmu_unknown(m, "setReal (an input or a parameter)", vr);
    }
    return PMFMU_OK;
}

int pmfmu_get_int(pmfmu *m, unsigned vr, int32_t *v)
{
    switch (vr) {
    case PMFMU_VR_MODE: *v = (int32_t)m->out.mode; break;
    case PMFMU_VR_STATUS: *v = (int32_t)m->last; break;
#if defined(PMFMU_MULTI)
    case PMFMU_VR_ACTIVE_SET: *v = (int32_t)m->ms.rec.active + 1; break;
#endif
    default: return pmfmu_unknown(m, "getInteger", vr);
    }
    return PMFMU_OK;
}

int pmfmu_set_int(pmfmu *m, unsigned vr, int32_t v)
{
    (void)v;
    return pmfmu_unknown(m, "setInteger (the integers are outputs)", vr);
}

int pmfmu_get_bool(pmfmu *m, unsigned vr, bool *v)
{
    if (vr != PMFMU_VR_BAT_SAT) {
        return pmfmu_unknown(m, "getBoolean", vr);
    }
    *v = m->out.bat_saturated;
    return PMFMU_OK;
}

int pmfmu_set_bool(pmfmu *m, unsigned vr, bool v)
{
    (void)v;
    return pmfmu_unknown(m, "setBoolean (the boolean is an output)", vr);
}

int pmfmu_get_string(pmfmu *m, unsigned vr, const char **v)
{
    pm_real x;
    size_t slot;
    switch (vr) {
    case PMFMU_VR_X_I_FC: x = m->out.i_fc_A; slot = 0; break;
    case PMFMU_VR_X_I_BAT: x = m->out.i_bat_A; slot = 1; break;
    case PMFMU_VR_X_I_SC: x = m->out.i_sc_A; slot = 2; break;
    default: return pmfmu_unknown(m, "getString", vr);
    }
    (void)snprintf(m->exact[slot], sizeof m->exact[slot], "%a", (double)x);
    *v = m->exact[slot];
    return PMFMU_OK;
}

int pmfmu_set_string(pmfmu *m, unsigned vr, const char *v)
{
    (void)v;
    return pmfmu_unknown(m, "setString (the strings are computed)", vr);
}

size_t pmfmu_state_size(void)
{
    return pmfmu_base_state_size(sizeof(struct pmfmu));
}

int pmfmu_state_save(pmfmu *m, void *buf, size_t size)
{
    return pmfmu_base_state_save(&m->b, m, sizeof *m, buf, size);
}

int pmfmu_state_load(pmfmu *m, const void *buf, size_t size)
{
    int st = pmfmu_base_state_load(&m->b, m, sizeof *m, buf, size);
    if (st == PMFMU_OK) {
        pmfmu_bind_sets(m); /* pointers into the instance */
    }
    return st;
}

int pmfmu_unsupported(pmfmu *m, const char *function)
{
    return pmfmu_base_unsupported(&m->b, function);
}
