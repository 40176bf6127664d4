/* FMI 3.0 glue of the native FMUs, over each FMU's policy (instance.h), Co-Simulation and Model
 * Exchange in one binary, from the same variable table as the FMI 2 glue (fmi2.c) and with the same value
 * references; FMI 3 adds variables after them: the independent variable time, and the event indicators (FMI 3
 * exposes them as variables). Integers are Int32; the other types FMI 3 adds (Float32, Int8 ... UInt64,
 * Binary, clocks) have no variable here.
 * One piece: one standard's glue, every call of it in one file, as the Reference FMUs keep theirs. */
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "instance.h"

#define TIME_VR N_VARIABLES                /* time, causality independent */
#define INDICATOR_VR (N_VARIABLES + 1)     /* reserve_margin, charge_margin: the event indicators */

typedef struct {
    Model model; /* first, so that a Model * is the instance */
    fmi3InstanceEnvironment environment;
    fmi3LogMessageCallback logger;
} Instance;

static void emit(const Model *m, Status status, const char *category, const char *text) {
    const Instance *instance = (const Instance *)m;
    instance->logger(instance->environment, (fmi3Status)status, category, text);
}

static fmi3Instance instantiate(fmi3String name, fmi3String token, fmi3Boolean logging,
                                fmi3InstanceEnvironment environment, fmi3LogMessageCallback logger,
                                int model_exchange) {
    Instance *instance;
    if (!token || strcmp(token, INSTANTIATION_TOKEN) != 0) {
        if (logger) logger(environment, fmi3Error, "logStatusError",
                           "the instantiation token does not match this FMU's modelDescription.xml");
        return NULL;
    }
    instance = (Instance *)calloc(1, sizeof(Instance));
    if (!instance) return NULL;
    init_instance(&instance->model, name, model_exchange, logging, logger ? emit : NULL);
    instance->environment = environment;
    instance->logger = logger;
    return instance;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
    (void)resourcePath; (void)visible;
    if (!MODEL_EXCHANGE) {
        if (logMessage) logMessage(instanceEnvironment, fmi3Error, "logStatusError", "this FMU has no Model Exchange");
        return NULL;
    }
    return instantiate(instanceName, instantiationToken, loggingOn, instanceEnvironment, logMessage, 1);
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate) {
    (void)resourcePath; (void)visible; (void)earlyReturnAllowed; (void)requiredIntermediateVariables;
    (void)nRequiredIntermediateVariables; (void)intermediateUpdate;
    if (eventModeUsed) { /* hasEventMode is false */
        if (logMessage) logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                                   "eventModeUsed: this FMU has no event mode in Co-Simulation");
        return NULL;
    }
    return instantiate(instanceName, instantiationToken, loggingOn, instanceEnvironment, logMessage, 0);
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption) {
    (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible; (void)loggingOn;
    (void)clockUpdate; (void)lockPreemption; (void)unlockPreemption;
    if (logMessage) logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                               "this FMU supports Model Exchange and Co-Simulation, not Scheduled Execution");
    return NULL;
}

void fmi3FreeInstance(fmi3Instance instance) { free(instance); }

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[]) {
    if (!instance) return fmi3Error;
    return (fmi3Status)set_debug_logging((Model *)instance, "fmi3SetDebugLogging", loggingOn, nCategories,
                                         categories);
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    Model *m = (Model *)instance;
    (void)toleranceDefined; (void)tolerance; (void)stopTimeDefined; (void)stopTime;
    if (!m) return fmi3Error;
    if (m->mode != INSTANTIATED)
        return (fmi3Status)misplaced(m, "fmi3EnterInitializationMode", "allowed only after instantiation");
    m->last_successful_time = m->time = startTime;
    m->mode = INITIALIZATION;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    Model *m = (Model *)instance;
    if (!m) return fmi3Error;
    if (m->mode != INITIALIZATION)
        return (fmi3Status)misplaced(m, "fmi3ExitInitializationMode", "allowed only in initialization mode");
    return (fmi3Status)exit_initialization(m);
}

fmi3Status fmi3Terminate(fmi3Instance instance) {
    Model *m = (Model *)instance;
    if (!m) return fmi3Error;
    m->mode = TERMINATED;
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance instance) {
    Model *m = (Model *)instance;
    if (!m) return fmi3Error;
    start_values(m);
    return fmi3OK;
}

/* ---- values ------------------------------------------------------------------------------- */
static fmi3Status sizes(Model *m, const char *call, size_t nvr, size_t nValues) {
    if (nvr == nValues) return fmi3OK;
    log_message(m, STATUS_ERROR, "%s: %u value references, %u values: every variable is a scalar", call,
                (unsigned)nvr, (unsigned)nValues);
    return fmi3Error;
}

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 values[],
                          size_t nValues) {
    Model *m = (Model *)instance;
    size_t i;
    if (!m || sizes(m, "fmi3GetFloat64", nvr, nValues) != fmi3OK) return fmi3Error;
    for (i = 0; i < nvr; i++) {
        if (vr[i] == TIME_VR) {
            values[i] = m->model_exchange ? m->time : m->last_successful_time;
        } else if (vr[i] >= INDICATOR_VR && vr[i] < INDICATOR_VR + N_EVENT_INDICATORS) {
            double z[N_EVENT_INDICATORS];
            event_indicators(m, z);
            values[i] = z[vr[i] - INDICATOR_VR];
        } else if (get_value(m, "fmi3GetFloat64", vr[i], TYPE_REAL, &values[i]) != STATUS_OK) {
            return fmi3Error;
        }
    }
    return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Float64 values[], size_t nValues) {
    Model *m = (Model *)instance;
    size_t i;
    if (!m || sizes(m, "fmi3SetFloat64", nvr, nValues) != fmi3OK) return fmi3Error;
    for (i = 0; i < nvr; i++) {
        if (vr[i] >= TIME_VR && vr[i] < INDICATOR_VR + N_EVENT_INDICATORS)
            return (fmi3Status)misplaced(m, "fmi3SetFloat64", "time and the event indicators cannot be set");
        if (set_value(m, "fmi3SetFloat64", vr[i], TYPE_REAL, values[i]) != STATUS_OK) return fmi3Error;
    }
    return fmi3OK;
}

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Int32 values[],
                        size_t nValues) {
    Model *m = (Model *)instance;
    size_t i;
    if (!m || sizes(m, "fmi3GetInt32", nvr, nValues) != fmi3OK) return fmi3Error;
    for (i = 0; i < nvr; i++) {
        double x;
        if (get_value(m, "fmi3GetInt32", vr[i], TYPE_INTEGER, &x) != STATUS_OK) return fmi3Error;
        values[i] = (fmi3Int32)x;
    }
    return fmi3OK;
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const fmi3Int32 values[],
                        size_t nValues) {
    Model *m = (Model *)instance;
    size_t i;
    if (!m || sizes(m, "fmi3SetInt32", nvr, nValues) != fmi3OK) return fmi3Error;
    for (i = 0; i < nvr; i++)
        if (set_value(m, "fmi3SetInt32", vr[i], TYPE_INTEGER, values[i]) != STATUS_OK) return fmi3Error;
    return fmi3OK;
}

fmi3Status fmi3GetBoolean(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Boolean values[],
                          size_t nValues) {
    Model *m = (Model *)instance;
    size_t i;
    if (!m || sizes(m, "fmi3GetBoolean", nvr, nValues) != fmi3OK) return fmi3Error;
    for (i = 0; i < nvr; i++) {
        double x;
        if (get_value(m, "fmi3GetBoolean", vr[i], TYPE_BOOLEAN, &x) != STATUS_OK) return fmi3Error;
        values[i] = x != 0;
    }
    return fmi3OK;
}

fmi3Status fmi3SetBoolean(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Boolean values[], size_t nValues) {
    Model *m = (Model *)instance;
    size_t i;
    if (!m || sizes(m, "fmi3SetBoolean", nvr, nValues) != fmi3OK) return fmi3Error;
    for (i = 0; i < nvr; i++)
        if (set_value(m, "fmi3SetBoolean", vr[i], TYPE_BOOLEAN, values[i] ? 1.0 : 0.0) != STATUS_OK) return fmi3Error;
    return fmi3OK;
}

/* The types this FMU has no variable of: any value reference is refused, naming the call. */
static fmi3Status no_variable(fmi3Instance instance, const char *call, size_t nvr) {
    if (!instance) return fmi3Error;
    if (nvr == 0) return fmi3OK;
    return (fmi3Status)misplaced((Model *)instance, call, "this FMU has no variable of that type");
}

#define NO_VARIABLES(TYPE, NAME)                                                                               \
    fmi3Status fmi3Get##NAME(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, TYPE values[],   \
                             size_t nValues) {                                                                 \
        (void)vr; (void)values; (void)nValues;                                                                 \
        return no_variable(instance, "fmi3Get" #NAME, nvr);                                                    \
    }                                                                                                          \
    fmi3Status fmi3Set##NAME(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,                 \
                             const TYPE values[], size_t nValues) {                                            \
        (void)vr; (void)values; (void)nValues;                                                                 \
        return no_variable(instance, "fmi3Set" #NAME, nvr);                                                    \
    }
NO_VARIABLES(fmi3Float32, Float32)
NO_VARIABLES(fmi3Int8, Int8)
NO_VARIABLES(fmi3UInt8, UInt8)
NO_VARIABLES(fmi3Int16, Int16)
NO_VARIABLES(fmi3UInt16, UInt16)
NO_VARIABLES(fmi3UInt32, UInt32)
NO_VARIABLES(fmi3Int64, Int64)
NO_VARIABLES(fmi3UInt64, UInt64)
NO_VARIABLES(fmi3String, String)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, size_t valueSizes[],
                         fmi3Binary values[], size_t nValues) {
    (void)vr; (void)valueSizes; (void)values; (void)nValues;
    return no_variable(instance, "fmi3GetBinary", nvr);
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                         const size_t valueSizes[], const fmi3Binary values[], size_t nValues) {
    (void)vr; (void)valueSizes; (void)values; (void)nValues;
    return no_variable(instance, "fmi3SetBinary", nvr);
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Clock values[]) {
    (void)vr; (void)values;
    return no_variable(instance, "fmi3GetClock", nvr);
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const fmi3Clock values[]) {
    (void)vr; (void)values;
    return no_variable(instance, "fmi3SetClock", nvr);
}

/* ---- what this FMU does not provide --------------------------------------------------------- */
static fmi3Status not_provided(fmi3Instance instance, const char *call, const char *why) {
    return instance ? (fmi3Status)misplaced((Model *)instance, call, why) : fmi3Error;
}

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference valueReference,
                                               size_t *nDependencies) {
    (void)valueReference; (void)nDependencies;
    return not_provided(instance, "fmi3GetNumberOfVariableDependencies", "the modelDescription gives no dependencies");
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[], fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[], fmi3DependencyKind dependencyKinds[],
                                       size_t nDependencies) {
    (void)dependent; (void)elementIndicesOfDependent; (void)independents; (void)elementIndicesOfIndependents;
    (void)dependencyKinds; (void)nDependencies;
    return not_provided(instance, "fmi3GetVariableDependencies", "the modelDescription gives no dependencies");
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                        const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                        size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity) {
    (void)unknowns; (void)nUnknowns; (void)knowns; (void)nKnowns; (void)seed; (void)nSeed; (void)sensitivity;
    (void)nSensitivity;
    return not_provided(instance, "fmi3GetDirectionalDerivative", "providesDirectionalDerivatives is false");
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                    const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                    size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity) {
    (void)unknowns; (void)nUnknowns; (void)knowns; (void)nKnowns; (void)seed; (void)nSeed; (void)sensitivity;
    (void)nSensitivity;
    return not_provided(instance, "fmi3GetAdjointDerivative", "providesAdjointDerivatives is false");
}

fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) {
    return not_provided(instance, "fmi3EnterConfigurationMode", "this FMU has no structural parameters");
}

fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) {
    return not_provided(instance, "fmi3ExitConfigurationMode", "this FMU has no structural parameters");
}

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                  fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[]) {
    (void)vr; (void)intervals; (void)qualifiers;
    return no_variable(instance, "fmi3GetIntervalDecimal", nvr);
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                   fmi3UInt64 counters[], fmi3UInt64 resolutions[],
                                   fmi3IntervalQualifier qualifiers[]) {
    (void)vr; (void)counters; (void)resolutions; (void)qualifiers;
    return no_variable(instance, "fmi3GetIntervalFraction", nvr);
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 shifts[]) {
    (void)vr; (void)shifts;
    return no_variable(instance, "fmi3GetShiftDecimal", nvr);
}

fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                fmi3UInt64 counters[], fmi3UInt64 resolutions[]) {
    (void)vr; (void)counters; (void)resolutions;
    return no_variable(instance, "fmi3GetShiftFraction", nvr);
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                  const fmi3Float64 intervals[]) {
    (void)vr; (void)intervals;
    return no_variable(instance, "fmi3SetIntervalDecimal", nvr);
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                   const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]) {
    (void)vr; (void)counters; (void)resolutions;
    return no_variable(instance, "fmi3SetIntervalFraction", nvr);
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                               const fmi3Float64 shifts[]) {
    (void)vr; (void)shifts;
    return no_variable(instance, "fmi3SetShiftDecimal", nvr);
}

fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]) {
    (void)vr; (void)counters; (void)resolutions;
    return no_variable(instance, "fmi3SetShiftFraction", nvr);
}

fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance) {
    return not_provided(instance, "fmi3EvaluateDiscreteStates", "this FMU has no clocks");
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime) {
    (void)clockReference; (void)activationTime;
    return not_provided(instance, "fmi3ActivateModelPartition", "this FMU has no Scheduled Execution");
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                    const fmi3Int32 orders[], fmi3Float64 values[], size_t nValues) {
    (void)vr; (void)nvr; (void)orders; (void)values; (void)nValues;
    return not_provided(instance, "fmi3GetOutputDerivatives", "maxOutputDerivativeOrder is 0");
}

fmi3Status fmi3EnterStepMode(fmi3Instance instance) {
    return not_provided(instance, "fmi3EnterStepMode", "this FMU has no event mode in Co-Simulation");
}

/* ---- Co-Simulation ------------------------------------------------------------------------ */
fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint, fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean *eventHandlingNeeded,
                      fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    Model *m = (Model *)instance;
    Status status;
    int was_over;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!m) return fmi3Error;
    if (m->mode != STEPPING)
        return (fmi3Status)misplaced(m, "fmi3DoStep", m->model_exchange ? "this instance is Model Exchange" :
                                     "allowed only after fmi3ExitInitializationMode");
    was_over = terminated(m);
    status = do_step(m, currentCommunicationPoint, communicationStepSize);
    if (status == STATUS_DISCARD && !was_over && terminated(m)) {
        /* The battery emptied in the step. FMI 2 says so with fmi2Discard and fmi2Terminated; FMI 3 has
         * terminateSimulation for it: the step is complete (the state at its end is the empty battery, the
         * distance where it emptied) and the flight is over. The log says when it emptied. */
        status = STATUS_OK;
        m->last_successful_time = currentCommunicationPoint + communicationStepSize;
    }
    if (eventHandlingNeeded) *eventHandlingNeeded = false;
    if (terminateSimulation) *terminateSimulation = terminated(m) != 0; /* an empty battery ends the flight */
    if (earlyReturn) *earlyReturn = false;
    if (lastSuccessfulTime) *lastSuccessfulTime = m->last_successful_time;
    return (fmi3Status)status;
}

/* ---- Model Exchange ----------------------------------------------------------------------- */
fmi3Status fmi3EnterEventMode(fmi3Instance instance) {
    Model *m = exchanging(instance, "fmi3EnterEventMode", CONTINUOUS_MODE, 0, 0);
    if (!m) return fmi3Error;
    m->mode = EVENT_MODE;
    return fmi3OK;
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation, fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged, fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime) {
    Model *m = exchanging(instance, "fmi3UpdateDiscreteStates", EVENT_MODE, 0, 0);
    int changed, over;
    if (!m) return fmi3Error;
    over = event_update(m, &changed);
    if (discreteStatesNeedUpdate) *discreteStatesNeedUpdate = false;
    if (terminateSimulation) *terminateSimulation = over != 0;
    if (nominalsOfContinuousStatesChanged) *nominalsOfContinuousStatesChanged = false;
    if (valuesOfContinuousStatesChanged) *valuesOfContinuousStatesChanged = changed != 0;
    if (nextEventTimeDefined) *nextEventTimeDefined = false;
    if (nextEventTime) *nextEventTime = 0.0;
    return fmi3OK;
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) {
    Model *m = exchanging(instance, "fmi3EnterContinuousTimeMode", EVENT_MODE, 0, 0);
    if (!m) return fmi3Error;
    m->mode = CONTINUOUS_MODE;
    return fmi3OK;
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation) {
    Model *m = exchanging(instance, "fmi3CompletedIntegratorStep", CONTINUOUS_MODE, 0, 0);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!m || !enterEventMode || !terminateSimulation) return fmi3Error;
    *enterEventMode = false; /* the events are state events: the indicators find them */
    *terminateSimulation = terminated(m) != 0;
    return fmi3OK;
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time) {
    Model *m = exchanging(instance, "fmi3SetTime", -1, 0, 0);
    if (!m) return fmi3Error;
    m->time = time;
    return fmi3OK;
}

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 x[], size_t nx) {
    Model *m = exchanging(instance, "fmi3SetContinuousStates", -1, nx, N_STATES);
    if (!m) return fmi3Error;
    set_states(m, x);
    return fmi3OK;
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 x[], size_t nx) {
    Model *m = exchanging(instance, "fmi3GetContinuousStates", -1, nx, N_STATES);
    if (!m) return fmi3Error;
    get_states(m, x);
    return fmi3OK;
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[], size_t nx) {
    Model *m = exchanging(instance, "fmi3GetNominalsOfContinuousStates", -1, nx, N_STATES);
    if (!m) return fmi3Error;
    state_nominals(m, nominals);
    return fmi3OK;
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives_[], size_t nx) {
    Model *m = exchanging(instance, "fmi3GetContinuousStateDerivatives", -1, nx, N_STATES);
    if (!m) return fmi3Error;
    return (fmi3Status)derivatives(m, derivatives_);
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[], size_t ni) {
    Model *m = exchanging(instance, "fmi3GetEventIndicators", -1, ni, N_EVENT_INDICATORS);
    if (!m) return fmi3Error;
    event_indicators(m, eventIndicators);
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *n) {
    if (!instance || !n) return fmi3Error;
    *n = N_STATES;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *n) {
    if (!instance || !n) return fmi3Error;
    *n = N_EVENT_INDICATORS;
    return fmi3OK;
}

/* ---- saved state -------------------------------------------------------------------------- */
fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *state) {
    if (!instance || !state) return fmi3Error;
    return (fmi3Status)save_state((Model *)instance, "fmi3GetFMUState", state, calloc);
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState state) {
    if (!instance || !state) return fmi3Error;
    restore_state((Model *)instance, state);
    return fmi3OK;
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *state) {
    if (!instance || !state) return fmi3Error;
    free(*state);
    *state = NULL;
    return fmi3OK;
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState state, size_t *size) {
    (void)state;
    if (!instance || !size) return fmi3Error;
    *size = serialized_size();
    return fmi3OK;
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState state, fmi3Byte serializedState[], size_t size) {
    Model *m = (Model *)instance;
    if (!m || !state) return fmi3Error;
    if (size < serialized_size()) return (fmi3Status)misplaced(m, "fmi3SerializeFMUState", "buffer too small");
    serialize((const Saved *)state, (unsigned char *)serializedState);
    return fmi3OK;
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState *state) {
    if (!instance || !state) return fmi3Error;
    return (fmi3Status)deserialized_state((Model *)instance, "fmi3DeserializeFMUState",
                                          (const unsigned char *)serializedState, size, state, calloc, free);
}
