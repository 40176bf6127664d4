/* FMI 2.0 co-simulation glue over model.c: the native twin of fmu_src/MulticopterPropulsion.py.
 *
 * Values, one flight state, and the rules of when to evaluate, as in the pythonfmu slave; the
 * variable table (variables.h) is generated from fmu_src/multicopter/interface.py. What differs is
 * what pythonfmu could not do: fmi2ExitInitializationMode returns fmi2Error for bad parameters,
 * fixed parameters refuse a change after initialization, and there is no Python. No global mutable
 * state: every instance is its own Model. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "fmi2Functions.h"
#include "model.h"
#include "variables.h"

#define MESSAGE_SIZE 2048
#define REFUSAL_SIZE 4096

typedef enum { INSTANTIATED, INITIALIZATION, STEPPING, TERMINATED } Mode;

enum { LOG_WARNING, LOG_DISCARD, LOG_ERROR, LOG_FATAL, LOG_ALL, N_CATEGORIES };
static const char *const CATEGORIES[N_CATEGORIES] = {"logStatusWarning", "logStatusDiscard", "logStatusError",
                                                     "logStatusFatal", "logAll"};

/* What a saved FMU state holds: the values and what evolves. */
typedef struct {
    double values[N_VARIABLES]; /* parameters and inputs, in the FMU's units (outputs unused) */
    FlightState state;
    char refusal[REFUSAL_SIZE]; /* why every step is refused; empty when none */
} Saved;

typedef struct {
    char magic[8];
    unsigned long size;
} SerialHeader;

static const char MAGIC[8] = "MCPSv1";

typedef struct {
    Saved s;
    Mode mode;
    fmi2CallbackFunctions callbacks;
    char instance_name[256];
    int logging[N_CATEGORIES];
    /* evaluation */
    int spec_stale;            /* a parameter changed since the spec was built */
    Propulsion spec;
    Derived derived;
    int dirty;                 /* a value changed since the operating point was evaluated */
    int good;                  /* good_* hold the spec and point at the last good values */
    Propulsion good_spec;
    Derived good_derived;
    OperatingPoint point;
    int problems;              /* how many problems the present values have; the first is kept */
    char problem[MESSAGE_SIZE];
    int outputs_fresh;         /* outputs[] holds the outputs at the present values and state */
    double outputs[N_VARIABLES];
    double last_successful_time;
} Model;

/* ---- logging ------------------------------------------------------------------------------ */
static int category_of(fmi2Status status) {
    switch (status) {
    case fmi2Warning: return LOG_WARNING;
    case fmi2Discard: return LOG_DISCARD;
    case fmi2Error: return LOG_ERROR;
    case fmi2Fatal: return LOG_FATAL;
    default: return LOG_ALL;
    }
}

static void log_message(Model *m, fmi2Status status, const char *format, ...) {
    char text[MESSAGE_SIZE], escaped[2 * MESSAGE_SIZE];
    int category = category_of(status);
    size_t i, j = 0;
    va_list args;
    if (!m->callbacks.logger || !(m->logging[category] || m->logging[LOG_ALL])) return;
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    /* the FMI logger takes a printf format: the message goes in as one, its % doubled */
    for (i = 0; text[i] && j + 2 < sizeof escaped; i++) {
        if (text[i] == '%') escaped[j++] = '%';
        escaped[j++] = text[i];
    }
    escaped[j] = '\0';
    m->callbacks.logger(m->callbacks.componentEnvironment, m->instance_name, status, CATEGORIES[category],
                        escaped);
}

/* Python's repr of a float: the shortest %.Ng that reads back the same, ".0" on integral values. */
static const char *repr(char *buffer, size_t size, double x) {
    int precision;
    if (x != x) return strncpy(buffer, "nan", size);
    if (isinf(x)) return strncpy(buffer, x > 0 ? "inf" : "-inf", size);
    for (precision = 15; precision < 17; precision++) {
        snprintf(buffer, size, "%.*g", precision, x);
        if (strtod(buffer, NULL) == x) break;
    }
    if (precision == 17) snprintf(buffer, size, "%.17g", x);
    if (!strpbrk(buffer, ".e")) strncat(buffer, ".0", size - strlen(buffer) - 1);
    return buffer;
}

/* Python's f"{x:g}", NaN without a sign */
static const char *g(char *buffer, size_t size, double x) {
    if (x != x) return strncpy(buffer, "nan", size);
    snprintf(buffer, size, "%g", x);
    return buffer;
}

/* A variable's value as the Python slave writes it: repr for Reals, digits for Integers. */
static const char *value_text(char *buffer, size_t size, const Variable *v, double x) {
    if (v->type == TYPE_INTEGER) {
        snprintf(buffer, size, "%d", (int)x);
        return buffer;
    }
    return repr(buffer, size, x);
}

/* interface.Variable.allowed(): "[0.01, 10] m" */
static void allowed(char *buffer, size_t size, const Variable *v) {
    char lo[64], hi[64];
    snprintf(buffer, size, "%s%s, %s%s%s", v->has_low && !v->low_open ? "[" : "(",
             v->has_low ? g(lo, sizeof lo, v->low) : "-inf", v->has_high ? g(hi, sizeof hi, v->high) : "inf",
             v->has_high && !v->high_open ? "]" : ")", v->unit_suffix);
}

/* interface.Variable.problem(): 1 and the message when the value is out of range */
static int range_problem(char *buffer, size_t size, const Variable *v, double x) {
    char value[64], range[160];
    if (v->type == TYPE_BOOLEAN) return 0;
    if (!(x != x || (v->has_low && (x < v->low || (v->low_open && x == v->low)))
          || (v->has_high && (x > v->high || (v->high_open && x == v->high)))))
        return 0;
    allowed(range, sizeof range, v);
    snprintf(buffer, size, "%s = %s%s is out of range: allowed %s", v->name, value_text(value, sizeof value, v, x),
             v->unit_suffix, range);
    return 1;
}

/* ---- evaluating (flight.checked_propulsion, flight.input_problems, the slave's _evaluate) ----- */
static void note_problem(Model *m, int log_all, const char *text) {
    if (m->problems++ == 0) {
        strncpy(m->problem, text, sizeof m->problem - 1);
        m->problem[sizeof m->problem - 1] = '\0';
    }
    if (log_all) {
        size_t used = strlen(m->s.refusal);
        log_message(m, fmi2Error, "%s", text);
        snprintf(m->s.refusal + used, sizeof m->s.refusal - used, "%s%s", m->problems == 1 ?
                 ", the parameters are not valid: " : "; ", text);
    }
}

static void build_spec(Model *m, int log_all) {
    char text[MESSAGE_SIZE], a[64], b[64], c[64];
    const double *v = m->s.values;
    int i;
    for (i = 0; i < FIRST_INPUT; i++)
        if (range_problem(text, sizeof text, &VARIABLES[i], v[i])) note_problem(m, log_all, text);
    if (m->problems) return;
    propulsion_from_values(v, &m->spec);
    m->derived = derived(&m->spec);
    if (!(m->derived.back_emf_constant > 0)) {
        snprintf(text, sizeof text, "motor.no_load_current = %s A with motor.resistance = %s Ohm leaves no "
                 "back-EMF: allowed no_load_current * resistance < motor.no_load_voltage = %s V",
                 repr(a, sizeof a, v[VR_MOTOR__NO_LOAD_CURRENT]), repr(b, sizeof b, v[VR_MOTOR__RESISTANCE]),
                 repr(c, sizeof c, v[VR_MOTOR__NO_LOAD_VOLTAGE]));
        note_problem(m, log_all, text);
    }
    if (!(m->derived.thrust_coefficient > 0)) {
        snprintf(text, sizeof text, "propeller.zero_lift_angle = %s rad leaves the blade no lift: allowed < "
                 "downwash_factor * atan(pitch / (pi * diameter))", repr(a, sizeof a, v[VR_PROPELLER__ZERO_LIFT_ANGLE]));
        note_problem(m, log_all, text);
    }
    if (v[VR_BATTERY__DISCHARGE_CURVE] != 0) { /* flight._curve_problems */
        double full = v[VR_BATTERY__CELL_FULL_VOLTAGE], expo = v[VR_BATTERY__CELL_EXPONENTIAL_VOLTAGE];
        double nom = v[VR_BATTERY__CELL_NOMINAL_VOLTAGE];
        if (!(full > expo && expo > nom)) {
            snprintf(text, sizeof text, "battery.cell_full_voltage = %s V, battery.cell_exponential_voltage = %s V, "
                     "battery.cell_nominal_voltage = %s V are out of order: allowed V_full > V_exp > V_nom > 0",
                     repr(a, sizeof a, full), repr(b, sizeof b, expo), repr(c, sizeof c, nom));
            note_problem(m, log_all, text);
        }
        if (!(v[VR_BATTERY__CELL_EXPONENTIAL_CHARGE] < v[VR_BATTERY__CELL_NOMINAL_CHARGE])) {
            snprintf(text, sizeof text, "battery.cell_exponential_charge = %s, battery.cell_nominal_charge = %s are "
                     "out of order: allowed 0 < f_exp < f_nom < 1", repr(a, sizeof a, v[VR_BATTERY__CELL_EXPONENTIAL_CHARGE]),
                     repr(b, sizeof b, v[VR_BATTERY__CELL_NOMINAL_CHARGE]));
            note_problem(m, log_all, text);
        }
    }
    m->spec_stale = m->problems > 0;
}

/* flight.point_problem: 1 and the message when a field of the operating point is not finite */
static int point_problem(char *buffer, size_t size, const OperatingPoint *p, const double *values) {
    const double *field = (const double *)p;
    char names[512] = "", a[64], b[64], c[64];
    int i;
    for (i = 0; i < OPERATING_POINT_FIELDS; i++)
        if (!isfinite(field[i])) {
            if (names[0]) strncat(names, ", ", sizeof names - strlen(names) - 1);
            strncat(names, OPERATING_POINT_NAMES[i], sizeof names - strlen(names) - 1);
        }
    if (!names[0]) return 0;
    snprintf(buffer, size, "the operating point is not finite (%s) at weight = %s N, pitch = %s rad, throttle = "
             "%s: the parameters are beyond what the model can evaluate", names,
             repr(a, sizeof a, values[VR_WEIGHT]), repr(b, sizeof b, values[VR_PITCH]),
             repr(c, sizeof c, values[VR_THROTTLE]));
    return 1;
}

static void evaluate(Model *m, int log_all) {
    char text[MESSAGE_SIZE], a[64], b[64];
    const double *v = m->s.values;
    OperatingPoint point;
    Inputs inputs;
    int i;
    m->dirty = 0;
    m->problems = 0;
    if (m->spec_stale) build_spec(m, log_all);
    for (i = FIRST_INPUT; i < FIRST_OUTPUT; i++)
        if (range_problem(text, sizeof text, &VARIABLES[i], v[i])) note_problem(m, log_all, text);
    if (m->problems) return;
    inputs.trim = v[VR_TRIM] != 0;
    inputs.throttle = v[VR_THROTTLE];
    inputs.weight = v[VR_WEIGHT];
    inputs.pitch = v[VR_PITCH];
    inputs.climb_rate = v[VR_CLIMB_RATE];
    inputs.head_wind = v[VR_HEAD_WIND];
    point = operating_point(&m->spec, &m->derived, &m->s.state, &inputs);
    if (point_problem(text, sizeof text, &point, v)) {
        note_problem(m, log_all, text);
        return;
    }
    if (point.throttle_saturated != 0 && !m->s.state.saturated)
        log_message(m, fmi2Warning, "trim needs a duty cycle above 1 for weight = %s N at pitch = %s rad: duty "
                    "cycle 1 applied, thrust %.4g N falls short", g(a, sizeof a, v[VR_WEIGHT]),
                    g(b, sizeof b, v[VR_PITCH]), point.total_thrust);
    m->s.state.saturated = point.throttle_saturated != 0;
    m->good = 1;
    m->good_spec = m->spec;
    m->good_derived = m->derived;
    m->point = point;
}

/* flight.outputs, in the FMU's units */
static void refresh_outputs(Model *m) {
    FlightOutputs flight;
    int i;
    if (m->outputs_fresh) return;
    if (m->dirty && !m->s.refusal[0]) evaluate(m, 0);
    memset(m->outputs, 0, sizeof m->outputs);
    m->outputs_fresh = 1;
    if (!m->good) return; /* parameters never valid: nothing to report but zeros */
    flight = flight_outputs(&m->good_spec, &m->s.state, &m->point);
    for (i = FIRST_OUTPUT; i < N_VARIABLES; i++) {
        const Variable *v = &VARIABLES[i];
        const char *source = v->source == SOURCE_POINT ? (const char *)&m->point : (const char *)&flight;
        double x = *(const double *)(source + v->offset);
        m->outputs[i] = v->type == TYPE_BOOLEAN ? (x != 0) : x / v->to_si;
    }
}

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
    m->s.refusal[0] = '\0';
    evaluate(m, 1);
    m->outputs_fresh = 0;
    if (m->problems) {
        m->good = 0;
        return fmi2Error;
    }
    {
        int saturated = m->s.state.saturated;
        m->s.state = initial_state(&m->spec);
        m->s.state.saturated = saturated;
    }
    return fmi2OK;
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
    if (v->clamped && value == value) {
        double clamped = value < v->low ? v->low : (value > v->high ? v->high : value);
        if (clamped != value) {
            char a[64], range[160], b[64];
            allowed(range, sizeof range, v);
            log_message(m, fmi2Warning, "%s = %s%s is out of range %s: clamped to %s", v->name,
                        repr(a, sizeof a, value), v->unit_suffix, range, g(b, sizeof b, clamped));
            value = clamped;
        }
    }
    m->s.values[vr] = value;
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
    char t[64]; /* the time as messages give it, formatted only for one */
    StepEvents events;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!m) return fmi2Error;
    if (m->mode != STEPPING) return misplaced(m, "fmi2DoStep", "allowed only after fmi2ExitInitializationMode");
    m->outputs_fresh = 0;
    if (m->s.refusal[0]) {
        log_message(m, fmi2Error, "at t = %s s: step refused%s", g(t, sizeof t, currentCommunicationPoint),
                    m->s.refusal);
        return fmi2Error;
    }
    if (!(communicationStepSize > 0)) {
        log_message(m, fmi2Error, "at t = %s s: communicationStepSize = %g s: allowed > 0",
                    g(t, sizeof t, currentCommunicationPoint), communicationStepSize);
        return fmi2Error;
    }
    if (m->s.state.empty) {
        log_message(m, fmi2Discard, "at t = %s s: the battery is empty; step refused",
                    g(t, sizeof t, currentCommunicationPoint));
        return fmi2Discard;
    }
    if (m->dirty) evaluate(m, 0);
    if (m->problems) {
        log_message(m, fmi2Discard, "at t = %s s: %s; step refused", g(t, sizeof t, currentCommunicationPoint),
                    m->problem);
        return fmi2Discard;
    }
    events = advance(&m->good_spec, &m->s.state, &m->point, communicationStepSize, currentCommunicationPoint);
    if (m->good_spec.discharge_curve != 0) m->dirty = 1; /* the battery voltage follows the charge */
    if (!isnan(events.empty_at)) {
        m->last_successful_time = events.empty_at;
        log_message(m, fmi2Discard, "battery empty at t = %.6g s (battery current %.4g A): step stopped there",
                    events.empty_at, m->point.battery_current);
        return fmi2Discard;
    }
    m->last_successful_time = currentCommunicationPoint + communicationStepSize;
    if (!isnan(events.reserve_at)) log_message(m, fmi2Warning, "reserve reached at t = %.6g s", events.reserve_at);
    return fmi2OK;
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
    memcpy(header.magic, MAGIC, sizeof header.magic);
    header.size = sizeof(Saved);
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
    if (memcmp(header.magic, MAGIC, sizeof header.magic) != 0 || header.size != sizeof(Saved))
        return misplaced(m, "fmi2DeSerializeFMUstate", "not a state of this FMU");
    saved = *state ? (Saved *)*state : (Saved *)m->callbacks.allocateMemory(1, sizeof(Saved));
    if (!saved) return misplaced(m, "fmi2DeSerializeFMUstate", "out of memory");
    memcpy(saved, serializedState + sizeof header, sizeof(Saved));
    *state = saved;
    return fmi2OK;
}
