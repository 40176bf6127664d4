/* FMI 2.0 glue of every native FMU, Co-Simulation and (where the FMU's config.h has MODEL_EXCHANGE) Model
 * Exchange in one binary, over the FMU's policy (instance.h). It knows no model: each FMU's folder of fmu_src brings
 * its config.h and policy, its build the variable table.
 *
 * FMI 2 handling only: instances with the host's callbacks, modes, the calls by value reference, saved
 * and serialized states; what both standards' glue does alike is glue.c's, and what is checked and said,
 * what a step does and what the derivatives and events are is the model's policy. What differs from the
 * propulsion's pythonfmu slave is what pythonfmu could not do: fmi2ExitInitializationMode returns fmi2Error for bad
 * parameters, fixed parameters refuse a change after initialization, Model Exchange, and there is no Python.
 * One piece: one standard's glue, every call of it in one file, as the Reference FMUs keep theirs. */
#include <stdio.h>
#include <string.h>

#include "fmi2Functions.h"
#include "instance.h"

/* A Model and the host's callbacks; the Model first, so that a Model * is the instance. */
typedef struct {
    Model model;
    fmi2CallbackFunctions callbacks;
} Instance;

/* the FMI 2 logger takes a printf format: the message goes in as one, its % doubled */
static void emit(const Model *m, Status status, const char *category, const char *text) {
    const Instance *instance = (const Instance *)m;
    char escaped[2 * MESSAGE_SIZE];
    size_t i, j = 0;
    if (!instance->callbacks.logger) return;
    for (i = 0; text[i] && j + 2 < sizeof escaped; i++) {
        if (text[i] == '%') escaped[j++] = '%';
        escaped[j++] = text[i];
    }
    escaped[j] = '\0';
    instance->callbacks.logger(instance->callbacks.componentEnvironment, m->instance_name, (fmi2Status)status,
                               category, escaped);
}

/* ---- instances ---------------------------------------------------------------------------- */
fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    Instance *instance;
    (void)fmuResourceLocation;
    (void)visible;
    if (!functions || !functions->allocateMemory || !functions->freeMemory) return NULL;
    if ((fmuType != fmi2CoSimulation && !(MODEL_EXCHANGE && fmuType == fmi2ModelExchange)) || !fmuGUID
        || strcmp(fmuGUID, INSTANTIATION_TOKEN) != 0) {
        if (functions->logger)
            functions->logger(functions->componentEnvironment, instanceName ? instanceName : "", fmi2Error,
                              "logStatusError", fmuGUID && strcmp(fmuGUID, INSTANTIATION_TOKEN) == 0 ?
                              (MODEL_EXCHANGE ? "fmuType: allowed fmi2ModelExchange or fmi2CoSimulation" :
                               "fmuType: allowed fmi2CoSimulation (this FMU has no Model Exchange)") :
                              "the GUID does not match this FMU's modelDescription.xml");
        return NULL;
    }
    instance = (Instance *)functions->allocateMemory(1, sizeof(Instance));
    if (!instance) return NULL;
    init_instance(&instance->model, instanceName, fmuType == fmi2ModelExchange, loggingOn, emit);
    instance->callbacks = *functions;
    return instance;
}

void fmi2FreeInstance(fmi2Component c) {
    Instance *instance = (Instance *)c;
    if (instance) instance->callbacks.freeMemory(instance);
}

fmi2Status fmi2Reset(fmi2Component c) {
    Model *m = (Model *)c;
    if (!m) return fmi2Error;
    start_values(m);
    return fmi2OK;
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    if (!c) return fmi2Error;
    return (fmi2Status)set_debug_logging((Model *)c, "fmi2SetDebugLogging", loggingOn, nCategories, categories);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    Model *m = (Model *)c;
    (void)toleranceDefined; (void)tolerance; (void)stopTimeDefined; (void)stopTime;
    if (!m) return fmi2Error;
    if (m->mode != INSTANTIATED)
        return (fmi2Status)misplaced(m, "fmi2SetupExperiment", "allowed only after fmi2Instantiate");
    m->last_successful_time = m->time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    Model *m = (Model *)c;
    if (!m) return fmi2Error;
    if (m->mode != INSTANTIATED)
        return (fmi2Status)misplaced(m, "fmi2EnterInitializationMode", "allowed only after fmi2Instantiate");
    m->mode = INITIALIZATION;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Model *m = (Model *)c;
    if (!m) return fmi2Error;
    if (m->mode != INITIALIZATION)
        return (fmi2Status)misplaced(m, "fmi2ExitInitializationMode", "allowed only in initialization mode");
    return (fmi2Status)exit_initialization(m);
}

fmi2Status fmi2Terminate(fmi2Component c) {
    Model *m = (Model *)c;
    if (!m) return fmi2Error;
    m->mode = TERMINATED;
    return fmi2OK;
}

/* ---- values ------------------------------------------------------------------------------- */
static fmi2Status get(fmi2Component c, const char *call, const fmi2ValueReference vr[], size_t n,
                      VariableType type, double *out) {
    size_t i;
    if (!c) return fmi2Error;
    for (i = 0; i < n; i++)
        if (get_value((Model *)c, call, vr[i], type, &out[i]) != STATUS_OK) return fmi2Error;
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    return get(c, "fmi2GetReal", vr, nvr, TYPE_REAL, value);
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    size_t i;
    for (i = 0; i < nvr; i++) {
        double x;
        if (get(c, "fmi2GetInteger", &vr[i], 1, TYPE_INTEGER, &x) != fmi2OK) return fmi2Error;
        value[i] = (fmi2Integer)x;
    }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    size_t i;
    for (i = 0; i < nvr; i++) {
        double x;
        if (get(c, "fmi2GetBoolean", &vr[i], 1, TYPE_BOOLEAN, &x) != fmi2OK) return fmi2Error;
        value[i] = x != 0 ? fmi2True : fmi2False;
    }
    return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    (void)value;
    if (!c) return fmi2Error;
    return nvr == 0 ? fmi2OK : (lookup((Model *)c, "fmi2GetString", vr[0], TYPE_STRING), fmi2Error);
}

static fmi2Status set(fmi2Component c, const char *call, const fmi2ValueReference vr[], size_t n,
                      VariableType type, const double *values) {
    size_t i;
    if (!c) return fmi2Error;
    for (i = 0; i < n; i++)
        if (set_value((Model *)c, call, vr[i], type, values[i]) != STATUS_OK) return fmi2Error;
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    return set(c, "fmi2SetReal", vr, nvr, TYPE_REAL, value);
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    size_t i;
    for (i = 0; i < nvr; i++) {
        double x = value[i];
        if (set(c, "fmi2SetInteger", &vr[i], 1, TYPE_INTEGER, &x) != fmi2OK) return fmi2Error;
    }
    return c ? fmi2OK : fmi2Error;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    size_t i;
    for (i = 0; i < nvr; i++) {
        double x = value[i] != 0;
        if (set(c, "fmi2SetBoolean", &vr[i], 1, TYPE_BOOLEAN, &x) != fmi2OK) return fmi2Error;
    }
    return c ? fmi2OK : fmi2Error;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    (void)value;
    if (!c) return fmi2Error;
    return nvr == 0 ? fmi2OK : (lookup((Model *)c, "fmi2SetString", vr[0], TYPE_STRING), fmi2Error);
}

/* ---- Co-Simulation ------------------------------------------------------------------------ */
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    Model *m = (Model *)c;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!m) return fmi2Error;
    if (m->mode != STEPPING)
        return (fmi2Status)misplaced(m, "fmi2DoStep", m->model_exchange ? "this instance is Model Exchange" :
                                     "allowed only after fmi2ExitInitializationMode");
    return (fmi2Status)do_step(m, currentCommunicationPoint, communicationStepSize);
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    return c ? (fmi2Status)misplaced((Model *)c, "fmi2CancelStep", "steps are never asynchronous") : fmi2Error;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)s; (void)value;
    return c ? (fmi2Status)misplaced((Model *)c, "fmi2GetStatus", "steps are never asynchronous") : fmi2Error;
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    Model *m = (Model *)c;
    if (!m) return fmi2Error;
    if (s != fmi2LastSuccessfulTime)
        return (fmi2Status)misplaced(m, "fmi2GetRealStatus", "only fmi2LastSuccessfulTime");
    *value = m->last_successful_time;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    (void)s; (void)value;
    return c ? (fmi2Status)misplaced((Model *)c, "fmi2GetIntegerStatus", "no integer status") : fmi2Error;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    Model *m = (Model *)c;
    if (!m) return fmi2Error;
    if (s != fmi2Terminated) return (fmi2Status)misplaced(m, "fmi2GetBooleanStatus", "only fmi2Terminated");
    *value = terminated(m) ? fmi2True : fmi2False;
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)s; (void)value;
    return c ? (fmi2Status)misplaced((Model *)c, "fmi2GetStringStatus", "no string status") : fmi2Error;
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    return c ? (fmi2Status)misplaced((Model *)c, "fmi2SetRealInputDerivatives", "canInterpolateInputs is false")
             : fmi2Error;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    return c ? (fmi2Status)misplaced((Model *)c, "fmi2GetRealOutputDerivatives", "maxOutputDerivativeOrder is 0")
             : fmi2Error;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown; (void)dvKnown; (void)dvUnknown;
    return c ? (fmi2Status)misplaced((Model *)c, "fmi2GetDirectionalDerivative",
                                     "providesDirectionalDerivative is false") : fmi2Error;
}

/* ---- Model Exchange ----------------------------------------------------------------------- */
fmi2Status fmi2EnterEventMode(fmi2Component c) {
    Model *m = exchanging(c, "fmi2EnterEventMode", CONTINUOUS_MODE, 0, 0);
    if (!m) return fmi2Error;
    m->mode = EVENT_MODE;
    return fmi2OK;
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    Model *m = exchanging(c, "fmi2NewDiscreteStates", EVENT_MODE, 0, 0);
    int changed;
    if (!m || !info) return fmi2Error;
    info->terminateSimulation = event_update(m, &changed) ? fmi2True : fmi2False;
    info->newDiscreteStatesNeeded = fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = changed ? fmi2True : fmi2False;
    info->nextEventTimeDefined = fmi2False;
    info->nextEventTime = 0.0;
    return fmi2OK;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
    Model *m = exchanging(c, "fmi2EnterContinuousTimeMode", EVENT_MODE, 0, 0);
    if (!m) return fmi2Error;
    m->mode = CONTINUOUS_MODE;
    return fmi2OK;
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation) {
    Model *m = exchanging(c, "fmi2CompletedIntegratorStep", CONTINUOUS_MODE, 0, 0);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!m || !enterEventMode || !terminateSimulation) return fmi2Error;
    *enterEventMode = fmi2False; /* the events are state events: the indicators find them */
    *terminateSimulation = terminated(m) ? fmi2True : fmi2False;
    return fmi2OK;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
    Model *m = exchanging(c, "fmi2SetTime", -1, 0, 0);
    if (!m) return fmi2Error;
    m->time = time;
    return fmi2OK;
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
    Model *m = exchanging(c, "fmi2SetContinuousStates", -1, nx, N_STATES);
    if (!m) return fmi2Error;
    set_states(m, x);
    return fmi2OK;
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    Model *m = exchanging(c, "fmi2GetContinuousStates", -1, nx, N_STATES);
    if (!m) return fmi2Error;
    get_states(m, x);
    return fmi2OK;
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx) {
    Model *m = exchanging(c, "fmi2GetNominalsOfContinuousStates", -1, nx, N_STATES);
    if (!m) return fmi2Error;
    state_nominals(m, x_nominal);
    return fmi2OK;
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives_[], size_t nx) {
    Model *m = exchanging(c, "fmi2GetDerivatives", -1, nx, N_STATES);
    if (!m) return fmi2Error;
    return (fmi2Status)derivatives(m, derivatives_);
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[], size_t ni) {
    Model *m = exchanging(c, "fmi2GetEventIndicators", -1, ni, N_EVENT_INDICATORS);
    if (!m) return fmi2Error;
    event_indicators(m, eventIndicators);
    return fmi2OK;
}

/* ---- saved state -------------------------------------------------------------------------- */
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    Instance *instance = (Instance *)c;
    if (!instance || !state) return fmi2Error;
    return (fmi2Status)save_state(&instance->model, "fmi2GetFMUstate", state, instance->callbacks.allocateMemory);
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    if (!c || !state) return fmi2Error;
    restore_state((Model *)c, state);
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    Instance *instance = (Instance *)c;
    if (!instance || !state) return fmi2Error;
    if (*state) instance->callbacks.freeMemory(*state);
    *state = NULL;
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    (void)state;
    if (!c || !size) return fmi2Error;
    *size = serialized_size();
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte serializedState[], size_t size) {
    Model *m = (Model *)c;
    if (!m || !state) return fmi2Error;
    if (size < serialized_size()) return (fmi2Status)misplaced(m, "fmi2SerializeFMUstate", "buffer too small");
    serialize((const Saved *)state, (unsigned char *)serializedState);
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *state) {
    Instance *instance = (Instance *)c;
    if (!instance || !state) return fmi2Error;
    return (fmi2Status)deserialized_state(&instance->model, "fmi2DeSerializeFMUstate",
                                          (const unsigned char *)serializedState, size, state,
                                          instance->callbacks.allocateMemory, instance->callbacks.freeMemory);
}
