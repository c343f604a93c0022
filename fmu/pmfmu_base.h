/*
 * pmfmu_base.h -- what every model kind inside a pmopt FMU shares
 * (pmfmu.h): the instance's name and logger, its phase in the FMI life
 * cycle, and its time kept as start + k * ts_s (a product, so that a long
 * run does not drift), with the checks of a fixed-step co-simulation slave.
 * Internal to the FMU's sources.
 */
#ifndef PMFMU_BASE_H
#define PMFMU_BASE_H

#include <stdbool.h>
#include <stdint.h>

#include "pmfmu.h"

typedef enum pmfmu_phase {
    PMFMU_INSTANTIATED = 0,
    PMFMU_INIT,
    PMFMU_STEP,
    PMFMU_TERMINATED,
    PMFMU_FAILED
} pmfmu_phase;

typedef struct pmfmu_base {
    pmfmu_log_fn log;
    void *env;
    char name[64];
    pmfmu_phase phase;
    double ts_s;      /* the fixed communication step: the controller's sample period */
    double t0_s;      /* start time */
    uint64_t k;       /* steps taken */
} pmfmu_base;

void pmfmu_base_init(pmfmu_base *b, const char *name, pmfmu_log_fn log, void *env,
                     double ts_s);

/* Formats one line and gives it to the logger; returns 'level'. */
#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
int pmfmu_logf(const pmfmu_base *b, int level, const char *fmt, ...);

/* PMFMU_OK when the instance is in one of the phases of 'mask' (bits 1 <<
 * phase), else logs "FUNCTION: not allowed ..." and returns PMFMU_ERROR. */
int pmfmu_base_phase(const pmfmu_base *b, unsigned mask, const char *function);
#define PMFMU_IN(p) (1u << (unsigned)(p))

/* The instance's time, t0_s + k * ts_s. */
double pmfmu_base_time_s(const pmfmu_base *b);

/* The checks of a step from t_s of h_s: the phase, h_s equal to ts_s and
 * t_s to the instance's time (both within 1e-6 ts_s, the rounding of a
 * master's sums of steps).  Logs and returns PMFMU_ERROR otherwise. */
int pmfmu_base_step_check(const pmfmu_base *b, double t_s, double h_s);

/* The start of pmfmu_new for every kind: 'b' initialised, and PMFMU_OK
 * when 'token' is this binary's (pmfmu_token()), else logged and
 * PMFMU_ERROR. */
int pmfmu_base_new(pmfmu_base *b, const char *instance_name, const char *token, pmfmu_log_fn log,
                   void *env, double ts_s);

/* Back to the instantiated phase, the name and logger kept. */
void pmfmu_base_reset(pmfmu_base *b);

/* The phase changes of enterInitializationMode (at t_start_s) and
 * terminate. */
int pmfmu_base_enter_init(pmfmu_base *b, double t_start_s);
int pmfmu_base_terminate(pmfmu_base *b);

/* "FUNCTION: no variable of this type has value reference VR", PMFMU_ERROR. */
int pmfmu_base_unknown(const pmfmu_base *b, const char *function, unsigned vr);

/* "FUNCTION: not provided by this FMU", PMFMU_ERROR. */
int pmfmu_base_unsupported(const pmfmu_base *b, const char *function);

/* The FMU state of an instance whose first member is its pmfmu_base: a
 * tag naming this binary's token, then the instance's 'size' bytes.
 * pmfmu_base_state_size is the size of that; _save writes it into 'buf'
 * ('n' bytes), _load copies it back, the loading instance's name and
 * logger kept (the caller fixes up what points into the instance). */
size_t pmfmu_base_state_size(size_t size);
int pmfmu_base_state_save(const pmfmu_base *b, const void *inst, size_t size, void *buf,
                          size_t n);
int pmfmu_base_state_load(pmfmu_base *b, void *inst, size_t size, const void *buf, size_t n);

/* The failed phase after an error in a step (the FMI standards' Error:
 * only reset or free may follow); returns PMFMU_ERROR. */
int pmfmu_base_fail(pmfmu_base *b);

/* The FMU state object of the FMI adapters: a header holding its own
 * address, then pmfmu_state_size() bytes (pmfmu.h).  The header makes
 * pmfmu_state_obj_free safe also for an importer that passes the state
 * itself where the standard asks for its address (the FMI reference
 * simulator fmusim of June 2025 does when it writes or reads a state
 * file): both arguments then lead to the same object. */
void pmfmu_state_obj_free(void **ref);

/* The FMI state functions on such objects: '*obj' (NULL: a new one) gets
 * the instance's state; the instance takes 'obj''s; the object's bytes
 * into 'bytes' ('n' == pmfmu_state_size()); a new or reused '*obj' from
 * them.  PMFMU_ERROR for a bad argument or when out of memory. */
int pmfmu_state_obj_get(pmfmu *m, void **obj);
int pmfmu_state_obj_set(pmfmu *m, void *obj);
int pmfmu_state_obj_serialize(const void *obj, void *bytes, size_t n);
int pmfmu_state_obj_deserialize(const void *bytes, size_t n, void **obj);

#endif /* PMFMU_BASE_H */
