/*
 * pmfmu_fmi2.c -- the FMI 2.0 co-simulation interface (Modelica
 * Association, "Functional Mock-up Interface for Model Exchange and
 * Co-Simulation", version 2.0, 2014; sections 2.1 and 4) of a pmopt FMU:
 * every function of the standard's common and co-simulation sets, each an
 * adapter onto the model of pmfmu.h.  The FMU state can be got, set and
 * serialized (pmfmu_state_*); functions for what the model description
 * declares absent (directional derivatives, input derivatives,
 * asynchronous steps) log and return fmi2Error.
 *
 * The types are declared here as the standard defines them for this
 * platform (fmi2TypesPlatform: int for Integer and Boolean, double for
 * Real, unsigned int for value references), so that the sources compile
 * without the standard's headers; PMFMU_WITH_FMI_HEADERS compiles them
 * against those headers instead (fmi2Functions.h on the include path),
 * which proves that every signature here is the standard's.
 *
 * A binary FMU exports the functions without a prefix; visibility is
 * limited to them where the compiler supports it (everything else is
 * compiled with -fvisibility=hidden).
 */
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pmfmu.h"
#include "pmfmu_base.h"

#if defined(PMFMU_WITH_FMI_HEADERS)
#include "fmi2Functions.h"
#else
typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;
#define fmi2True 1
#define fmi2False 0
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef enum {
    fmi2DoStepStatus,
    fmi2PendingStatus,
    fmi2LastSuccessfulTime,
    fmi2Terminated
} fmi2StatusKind;
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String,
                                   fmi2String, ...);
typedef void *(*fmi2CallbackAllocateMemory)(size_t, size_t);
typedef void (*fmi2CallbackFreeMemory)(void *);
typedef void (*fmi2StepFinished)(fmi2ComponentEnvironment, fmi2Status);
typedef struct {
    fmi2CallbackLogger logger;
    fmi2CallbackAllocateMemory allocateMemory;
    fmi2CallbackFreeMemory freeMemory;
    fmi2StepFinished stepFinished;
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;
#define fmi2TypesPlatform "default"
#define fmi2Version "2.0"
#endif

#if defined(__GNUC__)
#define PMFMU_EXPORT __attribute__((visibility("default")))
#else
#define PMFMU_EXPORT
#endif

/* The instance: the model and what the adapter needs of the importer. */
typedef struct pmfmu_fmi2 {
    pmfmu *m;
    fmi2CallbackLogger logger;
    fmi2ComponentEnvironment env;
    char name[64];
    bool logging_on;
    double start_s; /* from fmi2SetupExperiment */
} pmfmu_fmi2;

/* Every function of the standard is exported; the prototypes make the
 * definitions below checked against one declaration each. */
PMFMU_EXPORT const char *fmi2GetTypesPlatform(void);
PMFMU_EXPORT const char *fmi2GetVersion(void);
PMFMU_EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn,
                                            size_t nCategories, const fmi2String categories[]);
PMFMU_EXPORT fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType,
                                           fmi2String fmuGUID, fmi2String fmuResourceLocation,
                                           const fmi2CallbackFunctions *functions,
                                           fmi2Boolean visible, fmi2Boolean loggingOn);
PMFMU_EXPORT void fmi2FreeInstance(fmi2Component c);
PMFMU_EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined,
                                            fmi2Real tolerance, fmi2Real startTime,
                                            fmi2Boolean stopTimeDefined, fmi2Real stopTime);
PMFMU_EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c);
PMFMU_EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c);
PMFMU_EXPORT fmi2Status fmi2Terminate(fmi2Component c);
PMFMU_EXPORT fmi2Status fmi2Reset(fmi2Component c);
PMFMU_EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                    fmi2Real value[]);
PMFMU_EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[],
                                       size_t nvr, fmi2Integer value[]);
PMFMU_EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[],
                                       size_t nvr, fmi2Boolean value[]);
PMFMU_EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                      fmi2String value[]);
PMFMU_EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                    const fmi2Real value[]);
PMFMU_EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[],
                                       size_t nvr, const fmi2Integer value[]);
PMFMU_EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[],
                                       size_t nvr, const fmi2Boolean value[]);
PMFMU_EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                      const fmi2String value[]);
PMFMU_EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate);
PMFMU_EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate);
PMFMU_EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate);
PMFMU_EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate,
                                                   size_t *size);
PMFMU_EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate,
                                              fmi2Byte serializedState[], size_t size);
PMFMU_EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[],
                                                size_t size, fmi2FMUstate *FMUstate);
PMFMU_EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c,
                                                     const fmi2ValueReference vUnknown_ref[],
                                                     size_t nUnknown,
                                                     const fmi2ValueReference vKnown_ref[],
                                                     size_t nKnown, const fmi2Real dvKnown[],
                                                     fmi2Real dvUnknown[]);
PMFMU_EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c,
                                                    const fmi2ValueReference vr[], size_t nvr,
                                                    const fmi2Integer order[],
                                                    const fmi2Real value[]);
PMFMU_EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c,
                                                     const fmi2ValueReference vr[], size_t nvr,
                                                     const fmi2Integer order[], fmi2Real value[]);
PMFMU_EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                                   fmi2Real communicationStepSize,
                                   fmi2Boolean noSetFMUStatePriorToCurrentPoint);
PMFMU_EXPORT fmi2Status fmi2CancelStep(fmi2Component c);
PMFMU_EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s,
                                      fmi2Status *value);
PMFMU_EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s,
                                          fmi2Real *value);
PMFMU_EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s,
                                             fmi2Integer *value);
PMFMU_EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s,
                                             fmi2Boolean *value);
PMFMU_EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s,
                                            fmi2String *value);

/* The model's logger: warnings and errors always (the standard asks that
 * errors be reported), OK messages only with logging on. */
static void pmfmu_fmi2_log(void *env, int level, const char *msg)
{
    const pmfmu_fmi2 *f = env;
    if (f->logger == NULL || (level == PMFMU_OK && !f->logging_on)) {
        return;
    }
    f->logger(f->env, f->name, (fmi2Status)level,
              level >= PMFMU_ERROR ? "logStatusError" : "logAll", "%s", msg);
}

static fmi2Status pmfmu_fmi2_status(int st)
{
    return (fmi2Status)st;
}

const char *fmi2GetTypesPlatform(void)
{
    return fmi2TypesPlatform;
}

const char *fmi2GetVersion(void)
{
    return fmi2Version;
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    (void)nCategories;
    (void)categories;
    pmfmu_fmi2 *f = c;
    if (f == NULL) {
        return fmi2Error;
    }
    f->logging_on = loggingOn != fmi2False;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn)
{
    (void)fmuResourceLocation;
    (void)visible;
    fmi2CallbackLogger logger = functions != NULL ? functions->logger : NULL;
    fmi2ComponentEnvironment env = functions != NULL ? functions->componentEnvironment : NULL;
    const char *name = instanceName != NULL ? instanceName : "";
    if (fmuType != fmi2CoSimulation) {
        if (logger != NULL) {
            logger(env, name, fmi2Error, "logStatusError", "%s",
                   "instantiate: this FMU is for co-simulation only (expected fmi2CoSimulation)");
        }
        return NULL;
    }
    pmfmu_fmi2 *f = calloc(1, sizeof *f);
    if (f == NULL) {
        return NULL;
    }
    f->logger = logger;
    f->env = env;
    f->logging_on = loggingOn != fmi2False;
    (void)snprintf(f->name, sizeof f->name, "%s", name);
    f->m = pmfmu_new(name, fmuGUID, pmfmu_fmi2_log, f);
    if (f->m == NULL) {
        free(f);
        return NULL;
    }
    return f;
}

void fmi2FreeInstance(fmi2Component c)
{
    pmfmu_fmi2 *f = c;
    if (f != NULL) {
        pmfmu_free(f->m);
        free(f);
    }
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined,
                               fmi2Real stopTime)
{
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    pmfmu_fmi2 *f = c;
    if (f == NULL) {
        return fmi2Error;
    }
    /* the start time is taken when initialization begins (FMI 3 passes it there) */
    f->start_s = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    pmfmu_fmi2 *f = c;
    return f == NULL ? fmi2Error : pmfmu_fmi2_status(pmfmu_enter_init(f->m, f->start_s));
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    pmfmu_fmi2 *f = c;
    return f == NULL ? fmi2Error : pmfmu_fmi2_status(pmfmu_exit_init(f->m));
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    pmfmu_fmi2 *f = c;
    return f == NULL ? fmi2Error : pmfmu_fmi2_status(pmfmu_terminate(f->m));
}

fmi2Status fmi2Reset(fmi2Component c)
{
    pmfmu_fmi2 *f = c;
    if (f == NULL) {
        return fmi2Error;
    }
    f->start_s = 0.0;
    return pmfmu_fmi2_status(pmfmu_reset(f->m));
}

/* The worst status of the elements (the standard returns one per call). */
static int pmfmu_worse(int a, int b)
{
    return b > a ? b : a;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       fmi2Real value[])
{
    pmfmu_fmi2 *f = c;
    int st = f == NULL || (nvr > 0 && (vr == NULL || value == NULL)) ? PMFMU_ERROR : PMFMU_OK;
    for (size_t i = 0; st < PMFMU_ERROR && i < nvr; ++i) {
        st = pmfmu_worse(st, pmfmu_get_real(f->m, vr[i], &value[i]));
    }
    return pmfmu_fmi2_status(st);
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Integer value[])
{
    pmfmu_fmi2 *f = c;
    int st = f == NULL || (nvr > 0 && (vr == NULL || value == NULL)) ? PMFMU_ERROR : PMFMU_OK;
    for (size_t i = 0; st < PMFMU_ERROR && i < nvr; ++i) {
        int32_t v = 0;
        st = pmfmu_worse(st, pmfmu_get_int(f->m, vr[i], &v));
        value[i] = (fmi2Integer)v;
    }
    return pmfmu_fmi2_status(st);
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Boolean value[])
{
    pmfmu_fmi2 *f = c;
    int st = f == NULL || (nvr > 0 && (vr == NULL || value == NULL)) ? PMFMU_ERROR : PMFMU_OK;
    for (size_t i = 0; st < PMFMU_ERROR && i < nvr; ++i) {
        bool v = false;
        st = pmfmu_worse(st, pmfmu_get_bool(f->m, vr[i], &v));
        value[i] = v ? fmi2True : fmi2False;
    }
    return pmfmu_fmi2_status(st);
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         fmi2String value[])
{
    pmfmu_fmi2 *f = c;
    int st = f == NULL || (nvr > 0 && (vr == NULL || value == NULL)) ? PMFMU_ERROR : PMFMU_OK;
    for (size_t i = 0; st < PMFMU_ERROR && i < nvr; ++i) {
        const char *v = "";
        st = pmfmu_worse(st, pmfmu_get_string(f->m, vr[i], &v));
        value[i] = v;
    }
    return pmfmu_fmi2_status(st);
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       const fmi2Real value[])
{
    pmfmu_fmi2 *f = c;
    int st = f == NULL || (nvr > 0 && (vr == NULL || value == NULL)) ? PMFMU_ERROR : PMFMU_OK;
    for (size_t i = 0; st < PMFMU_ERROR && i < nvr; ++i) {
        st = pmfmu_worse(st, pmfmu_set_real(f->m, vr[i], value[i]));
    }
    return pmfmu_fmi2_status(st);
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer value[])
{
    pmfmu_fmi2 *f = c;
    int st = f == NULL || (nvr > 0 && (vr == NULL || value == NULL)) ? PMFMU_ERROR : PMFMU_OK;
    for (size_t i = 0; st < PMFMU_ERROR && i < nvr; ++i) {
        st = pmfmu_worse(st, pmfmu_set_int(f->m, vr[i], (int32_t)value[i]));
    }
    return pmfmu_fmi2_status(st);
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Boolean value[])
{
    pmfmu_fmi2 *f = c;
    int st = f == NULL || (nvr > 0 && (vr == NULL || value == NULL)) ? PMFMU_ERROR : PMFMU_OK;
    for (size_t i = 0; st < PMFMU_ERROR && i < nvr; ++i) {
        st = pmfmu_worse(st, pmfmu_set_bool(f->m, vr[i], value[i] != fmi2False));
    }
    return pmfmu_fmi2_status(st);
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[])
{
    pmfmu_fmi2 *f = c;
    int st = f == NULL || (nvr > 0 && (vr == NULL || value == NULL)) ? PMFMU_ERROR : PMFMU_OK;
    for (size_t i = 0; st < PMFMU_ERROR && i < nvr; ++i) {
        st = pmfmu_worse(st, pmfmu_set_string(f->m, vr[i], value[i]));
    }
    return pmfmu_fmi2_status(st);
}

/* What the model description declares absent. */
static fmi2Status pmfmu_fmi2_unsupported(fmi2Component c, const char *function)
{
    pmfmu_fmi2 *f = c;
    return f == NULL ? fmi2Error : pmfmu_fmi2_status(pmfmu_unsupported(f->m, function));
}

/* An FMU state is a buffer of pmfmu_state_size() bytes. */
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    pmfmu_fmi2 *f = c;
    return f == NULL ? fmi2Error : pmfmu_fmi2_status(pmfmu_state_obj_get(f->m, FMUstate));
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate)
{
    pmfmu_fmi2 *f = c;
    return f == NULL ? fmi2Error : pmfmu_fmi2_status(pmfmu_state_obj_set(f->m, FMUstate));
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    (void)c;
    pmfmu_state_obj_free(FMUstate);
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size)
{
    (void)FMUstate;
    if (c == NULL || size == NULL) {
        return fmi2Error;
    }
    *size = pmfmu_state_size();
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate,
                                 fmi2Byte serializedState[], size_t size)
{
    (void)c;
    return pmfmu_fmi2_status(pmfmu_state_obj_serialize(FMUstate, serializedState, size));
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[],
                                   size_t size, fmi2FMUstate *FMUstate)
{
    (void)c;
    return pmfmu_fmi2_status(pmfmu_state_obj_deserialize(serializedState, size, FMUstate));
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[],
                                        size_t nKnown, const fmi2Real dvKnown[],
                                        fmi2Real dvUnknown[])
{
    (void)vUnknown_ref;
    (void)nUnknown;
    (void)vKnown_ref;
    (void)nKnown;
    (void)dvKnown;
    (void)dvUnknown;
    return pmfmu_fmi2_unsupported(c, "fmi2GetDirectionalDerivative");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                       size_t nvr, const fmi2Integer order[],
                                       const fmi2Real value[])
{
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return pmfmu_fmi2_unsupported(c, "fmi2SetRealInputDerivatives");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                        size_t nvr, const fmi2Integer order[],
                                        fmi2Real value[])
{
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return pmfmu_fmi2_unsupported(c, "fmi2GetRealOutputDerivatives");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    (void)noSetFMUStatePriorToCurrentPoint;
    pmfmu_fmi2 *f = c;
    if (f == NULL) {
        return fmi2Error;
    }
    return pmfmu_fmi2_status(pmfmu_do_step(f->m, currentCommunicationPoint,
                                           communicationStepSize));
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    return pmfmu_fmi2_unsupported(c, "fmi2CancelStep (the steps are synchronous)");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    (void)s;
    (void)value;
    return pmfmu_fmi2_unsupported(c, "fmi2GetStatus (the steps are synchronous)");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    pmfmu_fmi2 *f = c;
    if (f != NULL && s == fmi2LastSuccessfulTime && value != NULL) {
        *value = pmfmu_time_s(f->m);
        return fmi2OK;
    }
    return pmfmu_fmi2_unsupported(c, "fmi2GetRealStatus (other than fmi2LastSuccessfulTime)");
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value)
{
    (void)s;
    (void)value;
    return pmfmu_fmi2_unsupported(c, "fmi2GetIntegerStatus");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value)
{
    pmfmu_fmi2 *f = c;
    if (f != NULL && s == fmi2Terminated && value != NULL) {
        *value = fmi2False; /* the slave never asks to end the simulation */
        return fmi2OK;
    }
    return pmfmu_fmi2_unsupported(c, "fmi2GetBooleanStatus (other than fmi2Terminated)");
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{
    (void)s;
    (void)value;
    return pmfmu_fmi2_unsupported(c, "fmi2GetStringStatus");
}
