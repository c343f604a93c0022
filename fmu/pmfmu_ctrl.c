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
 * In the float build (PM_REAL_FLOAT) every output is a binary32 value
 * widened exactly.
 */
#include "pmfmu.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pm_core.h"
#include "pmfmu_base.h"
#include "pmfmu_model.h"
#include "pmfmu_pset.h"
#include "pmfmu_vars.h"

struct pmfmu {
    pmfmu_base b;
    pm_params p;          /* the working set: the generated one, then what was set */
    bool p_changed;       /* validated at the next step */
    pm_state st;
    pm_inputs in;
    pm_outputs out;
    pm_status last;       /* pm_step's status of the last step */
    char exact[3][48];    /* the requests as "%a" */
};

static void pmfmu_start_values(pmfmu *m)
{
    m->p = PMFMU_PARAMS;
    m->p_changed = false;
    m->in.i_board_A = (pm_real)0;
    m->in.soc_bat = (pm_real)PMFMU_SOC_BAT_START;
    m->in.soc_sc = (pm_real)PMFMU_SOC_SC_START;
    memset(&m->st, 0, sizeof m->st);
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

int pmfmu_exit_init(pmfmu *m)
{
    int st = pmfmu_base_phase(&m->b, PMFMU_IN(PMFMU_INIT), "exitInitializationMode");
    if (st != PMFMU_OK) {
        return st;
    }
    if ((st = pmfmu_pset_validate(&m->b, &m->p, &m->p_changed, "exitInitializationMode")) !=
        PMFMU_OK) {
        return pmfmu_base_fail(&m->b);
    }
    (void)pm_init(&m->st, &m->p, NULL);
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
    if (m->p_changed &&
        pmfmu_pset_validate(&m->b, &m->p, &m->p_changed, "doStep") != PMFMU_OK) {
        return pmfmu_base_fail(&m->b);
    }
    m->last = pm_step(&m->st, &m->p, &m->in, &m->out);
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
    size_t i = pmfmu_pset_index(vr);
    if (i < (size_t)PM_N_FIELDS) {
        *v = (double)*pmfmu_pset_field(&m->p, i);
        return PMFMU_OK;
    }
    switch (vr) {
    case PMFMU_VR_TIME: *v = pmfmu_base_time_s(&m->b); break;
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
    size_t i = pmfmu_pset_index(vr);
    if (i < (size_t)PM_N_FIELDS) {
        return pmfmu_pset_set(&m->b, &m->p, &m->p_changed, i, v);
    }
    switch (vr) {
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
    return st;
}

int pmfmu_unsupported(pmfmu *m, const char *function)
{
    return pmfmu_base_unsupported(&m->b, function);
}
