/* FMI 2.0 co-simulation glue of the small FMUs of the closed-loop example: instances, values by value
 * reference, steps, saved states. Parameters and inputs outside their range are refused with a message
 * that names the variable, its value and the range. No globals: every instance is its own struct. */
#include <stdio.h>
#include <string.h>

#include "fmi2Functions.h"
#include "small.h"

typedef struct {
    double v[N_VALUES];
    double time;
    int initialized;
    fmi2CallbackFunctions callbacks;
    char name[128];
    int logging;
} Instance;

static void say(Instance *m, fmi2Status status, const char *text) {
    if (m->callbacks.logger && (m->logging || status > fmi2Warning))
        m->callbacks.logger(m->callbacks.componentEnvironment, m->name, status,
                            status == fmi2Warning ? "logStatusWarning" : "logStatusError", "%s", text);
}

static void start(Instance *m) {
    int i;
    for (i = 0; i < N_VALUES; i++) m->v[i] = VARIABLES[i].start;
    m->time = 0.0;
    m->initialized = 0;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    Instance *m;
    (void)fmuResourceLocation; (void)visible;
    if (!functions || !functions->allocateMemory || fmuType != fmi2CoSimulation || !fmuGUID
        || strcmp(fmuGUID, INSTANTIATION_TOKEN) != 0)
        return NULL;
    m = (Instance *)functions->allocateMemory(1, sizeof(Instance));
    if (!m) return NULL;
    m->callbacks = *functions;
    strncpy(m->name, instanceName ? instanceName : "", sizeof m->name - 1);
    m->logging = loggingOn != 0;
    start(m);
    return m;
}

void fmi2FreeInstance(fmi2Component c) {
    Instance *m = (Instance *)c;
    if (m) m->callbacks.freeMemory(m);
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t n, const fmi2String categories[]) {
    (void)n; (void)categories;
    if (!c) return fmi2Error;
    ((Instance *)c)->logging = loggingOn != 0;
    return fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    (void)toleranceDefined; (void)tolerance; (void)stopTimeDefined; (void)stopTime;
    if (!c) return fmi2Error;
    ((Instance *)c)->time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return c ? fmi2OK : fmi2Error; }

/* 1 and a message when a parameter or input is out of its range */
static int out_of_range(Instance *m, Role role) {
    char text[512];
    int i, bad = 0;
    for (i = 0; i < N_VALUES; i++) {
        const Variable *v = &VARIABLES[i];
        double x = m->v[i];
        if (v->role != role || v->kind != REAL) continue;
        if (x != x || x < v->low || x > v->high) {
            snprintf(text, sizeof text, "%s = %g %s is out of range: allowed [%g, %g] %s", v->name, x, v->unit,
                     v->low, v->high, v->unit);
            say(m, fmi2Error, text);
            bad = 1;
        }
    }
    return bad;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Instance *m = (Instance *)c;
    if (!m) return fmi2Error;
    if (out_of_range(m, PARAMETER)) return fmi2Error;
    m->initialized = 1;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) { return c ? fmi2OK : fmi2Error; }

fmi2Status fmi2Reset(fmi2Component c) {
    if (!c) return fmi2Error;
    start((Instance *)c);
    return fmi2OK;
}

static int known(Instance *m, fmi2ValueReference vr, Kind kind) {
    char text[160];
    if (vr < N_VALUES && VARIABLES[vr].kind == kind) return 1;
    snprintf(text, sizeof text, "no variable of that type has value reference %u", (unsigned)vr);
    say(m, fmi2Error, text);
    return 0;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {
    Instance *m = (Instance *)c;
    size_t i;
    if (!m) return fmi2Error;
    model_outputs(m->v, m->time); /* outputs follow the inputs at once (direct feedthrough) */
    for (i = 0; i < n; i++) {
        if (!known(m, vr[i], REAL)) return fmi2Error;
        value[i] = m->v[vr[i]];
    }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean value[]) {
    Instance *m = (Instance *)c;
    size_t i;
    if (!m) return fmi2Error;
    model_outputs(m->v, m->time);
    for (i = 0; i < n; i++) {
        if (!known(m, vr[i], BOOLEAN)) return fmi2Error;
        value[i] = m->v[vr[i]] != 0;
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real value[]) {
    Instance *m = (Instance *)c;
    size_t i;
    if (!m) return fmi2Error;
    for (i = 0; i < n; i++) {
        if (!known(m, vr[i], REAL)) return fmi2Error;
        if (VARIABLES[vr[i]].role == OUTPUT || VARIABLES[vr[i]].role == LOCAL
            || (VARIABLES[vr[i]].role == PARAMETER && m->initialized)) {
            char text[200];
            snprintf(text, sizeof text, "%s cannot be set now", VARIABLES[vr[i]].name);
            say(m, fmi2Error, text);
            return fmi2Error;
        }
        m->v[vr[i]] = value[i];
    }
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean value[]) {
    Instance *m = (Instance *)c;
    (void)value;
    if (!m) return fmi2Error;
    return n == 0 ? fmi2OK : (known(m, vr[0], BOOLEAN), say(m, fmi2Error, "no Boolean can be set"), fmi2Error);
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer value[]) {
    (void)vr; (void)value;
    return c && n == 0 ? fmi2OK : fmi2Error;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer value[]) {
    (void)vr; (void)value;
    return c && n == 0 ? fmi2OK : fmi2Error;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String value[]) {
    (void)vr; (void)value;
    return c && n == 0 ? fmi2OK : fmi2Error;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String value[]) {
    (void)vr; (void)value;
    return c && n == 0 ? fmi2OK : fmi2Error;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    Instance *m = (Instance *)c;
    char why[512];
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!m || !m->initialized) return fmi2Error;
    if (!(h > 0)) {
        say(m, fmi2Error, "communicationStepSize: allowed > 0");
        return fmi2Error;
    }
    if (out_of_range(m, INPUT)) return fmi2Discard;
    if (model_step(m->v, t, h, why, sizeof why)) {
        say(m, fmi2Discard, why);
        return fmi2Discard;
    }
    m->time = t + h;
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c) { (void)c; return fmi2Error; }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)c; (void)s; (void)value; return fmi2Error;
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    if (!c || s != fmi2LastSuccessfulTime) return fmi2Error;
    *value = ((Instance *)c)->time;
    return fmi2OK;
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    (void)c; (void)s; (void)value; return fmi2Error;
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    if (!c || s != fmi2Terminated) return fmi2Error;
    *value = fmi2False;
    return fmi2OK;
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)c; (void)s; (void)value; return fmi2Error;
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    (void)c; (void)vr; (void)n; (void)order; (void)value; return fmi2Error;
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                        const fmi2Integer order[], fmi2Real value[]) {
    (void)c; (void)vr; (void)n; (void)order; (void)value; return fmi2Error;
}
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference k[], size_t nk, const fmi2Real dk[], fmi2Real du[]) {
    (void)c; (void)u; (void)nu; (void)k; (void)nk; (void)dk; (void)du; return fmi2Error;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    Instance *m = (Instance *)c, *saved;
    if (!m || !state) return fmi2Error;
    saved = *state ? (Instance *)*state : (Instance *)m->callbacks.allocateMemory(1, sizeof(Instance));
    if (!saved) return fmi2Error;
    *saved = *m;
    *state = saved;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    Instance *m = (Instance *)c;
    if (!m || !state) return fmi2Error;
    memcpy(m->v, ((Instance *)state)->v, sizeof m->v);
    m->time = ((Instance *)state)->time;
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    Instance *m = (Instance *)c;
    if (!m || !state) return fmi2Error;
    if (*state) m->callbacks.freeMemory(*state);
    *state = NULL;
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    (void)c; (void)state; (void)size; return fmi2Error;
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte s[], size_t size) {
    (void)c; (void)state; (void)s; (void)size; return fmi2Error;
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte s[], size_t size, fmi2FMUstate *state) {
    (void)c; (void)s; (void)size; (void)state; return fmi2Error;
}
