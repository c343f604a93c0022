/*
 * pmfmu_loop.c -- the closed-loop FMU's model (pmfmu.h): the backward
 * vehicle of plant/vehicle.h (paper section 3, eq 3-4), the controller of
 * controller/ with the generated parameter set (section 6.1), and the fast
 * plant of plant/plant_fast.h (sections 3.1-3.4, quasi-static converters,
 * exact RC steps), stepped as 'pmopt simulate --fidelity fast' steps them
 * (campaign/sim.c): the same functions in the same order.
 *
 * One step from t of ts_s: the speed v(t) and grade set before it, with
 * the speed of the previous step v(t - ts_s), give the interval's load as
 * the vehicle model computes a cycle's (the mean acceleration (v(t) -
 * v(t - ts_s)) / ts_s at the midpoint speed); the controller turns it and
 * the storages' SoCs into three requests; the plant advances ts_s under
 * them.  A co-simulation slave sees its inputs at the start of a step only,
 * so the load of the interval that ends at t is served in the step that
 * starts at t: one step (10 ms) later than 'simulate', which has the whole
 * cycle ahead of it.  The first step has no previous speed (acceleration 0).
 *
 * Outputs are running totals since the start (fuel, hydrogen, J_FC, the
 * stored-energy change as sim.c's sim_finish computes it) and the step's
 * states and currents.  The plant's and vehicle's parameters are the
 * configuration's, validated by pmopt and carried in pmfmu_plant.h as the
 * bytes of the structs (x86-64 layout: the FMU is built for that platform
 * only); they are validated again when an instance is made.
 */
#include "pmfmu.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plant_fast.h"
#include "plant_params.h"
#include "pm_core.h"
#include "pmfmu_base.h"
#include "pmfmu_model.h"
#include "pmfmu_plant.h"
#include "pmfmu_pset.h"
#include "pmfmu_vars.h"
#include "units.h"
#include "vehicle.h"

struct pmfmu {
    pmfmu_base b;
    pm_params p;           /* the controller's working set */
    bool p_changed;
    double soc_bat0, soc_sc0; /* initial SoCs (fixed parameters) */
    plant_params plant;
    veh_params veh;
    plant_fast pf;         /* its 'params' points at 'plant' */
    pm_state st;
    double v_mps, grade_frac;  /* the inputs */
    double v_prev_mps;         /* the speed of the last step */
    double e_store0_J;         /* the storages' energy at the start */
    double soc_bat, soc_sc;    /* at the end of the last step */
    plant_fast_out fo;         /* the plant's last step */
    double i_board_A;
    pm_outputs out;
    int status;
    char exact[3][48];
};

static void pmfmu_start_values(pmfmu *m)
{
    m->p = PMFMU_PARAMS;
    m->p_changed = false;
    m->soc_bat0 = PMFMU_SOC_BAT_START;
    m->soc_sc0 = PMFMU_SOC_SC_START;
    m->v_mps = 0.0;
    m->grade_frac = m->veh.grade_frac;
    m->v_prev_mps = 0.0;
    m->soc_bat = m->soc_bat0;
    m->soc_sc = m->soc_sc0;
    memset(&m->pf, 0, sizeof m->pf);
    memset(&m->st, 0, sizeof m->st);
    memset(&m->fo, 0, sizeof m->fo);
    memset(&m->out, 0, sizeof m->out);
    m->e_store0_J = 0.0;
    m->i_board_A = 0.0;
    m->status = 0;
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
    memcpy(&m->plant, pmfmu_plant_image, sizeof m->plant);
    memcpy(&m->veh, pmfmu_veh_image, sizeof m->veh);
    pmo_err err;
    if (plant_params_validate(&m->plant, &err) != PMO_OK ||
        veh_params_validate(&m->veh, &err) != PMO_OK) {
        (void)pmfmu_logf(&probe, PMFMU_ERROR, "instantiate: the plant's parameters: %s (expected "
                                              "the image pmopt wrote for this platform)",
                         err.msg);
        free(m);
        return NULL;
    }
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
    if (pmfmu_pset_validate(&m->b, &m->p, &m->p_changed, "exitInitializationMode") != PMFMU_OK) {
        return pmfmu_base_fail(&m->b);
    }
    pmo_err err;
    if (plant_fast_reset(&m->pf, &m->plant, m->soc_bat0, m->soc_sc0, m->b.ts_s, &err) !=
        PMO_OK) {
        (void)pmfmu_logf(&m->b, PMFMU_ERROR, "exitInitializationMode: %s", err.msg);
        return pmfmu_base_fail(&m->b);
    }
    (void)pm_init(&m->st, &m->p, NULL);
    m->soc_bat = m->soc_bat0;
    m->soc_sc = m->soc_sc0;
    m->e_store0_J = plant_stored_energy_J(&m->plant, &m->pf.bat, &m->pf.sc);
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

/* The load of the interval that ends now (see the file's comment). */
static double pmfmu_load_A(pmfmu *m)
{
    const double dt_s = m->b.ts_s;
    const double v0 = m->b.k == 0u ? m->v_mps : m->v_prev_mps;
    const double v1 = m->v_mps;
    veh_params veh = m->veh;
    veh.grade_frac = m->grade_frac;
    double pw_W = veh_wheel_power_W(&veh, 0.5 * (v0 + v1), (v1 - v0) / dt_s);
    return veh_board_current_A(&veh, veh_bus_power_W(&veh, pw_W));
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
    if (!isfinite(m->v_mps) || m->v_mps < 0.0 || !isfinite(m->grade_frac) ||
        fabs(m->grade_frac) > 1.0) {
        m->status = PMO_ERR_RANGE;
        return pmfmu_logf(&m->b, PMFMU_ERROR,
                          "doStep at t = %.17g s: v_mps = %g, grade_frac = %g (expected a "
                          "finite speed >= 0 and a grade within +-1)",
                          t_s, m->v_mps, m->grade_frac);
    }
    m->i_board_A = pmfmu_load_A(m);
    pm_inputs in = {m->i_board_A, m->soc_bat, m->soc_sc};
    pm_outputs out;
    if (pm_step(&m->st, &m->p, &in, &out) != PM_OK) {
        m->status = PMO_ERR_NONFINITE;
        (void)pmfmu_logf(&m->b, PMFMU_ERROR, "doStep at t = %.17g s: the controller's inputs "
                                             "are not finite (i_board_A = %g)",
                         t_s, m->i_board_A);
        return pmfmu_base_fail(&m->b);
    }
    plant_request req = {out.i_fc_A, out.i_bat_A, out.i_sc_A};
    pmo_err err;
    plant_fast_out fo;
    pmo_status ps = plant_fast_step(&m->pf, &req, m->b.ts_s, &fo, &err);
    if (ps == PMO_OK && !(fo.soc_bat >= 0.0 && fo.soc_bat <= 1.0 && fo.soc_sc >= 0.0 &&
                          fo.soc_sc <= 1.0)) {
        ps = pmo_fail(&err, PMO_ERR_RANGE, "soc_bat = %.6g, soc_sc = %.6g left [0, 1] (expected "
                                           "storages that hold the load)",
                      fo.soc_bat, fo.soc_sc);
    }
    if (ps != PMO_OK) {
        m->status = (int)ps;
        (void)pmfmu_logf(&m->b, PMFMU_ERROR, "doStep at t = %.17g s: plant: %s", t_s, err.msg);
        return pmfmu_base_fail(&m->b);
    }
    m->out = out;
    m->fo = fo;
    m->soc_bat = fo.soc_bat;
    m->soc_sc = fo.soc_sc;
    m->v_prev_mps = m->v_mps;
    m->status = 0;
    m->b.k += 1u;
    return PMFMU_OK;
}

/* The stored-energy change since the start [J] (campaign/sim.c, sim_finish). */
static double pmfmu_de_store_J(const pmfmu *m)
{
    if (m->b.phase != PMFMU_STEP && m->b.phase != PMFMU_TERMINATED) {
        return 0.0;
    }
    return bat_stored_energy_J(&m->plant.bat, m->pf.bat.soc) + sc_energy_J(&m->plant.sc, &m->pf.sc) -
           m->e_store0_J;
}

static int pmfmu_unknown(const pmfmu *m, const char *function, unsigned vr)
{
    return pmfmu_base_unknown(&m->b, function, vr);
}

static double pmfmu_fuel_kJ(const pmfmu *m)
{
    return m->pf.m_h2_kg * PMO_H2_LHV_JPKG / PMO_J_PER_KJ;
}

int pmfmu_get_real(pmfmu *m, unsigned vr, double *v)
{
    size_t i = pmfmu_pset_locate(vr, 1u, NULL);
    if (i < (size_t)PM_N_FIELDS) {
        *v = (double)*pmfmu_pset_field(&m->p, i);
        return PMFMU_OK;
    }
    switch (vr) {
    case PMFMU_VR_TIME: *v = pmfmu_base_time_s(&m->b); break;
    case PMFMU_VR_L_V: *v = m->v_mps; break;
    case PMFMU_VR_L_GRADE: *v = m->grade_frac; break;
    case PMFMU_VR_L_SOC_BAT: *v = m->soc_bat; break;
    case PMFMU_VR_L_SOC_SC: *v = m->soc_sc; break;
    case PMFMU_VR_L_FUEL: *v = pmfmu_fuel_kJ(m); break;
    case PMFMU_VR_L_H2: *v = m->pf.m_h2_kg * 1e3; break;
    case PMFMU_VR_L_JFC: *v = m->pf.e_fc_J / PMO_J_PER_KJ; break;
    case PMFMU_VR_L_DE: *v = pmfmu_de_store_J(m) / PMO_J_PER_KJ; break;
    case PMFMU_VR_L_IFC_SRC: *v = m->fo.i_fc_src_A; break;
    case PMFMU_VR_L_IBAT_SRC: *v = m->fo.i_bat_src_A; break;
    case PMFMU_VR_L_ISC_SRC: *v = m->fo.i_sc_src_A; break;
    case PMFMU_VR_L_IBOARD: *v = m->i_board_A; break;
    case PMFMU_VR_L_SOC_BAT0: *v = m->soc_bat0; break;
    case PMFMU_VR_L_SOC_SC0: *v = m->soc_sc0; break;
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
    size_t i = pmfmu_pset_locate(vr, 1u, NULL);
    if (i < (size_t)PM_N_FIELDS) {
        return pmfmu_pset_set(&m->b, &m->p, &m->p_changed, i, v);
    }
    switch (vr) {
    case PMFMU_VR_L_V: m->v_mps = v; break;
    case PMFMU_VR_L_GRADE: m->grade_frac = v; break;
    case PMFMU_VR_L_SOC_BAT0:
    case PMFMU_VR_L_SOC_SC0:
        if (m->b.phase == PMFMU_STEP) {
            return pmfmu_logf(&m->b, PMFMU_ERROR, "setReal: the initial SoCs are fixed "
                                                  "parameters (expected them set before "
                                                  "initialization ends)");
        }
        if (!(v >= 0.0 && v <= 1.0)) {
            return pmfmu_logf(&m->b, PMFMU_ERROR, "setReal: initial SoC %g (expected 0..1)", v);
        }
        *(vr == PMFMU_VR_L_SOC_BAT0 ? &m->soc_bat0 : &m->soc_sc0) = v;
        m->soc_bat = m->soc_bat0;
        m->soc_sc = m->soc_sc0;
        break;
    default: return pmfmu_unknown(m, "setReal (an input or a parameter)", vr);
    }
    return PMFMU_OK;
}

int pmfmu_get_int(pmfmu *m, unsigned vr, int32_t *v)
{
    switch (vr) {
    case PMFMU_VR_L_MODE: *v = (int32_t)m->out.mode; break;
    case PMFMU_VR_L_STATUS: *v = (int32_t)m->status; break;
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
    (void)v;
    return pmfmu_unknown(m, "getBoolean", vr);
}

int pmfmu_set_bool(pmfmu *m, unsigned vr, bool v)
{
    (void)v;
    return pmfmu_unknown(m, "setBoolean", vr);
}

int pmfmu_get_string(pmfmu *m, unsigned vr, const char **v)
{
    double x;
    size_t slot;
    switch (vr) {
    case PMFMU_VR_L_X_FUEL: x = pmfmu_fuel_kJ(m); slot = 0; break;
    case PMFMU_VR_L_X_SOC_BAT: x = m->soc_bat; slot = 1; break;
    case PMFMU_VR_L_X_SOC_SC: x = m->soc_sc; slot = 2; break;
    default: return pmfmu_unknown(m, "getString", vr);
    }
    (void)snprintf(m->exact[slot], sizeof m->exact[slot], "%a", x);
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
        m->pf.params = &m->plant; /* a pointer into the instance */
    }
    return st;
}

int pmfmu_unsupported(pmfmu *m, const char *function)
{
    return pmfmu_base_unsupported(&m->b, function);
}
