/*
 * pmfmu_base.c -- the life cycle, logging and fixed-step checks every model
 * kind of a pmopt FMU shares (pmfmu_base.h).
 */
#include "pmfmu_base.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void pmfmu_base_init(pmfmu_base *b, const char *name, pmfmu_log_fn log, void *env, double ts_s)
{
    memset(b, 0, sizeof *b);
    b->log = log;
    b->env = env;
    (void)snprintf(b->name, sizeof b->name, "%s", name != NULL ? name : "");
    b->phase = PMFMU_INSTANTIATED;
    b->ts_s = ts_s;
}

int pmfmu_logf(const pmfmu_base *b, int level, const char *fmt, ...)
{
    if (b->log != NULL) {
        char msg[512];
        va_list ap;
        va_start(ap, fmt);
        (void)vsnprintf(msg, sizeof msg, fmt, ap);
        va_end(ap);
        b->log(b->env, level, msg);
    }
    return level;
}

static const char *pmfmu_phase_name(pmfmu_phase p)
{
    static const char *const names[] = {"instantiated", "initialization mode", "step mode",
                                        "terminated", "failed (after an error)"};
    return (unsigned)p < sizeof names / sizeof names[0] ? names[p] : "?";
}

int pmfmu_base_phase(const pmfmu_base *b, unsigned mask, const char *function)
{
    if ((mask & PMFMU_IN(b->phase)) != 0u) {
        return PMFMU_OK;
    }
    return pmfmu_logf(b, PMFMU_ERROR, "%s: not allowed when the instance is %s", function,
                      pmfmu_phase_name(b->phase));
}

double pmfmu_base_time_s(const pmfmu_base *b)
{
    return b->t0_s + (double)b->k * b->ts_s;
}

int pmfmu_base_step_check(const pmfmu_base *b, double t_s, double h_s)
{
    int st = pmfmu_base_phase(b, PMFMU_IN(PMFMU_STEP), "doStep");
    if (st != PMFMU_OK) {
        return st;
    }
    const double tol_s = 1e-6 * b->ts_s;
    if (!(fabs(h_s - b->ts_s) <= tol_s)) {
        return pmfmu_logf(b, PMFMU_ERROR,
                          "doStep: communication step %.17g s refused (expected the "
                          "controller's fixed sample period %.17g s)",
                          h_s, b->ts_s);
    }
    const double now_s = pmfmu_base_time_s(b);
    if (!(fabs(t_s - now_s) <= tol_s)) {
        return pmfmu_logf(b, PMFMU_ERROR,
                          "doStep: current communication point %.17g s refused (expected the "
                          "instance's time %.17g s)",
                          t_s, now_s);
    }
    return PMFMU_OK;
}

int pmfmu_base_fail(pmfmu_base *b)
{
    b->phase = PMFMU_FAILED;
    return PMFMU_ERROR;
}

/* The object: its own address first, then the state's bytes. */
typedef struct pmfmu_state_obj {
    void *self;
    unsigned char data[];
} pmfmu_state_obj;

void *pmfmu_state_obj_new(void)
{
    pmfmu_state_obj *o = calloc(1, sizeof *o + pmfmu_state_size());
    if (o != NULL) {
        o->self = o;
    }
    return o;
}

void *pmfmu_state_obj_data(void *obj)
{
    pmfmu_state_obj *o = obj;
    return o != NULL ? o->data : NULL;
}

void pmfmu_state_obj_free(void **ref)
{
    if (ref == NULL || *ref == NULL) {
        return;
    }
    /* '*ref' is the object (the standard's call) or, when 'ref' is the
     * object itself, its 'self' member: the object either way */
    pmfmu_state_obj *o = *ref;
    *ref = NULL;
    free(o);
}
