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

#include "pmfmu_model.h"

const char *pmfmu_model_identifier(void)
{
    return PMFMU_MODEL_IDENTIFIER;
}

const char *pmfmu_token(void)
{
    return PMFMU_TOKEN;
}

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

static pmfmu_state_obj *pmfmu_state_obj_new(void)
{
    pmfmu_state_obj *o = calloc(1, sizeof *o + pmfmu_state_size());
    if (o != NULL) {
        o->self = o;
    }
    return o;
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

int pmfmu_state_obj_get(pmfmu *m, void **obj)
{
    if (m == NULL || obj == NULL) {
        return PMFMU_ERROR;
    }
    if (*obj == NULL && (*obj = pmfmu_state_obj_new()) == NULL) {
        return PMFMU_ERROR;
    }
    pmfmu_state_obj *o = *obj;
    return pmfmu_state_save(m, o->data, pmfmu_state_size());
}

int pmfmu_state_obj_set(pmfmu *m, void *obj)
{
    pmfmu_state_obj *o = obj;
    return m == NULL || o == NULL ? PMFMU_ERROR : pmfmu_state_load(m, o->data, pmfmu_state_size());
}

int pmfmu_state_obj_serialize(const void *obj, void *bytes, size_t n)
{
    const pmfmu_state_obj *o = obj;
    if (o == NULL || bytes == NULL || n != pmfmu_state_size()) {
        return PMFMU_ERROR;
    }
    memcpy(bytes, o->data, n);
    return PMFMU_OK;
}

int pmfmu_state_obj_deserialize(const void *bytes, size_t n, void **obj)
{
    if (bytes == NULL || obj == NULL || n != pmfmu_state_size()) {
        return PMFMU_ERROR;
    }
    if (*obj == NULL && (*obj = pmfmu_state_obj_new()) == NULL) {
        return PMFMU_ERROR;
    }
    pmfmu_state_obj *o = *obj;
    memcpy(o->data, bytes, n);
    return PMFMU_OK;
}

int pmfmu_base_new(pmfmu_base *b, const char *instance_name, const char *token, pmfmu_log_fn log,
                   void *env, double ts_s)
{
    pmfmu_base_init(b, instance_name, log, env, ts_s);
    if (token == NULL || strcmp(token, pmfmu_token()) != 0) {
        return pmfmu_logf(b, PMFMU_ERROR,
                          "instantiate: token '%s' is not this binary's (expected %s: the model "
                          "description of the same FMU)",
                          token != NULL ? token : "", pmfmu_token());
    }
    return PMFMU_OK;
}

void pmfmu_base_reset(pmfmu_base *b)
{
    pmfmu_base keep = *b;
    pmfmu_base_init(b, keep.name, keep.log, keep.env, keep.ts_s);
}

int pmfmu_base_enter_init(pmfmu_base *b, double t_start_s)
{
    int st = pmfmu_base_phase(b, PMFMU_IN(PMFMU_INSTANTIATED), "enterInitializationMode");
    if (st == PMFMU_OK) {
        b->t0_s = t_start_s;
        b->phase = PMFMU_INIT;
    }
    return st;
}

int pmfmu_base_terminate(pmfmu_base *b)
{
    int st = pmfmu_base_phase(b, PMFMU_IN(PMFMU_STEP), "terminate");
    if (st == PMFMU_OK) {
        b->phase = PMFMU_TERMINATED;
    }
    return st;
}

int pmfmu_base_unknown(const pmfmu_base *b, const char *function, unsigned vr)
{
    return pmfmu_logf(b, PMFMU_ERROR, "%s: no variable of this type has value reference %u",
                      function, vr);
}

int pmfmu_base_unsupported(const pmfmu_base *b, const char *function)
{
    return pmfmu_logf(b, PMFMU_ERROR,
                      "%s: not provided by this FMU (its model description "
                      "says so)",
                      function);
}

#define PMFMU_STATE_TAG_LEN 64u

static void pmfmu_state_tag(char *tag)
{
    memset(tag, 0, PMFMU_STATE_TAG_LEN);
    (void)snprintf(tag, PMFMU_STATE_TAG_LEN, "pmfmu-state-1 %s", pmfmu_token());
}

size_t pmfmu_base_state_size(size_t size)
{
    return PMFMU_STATE_TAG_LEN + size;
}

int pmfmu_base_state_save(const pmfmu_base *b, const void *inst, size_t size, void *buf, size_t n)
{
    if (buf == NULL || n != pmfmu_base_state_size(size)) {
        return pmfmu_logf(b, PMFMU_ERROR, "FMU state: %zu bytes (expected %zu)", n,
                          pmfmu_base_state_size(size));
    }
    unsigned char *out = buf;
    pmfmu_state_tag((char *)buf);
    memcpy(out + PMFMU_STATE_TAG_LEN, inst, size);
    return PMFMU_OK;
}

int pmfmu_base_state_load(pmfmu_base *b, void *inst, size_t size, const void *buf, size_t n)
{
    char tag[PMFMU_STATE_TAG_LEN];
    pmfmu_state_tag(tag);
    if (buf == NULL || n != pmfmu_base_state_size(size) ||
        memcmp(buf, tag, PMFMU_STATE_TAG_LEN) != 0) {
        return pmfmu_logf(b, PMFMU_ERROR,
                          "FMU state: not a state of this FMU (expected one "
                          "saved by an instance of token %s)",
                          pmfmu_token());
    }
    pmfmu_base keep = *b;
    memcpy(inst, (const unsigned char *)buf + PMFMU_STATE_TAG_LEN, size);
    b->log = keep.log;
    b->env = keep.env;
    memcpy(b->name, keep.name, sizeof b->name);
    return PMFMU_OK;
}
