/* FMI 2.0 co-simulation glue over model.c and policy.c: the native twin of fmu_src/MulticopterPropulsion.py.
 *
 * Generic FMI handling only: instances, modes, getting and setting by value reference, saved and
 * serialized states. What is checked and said, and what a step does, is policy.c's.
 *
 * Values, one flight state, and the rules of when to evaluate, as in the pythonfmu slave; the
 * variable table (variables.h) is generated from fmu_src/multicopter/interface.py. What differs is
 * what pythonfmu could not do: fmi2ExitInitializationMode returns fmi2Error for bad parameters,
 * fixed parameters refuse a change after initialization, and there is no Python. No global mutable
 * state: every instance is its own Model. */
#include <stdio.h>
#include <string.h>

#include "instance.h"

/* ---- instances ---------------------------------------------------------------------------- */
static void start_values(Model *m) {
    int i;
    memset(&m->s, 0, sizeof m->s);
    for (i = 0; i < N_VARIABLES; i++) m->s.values[i] = VARIABLES[i].start;
    m->spec_stale = m->dirty = 1;
    m->good = m->outputs_fresh = m->problems = 0;
    m->last_successful_time = 0.0;
    m->mode = INSTANTIATED;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    Model *m;
    int i;
    (void)fmuResourceLocation;
    (void)visible;
    if (!functions || !functions->allocateMemory || !functions->freeMemory) return NULL;
    if (fmuType != fmi2CoSimulation || !fmuGUID || strcmp(fmuGUID, INSTANTIATION_TOKEN) != 0) {
        if (functions->logger)
            functions->logger(functions->componentEnvironment, instanceName ? instanceName : "", fmi2Error,
                              "logStatusError", fmuType != fmi2CoSimulation ?
                              "this FMU supports co-simulation only" :
                              "the GUID does not match this FMU's modelDescription.xml");
        return NULL;
    }
    m = (Model *)functions->allocateMemory(1, sizeof(Model));
    if (!m) return NULL;
    memset(m, 0, sizeof *m);
    m->callbacks = *functions;
    strncpy(m->instance_name, instanceName ? instanceName : "", sizeof m->instance_name - 1);
    for (i = 0; i < N_CATEGORIES; i++) m->logging[i] = loggingOn != 0;
    start_values(m);
    return m;
}

void fmi2FreeInstance(fmi2Component c) {
    Model *m = (Model *)c;
    if (m) m->callbacks.freeMemory(m);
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
    Model *m = (Model *)c;
    size_t i;
    int k;
    if (!m) return fmi2Error;
    if (nCategories == 0) {
        for (k = 0; k < N_CATEGORIES; k++) m->logging[k] = loggingOn != 0;
        return fmi2OK;
    }
    for (i = 0; i < nCategories; i++) {
        for (k = 0; k < N_CATEGORIES && strcmp(categories[i], CATEGORIES[k]) != 0; k++) {}
        if (k == N_CATEGORIES) {
            m->logging[LOG_ERROR] = 1;
            log_message(m, fmi2Error, "fmi2SetDebugLogging: unknown log category %s: allowed logStatusWarning, "
                        "logStatusDiscard, logStatusError, logStatusFatal, logAll", categories[i]);
            return fmi2Error;
        }
        m->logging[k] = loggingOn != 0;
    }
    return fmi2OK;
}

static fmi2Status misplaced(Model *m, const char *call, const char *why) {
    log_message(m, fmi2Error, "%s: %s", call, why);
    return fmi2Error;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    Model *m = (Model *)c;
    (void)toleranceDefined; (void)tolerance; (void)stopTimeDefined; (void)stopTime;
    if (!m) return fmi2Error;
    if (m->mode != INSTANTIATED) return misplaced(m, "fmi2SetupExperiment", "allowed only after fmi2Instantiate");
    m->last_successful_time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    Model *m = (Model *)c;
    if (!m) return fmi2Error;
    if (m->mode != INSTANTIATED)
        return misplaced(m, "fmi2EnterInitializationMode", "allowed only after fmi2Instantiate");
    m->mode = INITIALIZATION;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Model *m = (Model *)c;
    if (!m) return fmi2Error;
    if (m->mode != INITIALIZATION)
        return misplaced(m, "fmi2ExitInitializationMode", "allowed only in initialization mode");
    m->mode = STEPPING;
    return initialize(m);
}

fmi2Status fmi2Terminate(fmi2Component c) {
    Model *m = (Model *)c;
    if (!m) return fmi2Error;
    m->mode = TERMINATED;
    return fmi2OK;
}

/* ---- values ------------------------------------------------------------------------------- */
static const Variable *lookup(Model *m, const char *call, fmi2ValueReference vr, VariableType type) {
    if (vr >= N_VARIABLES) {
        log_message(m, fmi2Error, "%s: no variable has value reference %u", call, (unsigned)vr);
        return NULL;
    }
    if (VARIABLES[vr].type != type) {
        log_message(m, fmi2Error, "%s: %s is not of that type", call, VARIABLES[vr].name);
        return NULL;
    }
    return &VARIABLES[vr];
}

static fmi2Status get(Model *m, const char *call, const fmi2ValueReference vr[], size_t n, VariableType type,
                      double *out) {
    size_t i;
    if (!m) return fmi2Error;
    for (i = 0; i < n; i++) {
        const Variable *v = lookup(m, call, vr[i], type);
        if (!v) return fmi2Error;
        if (v->causality == CAUSALITY_OUTPUT) {
            refresh_outputs(m);
            out[i] = m->outputs[vr[i]];
        } else {
            out[i] = m->s.values[vr[i]];
        }
    }
    return fmi2OK;
}

static fmi2Status set(Model *m, const char *call, fmi2ValueReference vr, VariableType type, double value) {
    const Variable *v = lookup(m, call, vr, type);
    if (!v) return fmi2Error;
    if (v->causality == CAUSALITY_OUTPUT) {
        log_message(m, fmi2Error, "%s: %s is an output: it cannot be set", call, v->name);
        return fmi2Error;
    }
    if (v->causality == CAUSALITY_PARAMETER && !v->tunable && m->mode != INSTANTIATED && m->mode != INITIALIZATION) {
        log_message(m, fmi2Error, "%s: %s is a fixed parameter: it can be set only before "
                    "fmi2ExitInitializationMode", call, v->name);
        return fmi2Error;
    }
    m->s.values[vr] = clamped_input(m, v, value);
    if (v->causality == CAUSALITY_PARAMETER) m->spec_stale = 1;
    m->dirty = 1;
    m->outputs_fresh = 0;
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    return get((Model *)c, "fmi2GetReal", vr, nvr, TYPE_REAL, value);
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    size_t i;
    for (i = 0; i < nvr; i++) {
        double x;
        fmi2Status status = get((Model *)c, "fmi2GetInteger", &vr[i], 1, TYPE_INTEGER, &x);
        if (status != fmi2OK) return status;
        value[i] = (fmi2Integer)x;
    }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    size_t i;
    for (i = 0; i < nvr; i++) {
        double x;
        fmi2Status status = get((Model *)c, "fmi2GetBoolean", &vr[i], 1, TYPE_BOOLEAN, &x);
        if (status != fmi2OK) return status;
        value[i] = x != 0 ? fmi2True : fmi2False;
    }
    return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    (void)value;
    if (!c) return fmi2Error;
    return nvr == 0 ? fmi2OK : (lookup((Model *)c, "fmi2GetString", vr[0], TYPE_STRING), fmi2Error);
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    size_t i;
    if (!c) return fmi2Error;
    for (i = 0; i < nvr; i++)
        if (set((Model *)c, "fmi2SetReal", vr[i], TYPE_REAL, value[i]) != fmi2OK) return fmi2Error;
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    size_t i;
    if (!c) return fmi2Error;
    for (i = 0; i < nvr; i++)
        if (set((Model *)c, "fmi2SetInteger", vr[i], TYPE_INTEGER, value[i]) != fmi2OK) return fmi2Error;
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    size_t i;
    if (!c) return fmi2Error;
    for (i = 0; i < nvr; i++)
        if (set((Model *)c, "fmi2SetBoolean", vr[i], TYPE_BOOLEAN, value[i] != 0) != fmi2OK) return fmi2Error;
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    (void)value;
    if (!c) return fmi2Error;
    return nvr == 0 ? fmi2OK : (lookup((Model *)c, "fmi2SetString", vr[0], TYPE_STRING), fmi2Error);
}

/* ---- stepping ----------------------------------------------------------------------------- */
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    Model *m = (Model *)c;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!m) return fmi2Error;
    if (m->mode != STEPPING) return misplaced(m, "fmi2DoStep", "allowed only after fmi2ExitInitializationMode");
    return step(m, currentCommunicationPoint, communicationStepSize);
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    return c ? misplaced((Model *)c, "fmi2CancelStep", "steps are never asynchronous") : fmi2Error;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)s; (void)value;
    return c ? misplaced((Model *)c, "fmi2GetStatus", "steps are never asynchronous") : fmi2Error;
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    Model *m = (Model *)c;
    if (!m) return fmi2Error;
    if (s != fmi2LastSuccessfulTime) return misplaced(m, "fmi2GetRealStatus", "only fmi2LastSuccessfulTime");
    *value = m->last_successful_time;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    (void)s; (void)value;
    return c ? misplaced((Model *)c, "fmi2GetIntegerStatus", "no integer status") : fmi2Error;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    Model *m = (Model *)c;
    if (!m) return fmi2Error;
    if (s != fmi2Terminated) return misplaced(m, "fmi2GetBooleanStatus", "only fmi2Terminated");
    *value = m->s.state.empty ? fmi2True : fmi2False; /* an empty battery ends the flight */
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)s; (void)value;
    return c ? misplaced((Model *)c, "fmi2GetStringStatus", "no string status") : fmi2Error;
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    return c ? misplaced((Model *)c, "fmi2SetRealInputDerivatives", "canInterpolateInputs is false") : fmi2Error;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    return c ? misplaced((Model *)c, "fmi2GetRealOutputDerivatives", "maxOutputDerivativeOrder is 0") : fmi2Error;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown; (void)dvKnown; (void)dvUnknown;
    return c ? misplaced((Model *)c, "fmi2GetDirectionalDerivative", "providesDirectionalDerivative is false")
             : fmi2Error;
}

/* ---- saved state -------------------------------------------------------------------------- */
static void restored(Model *m) {
    m->spec_stale = m->dirty = 1; /* as the slave: everything is evaluated again from the values */
    m->good = m->outputs_fresh = 0;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    Model *m = (Model *)c;
    Saved *saved;
    if (!m || !state) return fmi2Error;
    saved = *state ? (Saved *)*state : (Saved *)m->callbacks.allocateMemory(1, sizeof(Saved));
    if (!saved) return misplaced(m, "fmi2GetFMUstate", "out of memory");
    *saved = m->s;
    *state = saved;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    Model *m = (Model *)c;
    if (!m || !state) return fmi2Error;
    m->s = *(const Saved *)state;
    restored(m);
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    Model *m = (Model *)c;
    if (!m || !state) return fmi2Error;
    if (*state) m->callbacks.freeMemory(*state);
    *state = NULL;
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    (void)state;
    if (!c || !size) return fmi2Error;
    *size = sizeof(SerialHeader) + sizeof(Saved);
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte serializedState[], size_t size) {
    Model *m = (Model *)c;
    SerialHeader header;
    if (!m || !state) return fmi2Error;
    if (size < sizeof header + sizeof(Saved)) return misplaced(m, "fmi2SerializeFMUstate", "buffer too small");
    memset(&header, 0, sizeof header);
    memcpy(header.magic, SERIAL_MAGIC, sizeof SERIAL_MAGIC);
    header.size = sizeof(Saved);
    header.checksum = VARIABLES_CHECKSUM;
    memcpy(serializedState, &header, sizeof header);
    memcpy(serializedState + sizeof header, state, sizeof(Saved));
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *state) {
    Model *m = (Model *)c;
    SerialHeader header;
    Saved *saved;
    if (!m || !state) return fmi2Error;
    if (size != sizeof header + sizeof(Saved)) return misplaced(m, "fmi2DeSerializeFMUstate", "not a state of this FMU");
    memcpy(&header, serializedState, sizeof header);
    if (memcmp(header.magic, SERIAL_MAGIC, sizeof SERIAL_MAGIC) != 0 || header.size != sizeof(Saved)
        || header.checksum != VARIABLES_CHECKSUM)
        return misplaced(m, "fmi2DeSerializeFMUstate", "not a state of this FMU");
    saved = *state ? (Saved *)*state : (Saved *)m->callbacks.allocateMemory(1, sizeof(Saved));
    if (!saved) return misplaced(m, "fmi2DeSerializeFMUstate", "out of memory");
    memcpy(saved, serializedState + sizeof header, sizeof(Saved));
    *state = saved;
    return fmi2OK;
}
