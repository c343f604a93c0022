/*
 * pmfmu.h -- the model inside a pmopt FMU, behind the FMI 2.0 and 3.0
 * co-simulation interfaces (pmfmu_fmi2.c, pmfmu_fmi3.c: the standard's
 * functions, each a thin adapter onto these).  One kind of model is
 * compiled into each FMU: pmfmu_ctrl.c (the controller of controller/pm.h
 * with the generated parameter header) or pmfmu_loop.c (the closed loop:
 * vehicle, controller and fast plant).  Variables and value references:
 * pmfmu_vars.h.
 *
 * Life cycle (FMI 2.0 section 4.2.4, FMI 3.0 section 4.2): instantiated ->
 * initialization mode -> step mode -> terminated; an error leaves the
 * instance failed until reset.  Inputs may be set in initialization and
 * step mode, tunable parameters too (a change is validated at the next
 * step), fixed parameters only before initialization ends.
 *
 * Every function returns a PMFMU_* status numbered as fmi2Status and
 * fmi3Status both are (0 OK, 1 Warning, 3 Error, 4 Fatal), and reports
 * each warning or error through the instance's logger first.
 *
 * C99 host code (it allocates with calloc and formats with snprintf); no
 * globals: every instance is independent, and distinct instances may be
 * used from distinct threads.
 */
#ifndef PMFMU_H
#define PMFMU_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define PMFMU_OK 0
#define PMFMU_WARNING 1
#define PMFMU_ERROR 3
#define PMFMU_FATAL 4

/* 'level' is a PMFMU_* status; 'msg' is one line without a newline. */
typedef void (*pmfmu_log_fn)(void *env, int level, const char *msg);

typedef struct pmfmu pmfmu;

/* The model identifier and instantiation token this binary was built with
 * (the generated pmfmu_model.h); both must match the model description. */
const char *pmfmu_model_identifier(void);
const char *pmfmu_token(void);

/* A new instance, or NULL when out of memory or 'token' is not this
 * binary's (logged).  'log' may be NULL (nothing is reported). */
pmfmu *pmfmu_new(const char *instance_name, const char *token, pmfmu_log_fn log, void *env);
void pmfmu_free(pmfmu *m);

/* Back to the state right after pmfmu_new (every value its start value). */
int pmfmu_reset(pmfmu *m);
int pmfmu_enter_init(pmfmu *m, double t_start_s);
int pmfmu_exit_init(pmfmu *m);
int pmfmu_terminate(pmfmu *m);

/* One communication step from t_s of h_s seconds: refused (PMFMU_ERROR)
 * unless h_s is the model's fixed step and t_s the instance's time. */
int pmfmu_do_step(pmfmu *m, double t_s, double h_s);
/* The instance's time [s]. */
double pmfmu_time_s(const pmfmu *m);

int pmfmu_get_real(pmfmu *m, unsigned vr, double *v);
int pmfmu_set_real(pmfmu *m, unsigned vr, double v);
int pmfmu_get_int(pmfmu *m, unsigned vr, int32_t *v);
int pmfmu_set_int(pmfmu *m, unsigned vr, int32_t v);
int pmfmu_get_bool(pmfmu *m, unsigned vr, bool *v);
int pmfmu_set_bool(pmfmu *m, unsigned vr, bool v);
/* The string stays valid until the next call on the instance. */
int pmfmu_get_string(pmfmu *m, unsigned vr, const char **v);
int pmfmu_set_string(pmfmu *m, unsigned vr, const char *v);

/* FMU state (FMI 2.0 section 2.1.8, FMI 3.0 section 3.2.4): a copy of
 * everything the instance computes with -- the controller's state, the
 * working parameters, inputs, outputs, phase and time -- as 'size' bytes
 * of plain data, tagged with the instantiation token so that a state is
 * only ever loaded into the FMU that saved it.  The bytes are this
 * binary's own (not portable to another build). */
size_t pmfmu_state_size(void);
int pmfmu_state_save(pmfmu *m, void *buf, size_t size);
int pmfmu_state_load(pmfmu *m, const void *buf, size_t size);

/* Reports 'msg' as an error of the instance (for functions of the FMI
 * interface that the model does not provide) and returns PMFMU_ERROR. */
int pmfmu_unsupported(pmfmu *m, const char *function);

#endif /* PMFMU_H */
