/* What the FMI 2 glue (fmi2.c) and the FMI 3 glue (fmi3.c) do alike, for every native FMU: an instance's start,
 * getting and setting values by value reference, logging and its categories, a variable's range and the message
 * when a value is outside it, saved and serialized states. Each call's name (fmi2SetReal, fmi3SetFloat64, ...)
 * comes in, so that messages name the call the host made. The words are messages.py's (messages.h, generated).
 * One piece: everything of the glue that is not one standard's. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "instance.h"
#include "messages.h"

const char *const CATEGORIES[N_CATEGORIES] = {LOG_CATEGORY_NAMES}; /* variables.h, from the modelDescription's */

/* ---- logging ------------------------------------------------------------------------------ */
static int category_of(Status status) {
    switch (status) {
    case STATUS_WARNING: return LOG_WARNING;
    case STATUS_DISCARD: return LOG_DISCARD;
    case STATUS_ERROR: return LOG_ERROR;
    case STATUS_FATAL: return LOG_FATAL;
    default: return LOG_ALL;
    }
}

void log_message(Model *m, Status status, const char *format, ...) {
    char text[MESSAGE_SIZE];
    int category = category_of(status);
    va_list args;
    if (!m->emit || !(m->logging[category] || m->logging[LOG_ALL])) return;
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    m->emit(m, status, CATEGORIES[category], text);
}

/* Python's repr of a float: the fewest significant digits that read back the same, in fixed notation for
 * decimal exponents -4 to 15 (".0" on integral values), else as 5e-324 or 1e+16. */
const char *repr(char *buffer, size_t size, double x) {
    char digits[64];
    int precision, exponent;
    if (x != x) return strncpy(buffer, "nan", size);
    if (isinf(x)) return strncpy(buffer, x > 0 ? "inf" : "-inf", size);
    for (precision = 1; precision < 17; precision++) {
        snprintf(digits, sizeof digits, "%.*e", precision - 1, x);
        if (strtod(digits, NULL) == x) break;
    }
    snprintf(digits, sizeof digits, "%.*e", precision - 1, x);
    exponent = atoi(strchr(digits, 'e') + 1);
    if (exponent < -4 || exponent >= 16) return strncpy(buffer, digits, size);
    snprintf(buffer, size, "%.*f", precision - 1 - exponent > 0 ? precision - 1 - exponent : 0, x);
    if (!strchr(buffer, '.')) strncat(buffer, ".0", size - strlen(buffer) - 1);
    return buffer;
}

/* Python's f"{x:g}", NaN without a sign */
const char *g(char *buffer, size_t size, double x) {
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

/* interface.Variable.allowed(): "[0.01, 10] m", or "0 or [1e-06, 1]" */
void allowed(char *buffer, size_t size, const Variable *v) {
    char lo[64], hi[64];
    if (v->least_nonzero > 0) {
        snprintf(buffer, size, "0 or [%s, %s]%s", g(lo, sizeof lo, v->least_nonzero), g(hi, sizeof hi, v->high),
                 v->unit_suffix);
        return;
    }
    snprintf(buffer, size, "%s%s, %s%s%s", v->has_low && !v->low_open ? "[" : "(",
             v->has_low ? g(lo, sizeof lo, v->low) : "-inf", v->has_high ? g(hi, sizeof hi, v->high) : "inf",
             v->has_high && !v->high_open ? "]" : ")", v->unit_suffix);
}

/* interface.Variable.problem(): 1 and the message when the value is out of range */
int range_problem(char *buffer, size_t size, const Variable *v, double x) {
    char value[64], range[160];
    if (!outside_range(v, x)) return 0;
    allowed(range, sizeof range, v);
    snprintf(buffer, size, MSG_OUT_OF_RANGE, v->name, value_text(value, sizeof value, v, x), v->unit_suffix, range);
    return 1;
}

/* an input the FMU clamps into its range, with a warning (the slave's _set) */
double clamped_input(Model *m, const Variable *v, double value) {
    double clamped;
    char a[64], range[160], b[64];
    if (!v->clamped || value != value) return value;
    clamped = value < v->low ? v->low : (value > v->high ? v->high : value);
    if (clamped != value) {
        allowed(range, sizeof range, v);
        log_message(m, STATUS_WARNING, MSG_CLAMPED, v->name, repr(a, sizeof a, value), v->unit_suffix, range,
                    g(b, sizeof b, clamped));
    }
    return clamped;
}


void start_values(Model *m) {
    int i;
    memset(&m->s, 0, sizeof m->s);
    for (i = 0; i < N_VARIABLES; i++) m->s.values[i] = VARIABLES[i].start;
    m->outputs_fresh = 0;
    invalidate(m, CHANGED_ALL);
    m->last_successful_time = m->time = 0.0;
    m->mode = INSTANTIATED;
}

/* Warnings, discards and errors reach the host's logger with debug logging off, errors as the Reference FMUs' do: a
 * host that sees a call fail gets its reason, and one whose input was clamped or whose step was refused is told so,
 * never silently. Naming the category in fmi2SetDebugLogging / fmi3SetDebugLogging still turns it off. */
static int always_logged(int category) {
    return category == LOG_WARNING || category == LOG_DISCARD || category == LOG_ERROR || category == LOG_FATAL;
}

void init_instance(Model *m, const char *instance_name, int model_exchange, int logging, Emit emit) {
    int i;
    memset(m, 0, sizeof *m);
    strncpy(m->instance_name, instance_name ? instance_name : "", sizeof m->instance_name - 1);
    m->model_exchange = model_exchange;
    m->emit = emit;
    for (i = 0; i < N_CATEGORIES; i++) m->logging[i] = logging != 0 || always_logged(i);
    start_values(m);
}

Status misplaced(Model *m, const char *call, const char *why) {
    log_message(m, STATUS_ERROR, "%s: %s", call, why);
    return STATUS_ERROR;
}

const Variable *lookup(Model *m, const char *call, uint32_t vr, VariableType type) {
    if (vr >= N_VARIABLES) {
        log_message(m, STATUS_ERROR, "%s: no variable has value reference %u", call, (unsigned)vr);
        return NULL;
    }
    if (VARIABLES[vr].type != type) {
        log_message(m, STATUS_ERROR, "%s: %s is not of that type", call, VARIABLES[vr].name);
        return NULL;
    }
    return &VARIABLES[vr];
}

Status get_value(Model *m, const char *call, uint32_t vr, VariableType type, double *out) {
    const Variable *v = lookup(m, call, vr, type);
    if (!v) return STATUS_ERROR;
    if (v->causality == CAUSALITY_OUTPUT) {
        if (!m->outputs_fresh) refresh_outputs(m); /* a host reads every output after a step: one test each */
        *out = m->outputs[vr];
    } else {
        *out = m->s.values[vr];
    }
    return STATUS_OK;
}

Status set_value(Model *m, const char *call, uint32_t vr, VariableType type, double value) {
    const Variable *v = lookup(m, call, vr, type);
    if (!v) return STATUS_ERROR;
    if (v->causality == CAUSALITY_OUTPUT || v->causality == CAUSALITY_LOCAL) {
        log_message(m, STATUS_ERROR, "%s: %s is %s: it cannot be set", call, v->name,
                    v->causality == CAUSALITY_OUTPUT ? "an output" : "a local variable");
        return STATUS_ERROR;
    }
    if (v->causality == CAUSALITY_PARAMETER && !v->tunable && m->mode != INSTANTIATED && m->mode != INITIALIZATION) {
        log_message(m, STATUS_ERROR, "%s: %s is a fixed parameter: it can be set only before initialization "
                    "ends", call, v->name);
        return STATUS_ERROR;
    }
    m->s.values[vr] = clamped_input(m, v, value);
    m->outputs_fresh = 0;
    invalidate(m, v->causality == CAUSALITY_PARAMETER ? CHANGED_PARAMETER : CHANGED_INPUT);
    return STATUS_OK;
}

Status set_debug_logging(Model *m, const char *call, int on, size_t n, const char *const categories[]) {
    size_t i;
    int k;
    if (n == 0) {
        for (k = 0; k < N_CATEGORIES; k++) m->logging[k] = on != 0 || always_logged(k);
        return STATUS_OK;
    }
    for (i = 0; i < n; i++) {
        for (k = 0; k < N_CATEGORIES && strcmp(categories[i], CATEGORIES[k]) != 0; k++) {}
        if (k == N_CATEGORIES) {
            m->logging[LOG_ERROR] = 1;
            log_message(m, STATUS_ERROR, "%s: unknown log category %s: allowed " LOG_CATEGORY_LIST, call,
                        categories[i]);
            return STATUS_ERROR;
        }
        m->logging[k] = on != 0;
    }
    return STATUS_OK;
}

/* The instance, if it may take this Model Exchange call now: instantiated for Model Exchange, in ``mode``
 * (-1: any), with ``n`` values where it has ``expected`` (0: a call without values); NULL, after saying
 * why, if not. */
Model *exchanging(void *instance, const char *call, int mode, size_t n, size_t expected) {
    Model *m = (Model *)instance;
    if (!m) return NULL;
    if (!m->model_exchange) {
        misplaced(m, call, "this instance is Co-Simulation");
        return NULL;
    }
    if (mode >= 0 && (int)m->mode != mode) {
        misplaced(m, call, mode == EVENT_MODE ? "allowed only in event mode" : "allowed only in continuous-time mode");
        return NULL;
    }
    if (n != expected) {
        log_message(m, STATUS_ERROR, "%s: %u values asked for: this FMU has %u", call, (unsigned)n,
                    (unsigned)expected);
        return NULL;
    }
    return m;
}

/* fmi2DoStep / fmi3DoStep: refused (STATUS_ERROR) after parameters refused at initialization (the policy's
 * initialize wrote why into s.refusal) or for a step of no length; else the policy's step */
Status do_step(Model *m, double time, double step_size) {
    char t[64];
    m->outputs_fresh = 0;
    if (m->s.refusal[0]) {
        log_message(m, STATUS_ERROR, MSG_STEP_REFUSED, g(t, sizeof t, time), m->s.refusal);
        return STATUS_ERROR;
    }
    if (!(step_size > 0)) {
        char h[64];
        snprintf(h, sizeof h, "communicationStepSize = %g s: allowed > 0", step_size);
        log_message(m, STATUS_ERROR, MSG_INPUT_REFUSED, g(t, sizeof t, time), h);
        return STATUS_ERROR;
    }
    return step(m, time, step_size);
}

/* initialization ends: Co-Simulation steps, Model Exchange starts in event mode */
Status exit_initialization(Model *m) {
    m->mode = m->model_exchange ? EVENT_MODE : STEPPING;
    return initialize(m);
}


static void restored(Model *m) {
    m->outputs_fresh = 0; /* as the slave: everything is evaluated again from the values */
    invalidate(m, CHANGED_ALL);
}

/* fmi2GetFMUstate / fmi3GetFMUState: the values and flight state into *state, a new one from allocate when
 * the host gives none back to overwrite */
Status save_state(Model *m, const char *call, void **state, Allocate allocate) {
    Saved *saved = *state ? (Saved *)*state : (Saved *)allocate(1, sizeof(Saved));
    if (!saved) return misplaced(m, call, "out of memory");
    *saved = m->s;
    *state = saved;
    return STATUS_OK;
}

void restore_state(Model *m, const void *state) {
    m->s = *(const Saved *)state;
    restored(m);
}

/* fmi2DeSerializeFMUstate / fmi3DeserializeFMUState: a serialized state into *state (as save_state) */
Status deserialized_state(Model *m, const char *call, const unsigned char *in, size_t size, void **state,
                          Allocate allocate, void (*release)(void *)) {
    Saved *saved = *state ? (Saved *)*state : (Saved *)allocate(1, sizeof(Saved));
    if (!saved) return misplaced(m, call, "out of memory");
    if (!deserialize(in, size, saved)) {
        if (!*state) release(saved);
        return misplaced(m, call, "not a state of this FMU");
    }
    *state = saved;
    return STATUS_OK;
}

size_t serialized_size(void) { return sizeof(SerialHeader) + sizeof(Saved); }

void serialize(const Saved *saved, unsigned char *out) {
    SerialHeader header;
    memset(&header, 0, sizeof header);
    memcpy(header.magic, SERIAL_MAGIC, sizeof SERIAL_MAGIC);
    header.size = sizeof(Saved);
    header.checksum = VARIABLES_CHECKSUM;
    memcpy(out, &header, sizeof header);
    memcpy(out + sizeof header, saved, sizeof(Saved));
}

int deserialize(const unsigned char *in, size_t size, Saved *saved) {
    SerialHeader header;
    if (size != serialized_size()) return 0;
    memcpy(&header, in, sizeof header);
    if (memcmp(header.magic, SERIAL_MAGIC, sizeof SERIAL_MAGIC) != 0 || header.size != sizeof(Saved)
        || header.checksum != VARIABLES_CHECKSUM)
        return 0;
    memcpy(saved, in + sizeof header, sizeof(Saved));
    return 1;
}
