/*
 * pmfmu_fmi3.c -- the FMI 3.0 co-simulation interface (Modelica
 * Association, "Functional Mock-up Interface Specification", version 3.0,
 * 2022; sections 2.3 and 4) of a pmopt FMU: every function of the
 * standard, each an adapter onto the model of pmfmu.h.  The model uses
 * Float64, Int32, Boolean and String variables; the other types, model
 * exchange, scheduled execution, clocks, derivatives and configuration
 * mode are declared absent by the model description, and
 * their functions log and return fmi3Error; the FMU state can be got, set
 * and serialized (pmfmu_state_*).  Event mode is not provided
 * (hasEventMode="false"): an instantiation that asks for it is refused.
 *
 * The types are declared here as the standard defines them
 * (fmi3PlatformTypes: fixed-width integers, bool for Boolean, uint32_t
 * value references), so that the sources compile without the standard's
 * headers; PMFMU_WITH_FMI_HEADERS compiles them against those headers
 * instead (fmi3Functions.h on the include path), which proves that every
 * signature here is the standard's.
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
#include "fmi3Functions.h"
#else
typedef void *fmi3Instance;
typedef void *fmi3InstanceEnvironment;
typedef void *fmi3FMUState;
typedef uint32_t fmi3ValueReference;
typedef float fmi3Float32;
typedef double fmi3Float64;
typedef int8_t fmi3Int8;
typedef uint8_t fmi3UInt8;
typedef int16_t fmi3Int16;
typedef uint16_t fmi3UInt16;
typedef int32_t fmi3Int32;
typedef uint32_t fmi3UInt32;
typedef int64_t fmi3Int64;
typedef uint64_t fmi3UInt64;
typedef bool fmi3Boolean;
typedef char fmi3Char;
typedef const fmi3Char *fmi3String;
typedef uint8_t fmi3Byte;
typedef const fmi3Byte *fmi3Binary;
typedef bool fmi3Clock;
#define fmi3True true
#define fmi3False false
typedef enum { fmi3OK, fmi3Warning, fmi3Discard, fmi3Error, fmi3Fatal } fmi3Status;
typedef enum {
    fmi3Independent,
    fmi3Constant,
    fmi3Fixed,
    fmi3Tunable,
    fmi3Discrete,
    fmi3Dependent
} fmi3DependencyKind;
typedef enum {
    fmi3IntervalNotYetKnown,
    fmi3IntervalUnchanged,
    fmi3IntervalChanged
} fmi3IntervalQualifier;
typedef void (*fmi3LogMessageCallback)(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String);
typedef void (*fmi3ClockUpdateCallback)(fmi3InstanceEnvironment);
typedef void (*fmi3IntermediateUpdateCallback)(fmi3InstanceEnvironment, fmi3Float64, fmi3Boolean,
                                               fmi3Boolean, fmi3Boolean, fmi3Boolean, fmi3Boolean *,
                                               fmi3Float64 *);
typedef void (*fmi3LockPreemptionCallback)(void);
typedef void (*fmi3UnlockPreemptionCallback)(void);
#define fmi3Version "3.0"
#endif

#if defined(__GNUC__)
#define PMFMU_EXPORT __attribute__((visibility("default")))
#else
#define PMFMU_EXPORT
#endif

/* The instance: the model and the importer's logger. */
typedef struct pmfmu_fmi3 {
    pmfmu *m;
    fmi3LogMessageCallback log;
    fmi3InstanceEnvironment env;
    bool logging_on;
} pmfmu_fmi3;

/* Every function of the standard is exported; one prototype each. */
PMFMU_EXPORT const char *fmi3GetVersion(void);
PMFMU_EXPORT fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn,
                                            size_t nCategories, const fmi3String categories[]);
PMFMU_EXPORT fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName,
                                                       fmi3String instantiationToken,
                                                       fmi3String resourcePath, fmi3Boolean visible,
                                                       fmi3Boolean loggingOn,
                                                       fmi3InstanceEnvironment instanceEnvironment,
                                                       fmi3LogMessageCallback logMessage);
PMFMU_EXPORT fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
    fmi3Boolean earlyReturnAllowed, const fmi3ValueReference requiredIntermediateVariables[],
    size_t nRequiredIntermediateVariables, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback intermediateUpdate);
PMFMU_EXPORT fmi3Instance fmi3InstantiateScheduledExecution(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
    fmi3LockPreemptionCallback lockPreemption, fmi3UnlockPreemptionCallback unlockPreemption);
PMFMU_EXPORT void fmi3FreeInstance(fmi3Instance instance);
PMFMU_EXPORT fmi3Status fmi3EnterInitializationMode(fmi3Instance instance,
                                                    fmi3Boolean toleranceDefined,
                                                    fmi3Float64 tolerance, fmi3Float64 startTime,
                                                    fmi3Boolean stopTimeDefined,
                                                    fmi3Float64 stopTime);
PMFMU_EXPORT fmi3Status fmi3ExitInitializationMode(fmi3Instance instance);
PMFMU_EXPORT fmi3Status fmi3EnterEventMode(fmi3Instance instance);
PMFMU_EXPORT fmi3Status fmi3Terminate(fmi3Instance instance);
PMFMU_EXPORT fmi3Status fmi3Reset(fmi3Instance instance);
PMFMU_EXPORT fmi3Status fmi3GetFloat32(fmi3Instance instance,
                                       const fmi3ValueReference valueReferences[],
                                       size_t nValueReferences, fmi3Float32 values[],
                                       size_t nValues);
PMFMU_EXPORT fmi3Status fmi3GetFloat64(fmi3Instance instance,
                                       const fmi3ValueReference valueReferences[],
                                       size_t nValueReferences, fmi3Float64 values[],
                                       size_t nValues);
PMFMU_EXPORT fmi3Status fmi3GetInt8(fmi3Instance instance,
                                    const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, fmi3Int8 values[], size_t nValues);
PMFMU_EXPORT fmi3Status fmi3GetUInt8(fmi3Instance instance,
                                     const fmi3ValueReference valueReferences[],
                                     size_t nValueReferences, fmi3UInt8 values[], size_t nValues);
PMFMU_EXPORT fmi3Status fmi3GetInt16(fmi3Instance instance,
                                     const fmi3ValueReference valueReferences[],
                                     size_t nValueReferences, fmi3Int16 values[], size_t nValues);
PMFMU_EXPORT fmi3Status fmi3GetUInt16(fmi3Instance instance,
                                      const fmi3ValueReference valueReferences[],
                                      size_t nValueReferences, fmi3UInt16 values[], size_t nValues);
PMFMU_EXPORT fmi3Status fmi3GetInt32(fmi3Instance instance,
                                     const fmi3ValueReference valueReferences[],
                                     size_t nValueReferences, fmi3Int32 values[], size_t nValues);
PMFMU_EXPORT fmi3Status fmi3GetUInt32(fmi3Instance instance,
                                      const fmi3ValueReference valueReferences[],
                                      size_t nValueReferences, fmi3UInt32 values[], size_t nValues);
PMFMU_EXPORT fmi3Status fmi3GetInt64(fmi3Instance instance,
                                     const fmi3ValueReference valueReferences[],
                                     size_t nValueReferences, fmi3Int64 values[], size_t nValues);
PMFMU_EXPORT fmi3Status fmi3GetUInt64(fmi3Instance instance,
                                      const fmi3ValueReference valueReferences[],
                                      size_t nValueReferences, fmi3UInt64 values[], size_t nValues);
PMFMU_EXPORT fmi3Status fmi3GetBoolean(fmi3Instance instance,
                                       const fmi3ValueReference valueReferences[],
                                       size_t nValueReferences, fmi3Boolean values[],
                                       size_t nValues);
PMFMU_EXPORT fmi3Status fmi3GetString(fmi3Instance instance,
                                      const fmi3ValueReference valueReferences[],
                                      size_t nValueReferences, fmi3String values[], size_t nValues);
PMFMU_EXPORT fmi3Status fmi3GetBinary(fmi3Instance instance,
                                      const fmi3ValueReference valueReferences[],
                                      size_t nValueReferences, size_t valueSizes[],
                                      fmi3Binary values[], size_t nValues);
PMFMU_EXPORT fmi3Status fmi3GetClock(fmi3Instance instance,
                                     const fmi3ValueReference valueReferences[],
                                     size_t nValueReferences, fmi3Clock values[]);
PMFMU_EXPORT fmi3Status fmi3SetFloat32(fmi3Instance instance,
                                       const fmi3ValueReference valueReferences[],
                                       size_t nValueReferences, const fmi3Float32 values[],
                                       size_t nValues);
PMFMU_EXPORT fmi3Status fmi3SetFloat64(fmi3Instance instance,
                                       const fmi3ValueReference valueReferences[],
                                       size_t nValueReferences, const fmi3Float64 values[],
                                       size_t nValues);
PMFMU_EXPORT fmi3Status fmi3SetInt8(fmi3Instance instance,
                                    const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const fmi3Int8 values[],
                                    size_t nValues);
PMFMU_EXPORT fmi3Status fmi3SetUInt8(fmi3Instance instance,
                                     const fmi3ValueReference valueReferences[],
                                     size_t nValueReferences, const fmi3UInt8 values[],
                                     size_t nValues);
PMFMU_EXPORT fmi3Status fmi3SetInt16(fmi3Instance instance,
                                     const fmi3ValueReference valueReferences[],
                                     size_t nValueReferences, const fmi3Int16 values[],
                                     size_t nValues);
PMFMU_EXPORT fmi3Status fmi3SetUInt16(fmi3Instance instance,
                                      const fmi3ValueReference valueReferences[],
                                      size_t nValueReferences, const fmi3UInt16 values[],
                                      size_t nValues);
PMFMU_EXPORT fmi3Status fmi3SetInt32(fmi3Instance instance,
                                     const fmi3ValueReference valueReferences[],
                                     size_t nValueReferences, const fmi3Int32 values[],
                                     size_t nValues);
PMFMU_EXPORT fmi3Status fmi3SetUInt32(fmi3Instance instance,
                                      const fmi3ValueReference valueReferences[],
                                      size_t nValueReferences, const fmi3UInt32 values[],
                                      size_t nValues);
PMFMU_EXPORT fmi3Status fmi3SetInt64(fmi3Instance instance,
                                     const fmi3ValueReference valueReferences[],
                                     size_t nValueReferences, const fmi3Int64 values[],
                                     size_t nValues);
PMFMU_EXPORT fmi3Status fmi3SetUInt64(fmi3Instance instance,
                                      const fmi3ValueReference valueReferences[],
                                      size_t nValueReferences, const fmi3UInt64 values[],
                                      size_t nValues);
PMFMU_EXPORT fmi3Status fmi3SetBoolean(fmi3Instance instance,
                                       const fmi3ValueReference valueReferences[],
                                       size_t nValueReferences, const fmi3Boolean values[],
                                       size_t nValues);
PMFMU_EXPORT fmi3Status fmi3SetString(fmi3Instance instance,
                                      const fmi3ValueReference valueReferences[],
                                      size_t nValueReferences, const fmi3String values[],
                                      size_t nValues);
PMFMU_EXPORT fmi3Status fmi3SetBinary(fmi3Instance instance,
                                      const fmi3ValueReference valueReferences[],
                                      size_t nValueReferences, const size_t valueSizes[],
                                      const fmi3Binary values[], size_t nValues);
PMFMU_EXPORT fmi3Status fmi3SetClock(fmi3Instance instance,
                                     const fmi3ValueReference valueReferences[],
                                     size_t nValueReferences, const fmi3Clock values[]);
PMFMU_EXPORT fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance,
                                                            fmi3ValueReference valueReference,
                                                            size_t *nDependencies);
PMFMU_EXPORT fmi3Status fmi3GetVariableDependencies(
    fmi3Instance instance, fmi3ValueReference dependent, size_t elementIndicesOfDependent[],
    fmi3ValueReference independents[], size_t elementIndicesOfIndependents[],
    fmi3DependencyKind dependencyKinds[], size_t nDependencies);
PMFMU_EXPORT fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState);
PMFMU_EXPORT fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState);
PMFMU_EXPORT fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState);
PMFMU_EXPORT fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState,
                                                   size_t *size);
PMFMU_EXPORT fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState,
                                              fmi3Byte serializedState[], size_t size);
PMFMU_EXPORT fmi3Status fmi3DeserializeFMUState(fmi3Instance instance,
                                                const fmi3Byte serializedState[], size_t size,
                                                fmi3FMUState *FMUState);
PMFMU_EXPORT fmi3Status fmi3GetDirectionalDerivative(
    fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
    const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
    fmi3Float64 sensitivity[], size_t nSensitivity);
PMFMU_EXPORT fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance,
                                                 const fmi3ValueReference unknowns[],
                                                 size_t nUnknowns,
                                                 const fmi3ValueReference knowns[], size_t nKnowns,
                                                 const fmi3Float64 seed[], size_t nSeed,
                                                 fmi3Float64 sensitivity[], size_t nSensitivity);
PMFMU_EXPORT fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance);
PMFMU_EXPORT fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance);
PMFMU_EXPORT fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance,
                                               const fmi3ValueReference valueReferences[],
                                               size_t nValueReferences, fmi3Float64 intervals[],
                                               fmi3IntervalQualifier qualifiers[]);
PMFMU_EXPORT fmi3Status fmi3GetIntervalFraction(fmi3Instance instance,
                                                const fmi3ValueReference valueReferences[],
                                                size_t nValueReferences, fmi3UInt64 counters[],
                                                fmi3UInt64 resolutions[],
                                                fmi3IntervalQualifier qualifiers[]);
PMFMU_EXPORT fmi3Status fmi3GetShiftDecimal(fmi3Instance instance,
                                            const fmi3ValueReference valueReferences[],
                                            size_t nValueReferences, fmi3Float64 shifts[]);
PMFMU_EXPORT fmi3Status fmi3GetShiftFraction(fmi3Instance instance,
                                             const fmi3ValueReference valueReferences[],
                                             size_t nValueReferences, fmi3UInt64 counters[],
                                             fmi3UInt64 resolutions[]);
PMFMU_EXPORT fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance,
                                               const fmi3ValueReference valueReferences[],
                                               size_t nValueReferences,
                                               const fmi3Float64 intervals[]);
PMFMU_EXPORT fmi3Status fmi3SetIntervalFraction(fmi3Instance instance,
                                                const fmi3ValueReference valueReferences[],
                                                size_t nValueReferences,
                                                const fmi3UInt64 counters[],
                                                const fmi3UInt64 resolutions[]);
PMFMU_EXPORT fmi3Status fmi3SetShiftDecimal(fmi3Instance instance,
                                            const fmi3ValueReference valueReferences[],
                                            size_t nValueReferences, const fmi3Float64 shifts[]);
PMFMU_EXPORT fmi3Status fmi3SetShiftFraction(fmi3Instance instance,
                                             const fmi3ValueReference valueReferences[],
                                             size_t nValueReferences, const fmi3UInt64 counters[],
                                             const fmi3UInt64 resolutions[]);
PMFMU_EXPORT fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance);
PMFMU_EXPORT fmi3Status fmi3UpdateDiscreteStates(
    fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate, fmi3Boolean *terminateSimulation,
    fmi3Boolean *nominalsOfContinuousStatesChanged, fmi3Boolean *valuesOfContinuousStatesChanged,
    fmi3Boolean *nextEventTimeDefined, fmi3Float64 *nextEventTime);
PMFMU_EXPORT fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance);
PMFMU_EXPORT fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance,
                                                    fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                                    fmi3Boolean *enterEventMode,
                                                    fmi3Boolean *terminateSimulation);
PMFMU_EXPORT fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time);
PMFMU_EXPORT fmi3Status fmi3SetContinuousStates(fmi3Instance instance,
                                                const fmi3Float64 continuousStates[],
                                                size_t nContinuousStates);
PMFMU_EXPORT fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance,
                                                          fmi3Float64 derivatives[],
                                                          size_t nContinuousStates);
PMFMU_EXPORT fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[],
                                               size_t nEventIndicators);
PMFMU_EXPORT fmi3Status fmi3GetContinuousStates(fmi3Instance instance,
                                                fmi3Float64 continuousStates[],
                                                size_t nContinuousStates);
PMFMU_EXPORT fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance,
                                                          fmi3Float64 nominals[],
                                                          size_t nContinuousStates);
PMFMU_EXPORT fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance,
                                                       size_t *nEventIndicators);
PMFMU_EXPORT fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance,
                                                        size_t *nContinuousStates);
PMFMU_EXPORT fmi3Status fmi3EnterStepMode(fmi3Instance instance);
PMFMU_EXPORT fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance,
                                                 const fmi3ValueReference valueReferences[],
                                                 size_t nValueReferences, const fmi3Int32 orders[],
                                                 fmi3Float64 values[], size_t nValues);
PMFMU_EXPORT fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                                   fmi3Float64 communicationStepSize,
                                   fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                   fmi3Boolean *eventHandlingNeeded,
                                   fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn,
                                   fmi3Float64 *lastSuccessfulTime);
PMFMU_EXPORT fmi3Status fmi3ActivateModelPartition(fmi3Instance instance,
                                                   fmi3ValueReference clockReference,
                                                   fmi3Float64 activationTime);

/* The model's logger: warnings and errors always, OK messages only with
 * logging on. */
static void pmfmu_fmi3_log(void *env, int level, const char *msg)
{
    const pmfmu_fmi3 *f = env;
    if (f->log == NULL || (level == PMFMU_OK && !f->logging_on)) {
        return;
    }
    f->log(f->env, (fmi3Status)level, level >= PMFMU_ERROR ? "logStatusError" : "logEvents", msg);
}

static fmi3Status pmfmu_fmi3_status(int st)
{
    return (fmi3Status)st;
}

/* What the model description declares absent. */
static fmi3Status pmfmu_fmi3_unsupported(fmi3Instance instance, const char *function)
{
    pmfmu_fmi3 *f = instance;
    return f == NULL ? fmi3Error : pmfmu_fmi3_status(pmfmu_unsupported(f->m, function));
}

/* The worst status of the elements (the standard returns one per call). */
static int pmfmu_worse(int a, int b)
{
    return b > a ? b : a;
}

/* The scalar variables' calls: one value per reference. */
static int pmfmu_fmi3_args(const pmfmu_fmi3 *f, const fmi3ValueReference vr[], size_t nvr,
                           const void *values, size_t n_values)
{
    if (f == NULL || (nvr > 0 && (vr == NULL || values == NULL))) {
        return PMFMU_ERROR;
    }
    if (n_values != nvr) {
        return pmfmu_unsupported(f->m, "arrays (every variable of this FMU is a scalar: "
                                       "nValues must equal nValueReferences)");
    }
    return PMFMU_OK;
}

const char *fmi3GetVersion(void)
{
    return fmi3Version;
}

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[])
{
    (void)nCategories;
    (void)categories;
    pmfmu_fmi3 *f = instance;
    if (f == NULL) {
        return fmi3Error;
    }
    f->logging_on = loggingOn;
    return fmi3OK;
}

fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
    fmi3Boolean earlyReturnAllowed, const fmi3ValueReference requiredIntermediateVariables[],
    size_t nRequiredIntermediateVariables, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback intermediateUpdate)
{
    (void)resourcePath;
    (void)visible;
    (void)earlyReturnAllowed;
    (void)requiredIntermediateVariables;
    (void)nRequiredIntermediateVariables;
    (void)intermediateUpdate;
    if (eventModeUsed) {
        if (logMessage != NULL) {
            logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                       "instantiate: event mode is not provided (hasEventMode=\"false\": "
                       "expected eventModeUsed false)");
        }
        return NULL;
    }
    pmfmu_fmi3 *f = calloc(1, sizeof *f);
    if (f == NULL) {
        return NULL;
    }
    f->log = logMessage;
    f->env = instanceEnvironment;
    f->logging_on = loggingOn;
    f->m = pmfmu_new(instanceName, instantiationToken, pmfmu_fmi3_log, f);
    if (f->m == NULL) {
        free(f);
        return NULL;
    }
    return f;
}

void fmi3FreeInstance(fmi3Instance instance)
{
    pmfmu_fmi3 *f = instance;
    if (f != NULL) {
        pmfmu_free(f->m);
        free(f);
    }
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                       fmi3Float64 tolerance, fmi3Float64 startTime,
                                       fmi3Boolean stopTimeDefined, fmi3Float64 stopTime)
{
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    pmfmu_fmi3 *f = instance;
    return f == NULL ? fmi3Error : pmfmu_fmi3_status(pmfmu_enter_init(f->m, startTime));
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance)
{
    pmfmu_fmi3 *f = instance;
    return f == NULL ? fmi3Error : pmfmu_fmi3_status(pmfmu_exit_init(f->m));
}

fmi3Status fmi3EnterStepMode(fmi3Instance instance)
{
    /* only after event mode, which this FMU does not have */
    return pmfmu_fmi3_unsupported(instance, "fmi3EnterStepMode (no event mode)");
}

fmi3Status fmi3Terminate(fmi3Instance instance)
{
    pmfmu_fmi3 *f = instance;
    return f == NULL ? fmi3Error : pmfmu_fmi3_status(pmfmu_terminate(f->m));
}

fmi3Status fmi3Reset(fmi3Instance instance)
{
    pmfmu_fmi3 *f = instance;
    return f == NULL ? fmi3Error : pmfmu_fmi3_status(pmfmu_reset(f->m));
}

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Float64 values[], size_t nValues)
{
    pmfmu_fmi3 *f = instance;
    int st = pmfmu_fmi3_args(f, valueReferences, nValueReferences, values, nValues);
    for (size_t i = 0; st < PMFMU_ERROR && i < nValueReferences; ++i) {
        st = pmfmu_worse(st, pmfmu_get_real(f->m, valueReferences[i], &values[i]));
    }
    return pmfmu_fmi3_status(st);
}

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, fmi3Int32 values[], size_t nValues)
{
    pmfmu_fmi3 *f = instance;
    int st = pmfmu_fmi3_args(f, valueReferences, nValueReferences, values, nValues);
    for (size_t i = 0; st < PMFMU_ERROR && i < nValueReferences; ++i) {
        st = pmfmu_worse(st, pmfmu_get_int(f->m, valueReferences[i], &values[i]));
    }
    return pmfmu_fmi3_status(st);
}

fmi3Status fmi3GetBoolean(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Boolean values[], size_t nValues)
{
    pmfmu_fmi3 *f = instance;
    int st = pmfmu_fmi3_args(f, valueReferences, nValueReferences, values, nValues);
    for (size_t i = 0; st < PMFMU_ERROR && i < nValueReferences; ++i) {
        st = pmfmu_worse(st, pmfmu_get_bool(f->m, valueReferences[i], &values[i]));
    }
    return pmfmu_fmi3_status(st);
}

fmi3Status fmi3GetString(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, fmi3String values[], size_t nValues)
{
    pmfmu_fmi3 *f = instance;
    int st = pmfmu_fmi3_args(f, valueReferences, nValueReferences, values, nValues);
    for (size_t i = 0; st < PMFMU_ERROR && i < nValueReferences; ++i) {
        const char *v = "";
        st = pmfmu_worse(st, pmfmu_get_string(f->m, valueReferences[i], &v));
        values[i] = v;
    }
    return pmfmu_fmi3_status(st);
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Float64 values[], size_t nValues)
{
    pmfmu_fmi3 *f = instance;
    int st = pmfmu_fmi3_args(f, valueReferences, nValueReferences, values, nValues);
    for (size_t i = 0; st < PMFMU_ERROR && i < nValueReferences; ++i) {
        st = pmfmu_worse(st, pmfmu_set_real(f->m, valueReferences[i], values[i]));
    }
    return pmfmu_fmi3_status(st);
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, const fmi3Int32 values[], size_t nValues)
{
    pmfmu_fmi3 *f = instance;
    int st = pmfmu_fmi3_args(f, valueReferences, nValueReferences, values, nValues);
    for (size_t i = 0; st < PMFMU_ERROR && i < nValueReferences; ++i) {
        st = pmfmu_worse(st, pmfmu_set_int(f->m, valueReferences[i], values[i]));
    }
    return pmfmu_fmi3_status(st);
}

fmi3Status fmi3SetBoolean(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Boolean values[], size_t nValues)
{
    pmfmu_fmi3 *f = instance;
    int st = pmfmu_fmi3_args(f, valueReferences, nValueReferences, values, nValues);
    for (size_t i = 0; st < PMFMU_ERROR && i < nValueReferences; ++i) {
        st = pmfmu_worse(st, pmfmu_set_bool(f->m, valueReferences[i], values[i]));
    }
    return pmfmu_fmi3_status(st);
}

fmi3Status fmi3SetString(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, const fmi3String values[], size_t nValues)
{
    pmfmu_fmi3 *f = instance;
    int st = pmfmu_fmi3_args(f, valueReferences, nValueReferences, values, nValues);
    for (size_t i = 0; st < PMFMU_ERROR && i < nValueReferences; ++i) {
        st = pmfmu_worse(st, pmfmu_set_string(f->m, valueReferences[i], values[i]));
    }
    return pmfmu_fmi3_status(st);
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                      fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime)
{
    (void)noSetFMUStatePriorToCurrentPoint;
    pmfmu_fmi3 *f = instance;
    if (f == NULL) {
        return fmi3Error;
    }
    int st = pmfmu_do_step(f->m, currentCommunicationPoint, communicationStepSize);
    if (eventHandlingNeeded != NULL) {
        *eventHandlingNeeded = fmi3False;
    }
    if (terminateSimulation != NULL) {
        *terminateSimulation = fmi3False;
    }
    if (earlyReturn != NULL) {
        *earlyReturn = fmi3False;
    }
    if (lastSuccessfulTime != NULL) {
        *lastSuccessfulTime = pmfmu_time_s(f->m);
    }
    return pmfmu_fmi3_status(st);
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible,
                                          fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage)
{
    (void)instanceName;
    (void)instantiationToken;
    (void)resourcePath;
    (void)visible;
    (void)loggingOn;
    if (logMessage != NULL) {
        logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                   "fmi3InstantiateModelExchange: this FMU is for co-simulation only");
    }
    return NULL;
}

fmi3Instance fmi3InstantiateScheduledExecution(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
    fmi3LockPreemptionCallback lockPreemption, fmi3UnlockPreemptionCallback unlockPreemption)
{
    (void)instanceName;
    (void)instantiationToken;
    (void)resourcePath;
    (void)visible;
    (void)loggingOn;
    (void)clockUpdate;
    (void)lockPreemption;
    (void)unlockPreemption;
    if (logMessage != NULL) {
        logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                   "fmi3InstantiateScheduledExecution: this FMU is for co-simulation only");
    }
    return NULL;
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance)
{
    return pmfmu_fmi3_unsupported(instance, "fmi3EnterEventMode");
}

fmi3Status fmi3GetFloat32(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Float32 values[], size_t nValues)
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)values;
    (void)nValues;
    return pmfmu_fmi3_unsupported(instance, "fmi3GetFloat32");
}

fmi3Status fmi3GetInt8(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                       size_t nValueReferences, fmi3Int8 values[], size_t nValues)
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)values;
    (void)nValues;
    return pmfmu_fmi3_unsupported(instance, "fmi3GetInt8");
}

fmi3Status fmi3GetUInt8(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, fmi3UInt8 values[], size_t nValues)
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)values;
    (void)nValues;
    return pmfmu_fmi3_unsupported(instance, "fmi3GetUInt8");
}

fmi3Status fmi3GetInt16(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, fmi3Int16 values[], size_t nValues)
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)values;
    (void)nValues;
    return pmfmu_fmi3_unsupported(instance, "fmi3GetInt16");
}

fmi3Status fmi3GetUInt16(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, fmi3UInt16 values[], size_t nValues)
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)values;
    (void)nValues;
    return pmfmu_fmi3_unsupported(instance, "fmi3GetUInt16");
}

fmi3Status fmi3GetUInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, fmi3UInt32 values[], size_t nValues)
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)values;
    (void)nValues;
    return pmfmu_fmi3_unsupported(instance, "fmi3GetUInt32");
}

fmi3Status fmi3GetInt64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, fmi3Int64 values[], size_t nValues)
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)values;
    (void)nValues;
    return pmfmu_fmi3_unsupported(instance, "fmi3GetInt64");
}

fmi3Status fmi3GetUInt64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, fmi3UInt64 values[], size_t nValues)
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)values;
    (void)nValues;
    return pmfmu_fmi3_unsupported(instance, "fmi3GetUInt64");
}

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, size_t valueSizes[], fmi3Binary values[],
                         size_t nValues)
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)valueSizes;
    (void)values;
    (void)nValues;
    return pmfmu_fmi3_unsupported(instance, "fmi3GetBinary");
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, fmi3Clock values[])
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)values;
    return pmfmu_fmi3_unsupported(instance, "fmi3GetClock");
}

fmi3Status fmi3SetFloat32(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Float32 values[], size_t nValues)
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)values;
    (void)nValues;
    return pmfmu_fmi3_unsupported(instance, "fmi3SetFloat32");
}

fmi3Status fmi3SetInt8(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                       size_t nValueReferences, const fmi3Int8 values[], size_t nValues)
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)values;
    (void)nValues;
    return pmfmu_fmi3_unsupported(instance, "fmi3SetInt8");
}

fmi3Status fmi3SetUInt8(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, const fmi3UInt8 values[], size_t nValues)
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)values;
    (void)nValues;
    return pmfmu_fmi3_unsupported(instance, "fmi3SetUInt8");
}

fmi3Status fmi3SetInt16(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, const fmi3Int16 values[], size_t nValues)
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)values;
    (void)nValues;
    return pmfmu_fmi3_unsupported(instance, "fmi3SetInt16");
}

fmi3Status fmi3SetUInt16(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, const fmi3UInt16 values[], size_t nValues)
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)values;
    (void)nValues;
    return pmfmu_fmi3_unsupported(instance, "fmi3SetUInt16");
}

fmi3Status fmi3SetUInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, const fmi3UInt32 values[], size_t nValues)
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)values;
    (void)nValues;
    return pmfmu_fmi3_unsupported(instance, "fmi3SetUInt32");
}

fmi3Status fmi3SetInt64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, const fmi3Int64 values[], size_t nValues)
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)values;
    (void)nValues;
    return pmfmu_fmi3_unsupported(instance, "fmi3SetInt64");
}

fmi3Status fmi3SetUInt64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, const fmi3UInt64 values[], size_t nValues)
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)values;
    (void)nValues;
    return pmfmu_fmi3_unsupported(instance, "fmi3SetUInt64");
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, const size_t valueSizes[],
                         const fmi3Binary values[], size_t nValues)
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)valueSizes;
    (void)values;
    (void)nValues;
    return pmfmu_fmi3_unsupported(instance, "fmi3SetBinary");
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, const fmi3Clock values[])
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)values;
    return pmfmu_fmi3_unsupported(instance, "fmi3SetClock");
}

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance,
                                               fmi3ValueReference valueReference,
                                               size_t *nDependencies)
{
    (void)valueReference;
    (void)nDependencies;
    return pmfmu_fmi3_unsupported(instance, "fmi3GetNumberOfVariableDependencies");
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[],
                                       fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[],
                                       fmi3DependencyKind dependencyKinds[], size_t nDependencies)
{
    (void)dependent;
    (void)elementIndicesOfDependent;
    (void)independents;
    (void)elementIndicesOfIndependents;
    (void)dependencyKinds;
    (void)nDependencies;
    return pmfmu_fmi3_unsupported(instance, "fmi3GetVariableDependencies");
}







fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[],
                                        size_t nUnknowns, const fmi3ValueReference knowns[],
                                        size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
                                        fmi3Float64 sensitivity[], size_t nSensitivity)
{
    (void)unknowns;
    (void)nUnknowns;
    (void)knowns;
    (void)nKnowns;
    (void)seed;
    (void)nSeed;
    (void)sensitivity;
    (void)nSensitivity;
    return pmfmu_fmi3_unsupported(instance, "fmi3GetDirectionalDerivative");
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[],
                                    size_t nUnknowns, const fmi3ValueReference knowns[],
                                    size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
                                    fmi3Float64 sensitivity[], size_t nSensitivity)
{
    (void)unknowns;
    (void)nUnknowns;
    (void)knowns;
    (void)nKnowns;
    (void)seed;
    (void)nSeed;
    (void)sensitivity;
    (void)nSensitivity;
    return pmfmu_fmi3_unsupported(instance, "fmi3GetAdjointDerivative");
}

fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance)
{
    return pmfmu_fmi3_unsupported(instance, "fmi3EnterConfigurationMode");
}

fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance)
{
    return pmfmu_fmi3_unsupported(instance, "fmi3ExitConfigurationMode");
}

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, fmi3Float64 intervals[],
                                  fmi3IntervalQualifier qualifiers[])
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)intervals;
    (void)qualifiers;
    return pmfmu_fmi3_unsupported(instance, "fmi3GetIntervalDecimal");
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance instance,
                                   const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, fmi3UInt64 counters[],
                                   fmi3UInt64 resolutions[], fmi3IntervalQualifier qualifiers[])
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)counters;
    (void)resolutions;
    (void)qualifiers;
    return pmfmu_fmi3_unsupported(instance, "fmi3GetIntervalFraction");
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, fmi3Float64 shifts[])
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)shifts;
    return pmfmu_fmi3_unsupported(instance, "fmi3GetShiftDecimal");
}

fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, fmi3UInt64 counters[],
                                fmi3UInt64 resolutions[])
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)counters;
    (void)resolutions;
    return pmfmu_fmi3_unsupported(instance, "fmi3GetShiftFraction");
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, const fmi3Float64 intervals[])
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)intervals;
    return pmfmu_fmi3_unsupported(instance, "fmi3SetIntervalDecimal");
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance instance,
                                   const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, const fmi3UInt64 counters[],
                                   const fmi3UInt64 resolutions[])
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)counters;
    (void)resolutions;
    return pmfmu_fmi3_unsupported(instance, "fmi3SetIntervalFraction");
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, const fmi3Float64 shifts[])
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)shifts;
    return pmfmu_fmi3_unsupported(instance, "fmi3SetShiftDecimal");
}

fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, const fmi3UInt64 counters[],
                                const fmi3UInt64 resolutions[])
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)counters;
    (void)resolutions;
    return pmfmu_fmi3_unsupported(instance, "fmi3SetShiftFraction");
}

fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance)
{
    return pmfmu_fmi3_unsupported(instance, "fmi3EvaluateDiscreteStates");
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation,
                                    fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged,
                                    fmi3Boolean *nextEventTimeDefined, fmi3Float64 *nextEventTime)
{
    (void)discreteStatesNeedUpdate;
    (void)terminateSimulation;
    (void)nominalsOfContinuousStatesChanged;
    (void)valuesOfContinuousStatesChanged;
    (void)nextEventTimeDefined;
    (void)nextEventTime;
    return pmfmu_fmi3_unsupported(instance, "fmi3UpdateDiscreteStates");
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance)
{
    return pmfmu_fmi3_unsupported(instance, "fmi3EnterContinuousTimeMode");
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance,
                                       fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode,
                                       fmi3Boolean *terminateSimulation)
{
    (void)noSetFMUStatePriorToCurrentPoint;
    (void)enterEventMode;
    (void)terminateSimulation;
    return pmfmu_fmi3_unsupported(instance, "fmi3CompletedIntegratorStep");
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time)
{
    (void)time;
    return pmfmu_fmi3_unsupported(instance, "fmi3SetTime");
}

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[],
                                   size_t nContinuousStates)
{
    (void)continuousStates;
    (void)nContinuousStates;
    return pmfmu_fmi3_unsupported(instance, "fmi3SetContinuousStates");
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[],
                                             size_t nContinuousStates)
{
    (void)derivatives;
    (void)nContinuousStates;
    return pmfmu_fmi3_unsupported(instance, "fmi3GetContinuousStateDerivatives");
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[],
                                  size_t nEventIndicators)
{
    (void)eventIndicators;
    (void)nEventIndicators;
    return pmfmu_fmi3_unsupported(instance, "fmi3GetEventIndicators");
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[],
                                   size_t nContinuousStates)
{
    (void)continuousStates;
    (void)nContinuousStates;
    return pmfmu_fmi3_unsupported(instance, "fmi3GetContinuousStates");
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[],
                                             size_t nContinuousStates)
{
    (void)nominals;
    (void)nContinuousStates;
    return pmfmu_fmi3_unsupported(instance, "fmi3GetNominalsOfContinuousStates");
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators)
{
    (void)nEventIndicators;
    return pmfmu_fmi3_unsupported(instance, "fmi3GetNumberOfEventIndicators");
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates)
{
    (void)nContinuousStates;
    return pmfmu_fmi3_unsupported(instance, "fmi3GetNumberOfContinuousStates");
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance,
                                    const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const fmi3Int32 orders[],
                                    fmi3Float64 values[], size_t nValues)
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)orders;
    (void)values;
    (void)nValues;
    return pmfmu_fmi3_unsupported(instance, "fmi3GetOutputDerivatives");
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime)
{
    (void)clockReference;
    (void)activationTime;
    return pmfmu_fmi3_unsupported(instance, "fmi3ActivateModelPartition");
}

/* An FMU state is a buffer of pmfmu_state_size() bytes. */
fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    pmfmu_fmi3 *f = instance;
    return f == NULL ? fmi3Error : pmfmu_fmi3_status(pmfmu_state_obj_get(f->m, FMUState));
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState)
{
    pmfmu_fmi3 *f = instance;
    return f == NULL ? fmi3Error : pmfmu_fmi3_status(pmfmu_state_obj_set(f->m, FMUState));
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    (void)instance;
    pmfmu_state_obj_free(FMUState);
    return fmi3OK;
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState, size_t *size)
{
    (void)FMUState;
    if (instance == NULL || size == NULL) {
        return fmi3Error;
    }
    *size = pmfmu_state_size();
    return fmi3OK;
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState,
                                 fmi3Byte serializedState[], size_t size)
{
    (void)instance;
    return pmfmu_fmi3_status(pmfmu_state_obj_serialize(FMUState, serializedState, size));
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[],
                                   size_t size, fmi3FMUState *FMUState)
{
    (void)instance;
    return pmfmu_fmi3_status(pmfmu_state_obj_deserialize(serializedState, size, FMUState));
}
