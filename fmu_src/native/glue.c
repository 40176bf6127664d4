/* What the FMI 2 glue (fmi2.c) and the FMI 3 glue (fmi3.c) do alike: an instance's start, getting and
 * setting values by value reference, logging categories, saved and serialized states. Each call's name
 * (fmi2SetReal, fmi3SetFloat64, ...) comes in, so that messages name the call the host made. */
#include <string.h>

#include "instance.h"

void start_values(Model *m) {
    int i;
    memset(&m->s, 0, sizeof m->s);
    for (i = 0; i < N_VARIABLES; i++) m->s.values[i] = VARIABLES[i].start;
    m->spec_stale = m->dirty = 1;
    m->good = m->outputs_fresh = m->problems = 0;
    m->last_successful_time = m->time = 0.0;
    m->mode = INSTANTIATED;
}

/* Errors reach the host's logger with debug logging off, as the Reference FMUs' do: a host that sees a call fail
 * gets its reason. Naming the category in fmi2SetDebugLogging / fmi3SetDebugLogging still turns it off. */
static int always_logged(int category) {
    return category == LOG_ERROR || category == LOG_FATAL;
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
        refresh_outputs(m);
        *out = m->outputs[vr];
    } else {
        *out = m->s.values[vr];
    }
    return STATUS_OK;
}

Status set_value(Model *m, const char *call, uint32_t vr, VariableType type, double value) {
    const Variable *v = lookup(m, call, vr, type);
    if (!v) return STATUS_ERROR;
    if (v->causality == CAUSALITY_OUTPUT) {
        log_message(m, STATUS_ERROR, "%s: %s is an output: it cannot be set", call, v->name);
        return STATUS_ERROR;
    }
    if (v->causality == CAUSALITY_PARAMETER && !v->tunable && m->mode != INSTANTIATED && m->mode != INITIALIZATION) {
        log_message(m, STATUS_ERROR, "%s: %s is a fixed parameter: it can be set only before initialization "
                    "ends", call, v->name);
        return STATUS_ERROR;
    }
    m->s.values[vr] = clamped_input(m, v, value);
    if (v->causality == CAUSALITY_PARAMETER) m->spec_stale = 1;
    m->dirty = 1;
    m->outputs_fresh = 0;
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

/* initialization ends: Co-Simulation steps, Model Exchange starts in event mode */
Status exit_initialization(Model *m) {
    m->mode = m->model_exchange ? EVENT_MODE : STEPPING;
    return initialize(m);
}


static void restored(Model *m) {
    m->spec_stale = m->dirty = 1; /* as the slave: everything is evaluated again from the values */
    m->good = m->outputs_fresh = 0;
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
