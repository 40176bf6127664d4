/* What the policies of the FMUs on the propulsion chain share (the propulsion's policy.c, the rotors' rotors.c): the
 * checks of the vehicle's parameters (flight.checked_propulsion), the problems they note, the beginnings of their
 * evaluate, refresh_outputs, initialize, step and derivatives, the messages of a step's end, and the pack's charge
 * events. Compiled with each FMU's config.h, whose Cache has the ChainCache `chain` (cache.h); the parameters come
 * first in each FMU's table, interface.PARAMETERS' in its order (variables.h: FIRST_INPUT).
 * One piece: the policy both chain FMUs have alike. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "chain.h"
#include "messages.h"
#include "sizes.h"

/* what changed, for the cache: an input only re-evaluates the point; a parameter rebuilds the spec */
void invalidate(Model *m, Change change) {
    m->cache.chain.dirty = m->cache.chain.inputs_new = 1;
    if (change == CHANGED_INPUT) return;
    m->cache.chain.inputs_good = 0;
    m->cache.chain.spec_stale = 1;
    if (change == CHANGED_ALL) m->cache.chain.good = m->cache.chain.problems = 0;
}

/* outputs[] in the FMU's units from the policy's point (SOURCE_POINT) and the pack's outputs (SOURCE_FLIGHT) */
void write_outputs(Model *m, const void *point, const FlightOutputs *flight) {
    int i;
    for (i = FIRST_OUTPUT; i < N_VARIABLES; i++) {
        const Variable *v = &VARIABLES[i];
        const char *source = v->source == SOURCE_POINT ? (const char *)point : (const char *)flight;
        double x = *(const double *)(source + v->offset);
        m->outputs[i] = v->type == TYPE_BOOLEAN ? (x != 0) : x / v->to_si;
    }
}

void note_problem(Model *m, int log_all, const char *text) {
    if (m->cache.chain.problems++ == 0) {
        strncpy(m->cache.chain.problem, text, sizeof m->cache.chain.problem - 1);
        m->cache.chain.problem[sizeof m->cache.chain.problem - 1] = '\0';
    }
    if (log_all) {
        size_t used = strlen(m->s.refusal);
        log_message(m, STATUS_ERROR, "%s", text);
        snprintf(m->s.refusal + used, sizeof m->s.refusal - used, "%s%s", m->cache.chain.problems == 1 ?
                 MSG_PARAMETERS_REFUSED : "; ", text);
    }
}

/* flight.table_problems: the measured table's points in use */
static void table_problems(Model *m, int log_all) {
    static const char *const COEFFICIENTS[2] = {"thrust_coefficient", "power_coefficient"};
    char text[MESSAGE_SIZE], a[64], b[64], c[64], d[64], e[64], least[64];
    const double *v = m->s.values;
    int n = (int)v[VR_PROPELLER__TABLE_POINTS], k, i;
    for (k = 1; k < n; k++) {
        double speed = v[TABLE_VR(k, SPEED)], before = v[TABLE_VR(k - 1, SPEED)];
        if (!(speed > before)) {
            snprintf(a, sizeof a, "%d", k + 1);
            snprintf(c, sizeof c, "%d", k);
            snprintf(e, sizeof e, "%d", n);
            snprintf(text, sizeof text, MSG_TABLE_SPEEDS, a, repr(b, sizeof b, speed), c, repr(d, sizeof d, before), e);
            note_problem(m, log_all, text);
        }
    }
    for (k = 0; k < n; k++)
        for (i = 0; i < 2; i++)
            if (v[TABLE_VR(k, SPEED) + 1 + i] == 0) {
                snprintf(a, sizeof a, "%d", k + 1);
                snprintf(e, sizeof e, "%d", n);
                snprintf(text, sizeof text, MSG_TABLE_ZERO, a, COEFFICIENTS[i], e,
                         g(least, sizeof least, LEAST_COEFFICIENT));
                note_problem(m, log_all, text);
            }
}

/* every parameter in its range, then the vehicle they make (the cache's spec and derived) checked: each problem
 * noted */
static void check_parameters(Model *m, int log_all) {
    char text[MESSAGE_SIZE], a[64], b[64], c[64];
    const double *v = m->s.values;
    Propulsion *spec = &m->cache.chain.spec;
    Derived *d = &m->cache.chain.derived;
    int i;
    for (i = 0; i < FIRST_INPUT; i++)
        if (range_problem(text, sizeof text, &VARIABLES[i], v[i])) note_problem(m, log_all, text);
    if (m->cache.chain.problems) return;
    propulsion_from_values(v, spec);
    *d = derived(spec);
    if (!(d->back_emf_constant > 0)) {
        snprintf(text, sizeof text, MSG_NO_BACK_EMF, repr(a, sizeof a, v[VR_MOTOR__NO_LOAD_CURRENT]), repr(b, sizeof b, v[VR_MOTOR__RESISTANCE]),
                 repr(c, sizeof c, v[VR_MOTOR__NO_LOAD_VOLTAGE]));
        note_problem(m, log_all, text);
    }
    if (!(d->thrust_coefficient > 0)) {
        snprintf(text, sizeof text, MSG_NO_LIFT, repr(a, sizeof a, v[VR_PROPELLER__ZERO_LIFT_ANGLE]));
        note_problem(m, log_all, text);
    }
    if (v[VR_BATTERY__DISCHARGE_CURVE] != 0) { /* flight._curve_problems */
        double full = v[VR_BATTERY__CELL_FULL_VOLTAGE], expo = v[VR_BATTERY__CELL_EXPONENTIAL_VOLTAGE];
        double nom = v[VR_BATTERY__CELL_NOMINAL_VOLTAGE];
        if (!(full > expo && expo > nom)) {
            snprintf(text, sizeof text, MSG_CURVE_VOLTAGES, repr(a, sizeof a, full), repr(b, sizeof b, expo), repr(c, sizeof c, nom));
            note_problem(m, log_all, text);
        }
        if (!(v[VR_BATTERY__CELL_EXPONENTIAL_CHARGE] < v[VR_BATTERY__CELL_NOMINAL_CHARGE])) {
            snprintf(text, sizeof text, MSG_CURVE_CHARGES, repr(a, sizeof a, v[VR_BATTERY__CELL_EXPONENTIAL_CHARGE]),
                     repr(b, sizeof b, v[VR_BATTERY__CELL_NOMINAL_CHARGE]));
            note_problem(m, log_all, text);
        }
        { /* a pack voltage the cells on the curve can have */
            double cells = v[VR_BATTERY__CELL_COUNT], volts = v[VR_BATTERY__VOLTAGE];
            double low = cells * nom, high = cells * full;
            char n[32];
            if (!(low <= volts && volts <= high)) {
                snprintf(n, sizeof n, "%d", (int)cells);
                snprintf(text, sizeof text, MSG_CURVE_CELLS, repr(a, sizeof a, volts), n, repr(b, sizeof b, low),
                         repr(c, sizeof c, high));
                note_problem(m, log_all, text);
            }
        }
    }
    table_problems(m, log_all);
}

int inputs_checked(Model *m, int log_all) {
    char text[MESSAGE_SIZE];
    ChainCache *c = &m->cache.chain;
    int i;
    c->dirty = 0;
    c->problems = 0;
    if (c->spec_stale) {
        check_parameters(m, log_all);
        check_own_parameters(m, log_all);
        c->spec_stale = c->problems > 0;
        c->spec_new = 1;
    }
    /* The inputs' ranges: where a value was set since they were found good (a step's own evaluation, after it, sets
     * none), and of those only the inputs whose value is not the one found good (a host sets a few a step). */
    if (c->inputs_new) {
        int before = c->problems;
        for (i = FIRST_INPUT; i < FIRST_OUTPUT; i++) {
            double x = m->s.values[i];
            if (c->inputs_good && x == c->checked_inputs[i - FIRST_INPUT]) continue;
            if (outside_range(&VARIABLES[i], x) && range_problem(text, sizeof text, &VARIABLES[i], x))
                note_problem(m, log_all, text);
        }
        c->inputs_new = c->problems > before; /* an input out of range is said again at every evaluation */
        c->inputs_good = !c->inputs_new;
        if (c->inputs_good) memcpy(c->checked_inputs, m->s.values + FIRST_INPUT, sizeof c->checked_inputs);
    }
    return c->problems == 0;
}

void keep_good(Model *m) {
    ChainCache *c = &m->cache.chain;
    if (!c->good || c->spec_new) { /* an input alone leaves the spec as it was kept: no copy at every step */
        c->good_spec = c->spec;
        c->good_derived = c->derived;
    }
    c->good = 1;
    c->spec_new = 0;
}

int outputs_due(Model *m) {
    if (m->outputs_fresh) return 0;
    if (m->cache.chain.dirty && !m->s.refusal[0]) evaluate(m, 0);
    memset(m->outputs, 0, sizeof m->outputs);
    m->outputs_fresh = 1;
    return m->cache.chain.good; /* parameters never valid: nothing to report but zeros */
}

Status parameters_checked(Model *m) {
    m->s.refusal[0] = '\0';
    evaluate(m, 1);
    m->outputs_fresh = 0;
    if (m->cache.chain.problems) {
        m->cache.chain.good = 0;
        return STATUS_ERROR;
    }
    return STATUS_OK;
}

/* the present inputs evaluated where they changed; STATUS_DISCARD, said, on a problem at `time` */
static Status inputs_allowed(Model *m, double time) {
    char t[64];
    if (m->cache.chain.dirty) evaluate(m, 0);
    if (m->cache.chain.problems) {
        log_message(m, STATUS_DISCARD, MSG_INPUT_REFUSED, g(t, sizeof t, time), m->cache.chain.problem);
        return STATUS_DISCARD;
    }
    return STATUS_OK;
}

Status step_allowed(Model *m, const FlightState *flight, double time) {
    char t[64];
    if (flight->empty) {
        log_message(m, STATUS_DISCARD, MSG_EMPTY, g(t, sizeof t, time));
        return STATUS_DISCARD;
    }
    return inputs_allowed(m, time);
}

Status derivatives_allowed(Model *m) {
    char t[64];
    if (m->s.refusal[0]) {
        log_message(m, STATUS_ERROR, MSG_STEP_REFUSED, g(t, sizeof t, m->time), m->s.refusal);
        return STATUS_ERROR;
    }
    return inputs_allowed(m, m->time);
}

Status emptied(Model *m, double when, double current) {
    char t[64], amps[64];
    m->last_successful_time = when;
    snprintf(t, sizeof t, "%.6g", when);
    snprintf(amps, sizeof amps, "%.4g", current);
    log_message(m, STATUS_DISCARD, MSG_EMPTIED, t, amps);
    return STATUS_DISCARD;
}

void reserve_reached(Model *m, double when) {
    char t[64];
    snprintf(t, sizeof t, "%.6g", when);
    log_message(m, STATUS_WARNING, MSG_RESERVE, t);
}

/* The charge above the reserve and the charge left [C], unclamped: each crosses zero from above at its
 * event (flight.advance's reserve_at and empty_at). */
void charge_indicators(const Model *m, const FlightState *state, double *z) {
    Propulsion spec;
    double left;
    propulsion_from_values(m->s.values, &spec); /* the charges need no evaluation, only the parameters */
    left = initial_charge(&spec) - state->used_charge;
    z[0] = left - reserve_charge(&spec);
    z[1] = left;
}

/* Event mode: the reserve and the empty battery latched and said, as a step says them; ``current`` the battery
 * current [A] the message gives. Returns 1 when the flight is over (the battery empty); *changed when the states were
 * changed (the charge held at the initial charge). */
int charge_event_update(Model *m, FlightState *state, double current, int *changed) {
    Propulsion spec;
    char t[64], amps[64];
    double initial;
    *changed = 0;
    propulsion_from_values(m->s.values, &spec);
    initial = initial_charge(&spec);
    if (!state->reserve_reached && initial - state->used_charge <= reserve_charge(&spec)) {
        state->reserve_reached = 1;
        snprintf(t, sizeof t, "%.6g", m->time);
        log_message(m, STATUS_WARNING, MSG_RESERVE, t);
    }
    if (!state->empty && state->used_charge >= initial) {
        state->empty = state->reserve_reached = 1;
        state->used_charge = initial;
        *changed = 1;
        snprintf(t, sizeof t, "%.6g", m->time);
        snprintf(amps, sizeof amps, "%.4g", current);
        log_message(m, STATUS_WARNING, MSG_EMPTIED_EVENT, t, amps);
    }
    m->outputs_fresh = 0;
    return state->empty;
}
