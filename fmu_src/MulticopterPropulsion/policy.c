/* The model's own policy in the native propulsion FMU, as the pythonfmu slave's (pythonfmu_slave.py beside it)
 * and flight.py have it: the checks of parameters and inputs, when the chain is evaluated, the
 * outputs, and what a step does and says; the native glue (glue.c, fmi2.c, fmi3.c) calls it through instance.h.
 * The words are messages.py's (messages.h, generated).
 * One piece: the policy of flight.py and the slave, which model.c's arithmetic does not hold. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "chain.h"
#include "instance.h"
#include "messages.h"
#include "sizes.h"

/* ---- the cache (invalidate: chain.c) ------------------------------------------------------ */

/* an empty battery ends the flight */
int terminated(const Model *m) { return m->s.state.empty != 0; }

/* ---- evaluating (flight.checked_propulsion, flight.input_problems, the slave's _evaluate) ----- */
/* the vehicle's checks are all the propulsion's (chain.c) */
void check_own_parameters(Model *m, int log_all) { (void)m; (void)log_all; }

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
    snprintf(buffer, size, MSG_NOT_FINITE, names,
             repr(a, sizeof a, values[VR_WEIGHT]), repr(b, sizeof b, values[VR_PITCH]),
             repr(c, sizeof c, values[VR_THROTTLE]));
    return 1;
}

void evaluate(Model *m, int log_all) {
    char text[MESSAGE_SIZE], a[64], b[64];
    const double *v = m->s.values;
    OperatingPoint point;
    Inputs inputs;
    if (!inputs_checked(m, log_all)) return;
    inputs_from_values(v, &inputs);
    point = operating_point(&m->cache.chain.spec, &m->cache.chain.derived, &m->s.state, &inputs);
    if (point_problem(text, sizeof text, &point, v)) {
        note_problem(m, log_all, text);
        return;
    }
    if (point.throttle_saturated != 0 && !m->s.state.saturated) {
        char thrust[64];
        snprintf(thrust, sizeof thrust, "%.4g", point.total_thrust);
        log_message(m, STATUS_WARNING, MSG_SATURATED, g(a, sizeof a, v[VR_WEIGHT]), g(b, sizeof b, v[VR_PITCH]), thrust);
    }
    m->s.state.saturated = point.throttle_saturated != 0;
    keep_good(m);
    m->cache.point = point;
}

/* flight.outputs, in the FMU's units */
void refresh_outputs(Model *m) {
    FlightOutputs flight;
    if (!outputs_due(m)) return;
    flight = flight_outputs(&m->cache.chain.good_spec, &m->s.state, &m->cache.point);
    write_outputs(m, &m->cache.point, &flight);
}

/* the slave's exit_initialization_mode: every problem of the parameters logged, and STATUS_ERROR */
Status initialize(Model *m) {
    int saturated;
    if (parameters_checked(m) != STATUS_OK) return STATUS_ERROR;
    saturated = m->s.state.saturated;
    m->s.state = initial_state(&m->cache.chain.spec);
    m->s.state.saturated = saturated;
    return STATUS_OK;
}

/* the slave's do_step, past the glue's checks (do_step): refused (STATUS_DISCARD) on bad inputs or an empty battery,
 * stopped (STATUS_DISCARD) where the battery empties */
Status step(Model *m, double time, double step_size) {
    StepEvents events;
    if (step_allowed(m, &m->s.state, time) != STATUS_OK) return STATUS_DISCARD;
    events = advance(&m->cache.chain.good_spec, &m->s.state, &m->cache.point, step_size, time);
    if (m->cache.chain.good_spec.discharge_curve != 0) m->cache.chain.dirty = 1; /* the battery voltage follows the charge */
    if (!isnan(events.empty_at)) return emptied(m, events.empty_at, m->cache.point.battery_current);
    m->last_successful_time = time + step_size;
    if (!isnan(events.reserve_at)) reserve_reached(m, events.reserve_at);
    return STATUS_OK;
}

/* ---- Model Exchange: the flight state as continuous states, the reserve and empty as state events ---- */

/* d(charge_drawn)/dt = battery_current, d(distance)/dt = ground_speed at the present values and state; 0
 * once the battery is empty (the flight is over). Refused as a step is: STATUS_ERROR after bad parameters,
 * STATUS_DISCARD on bad inputs. */
Status derivatives(Model *m, double *dx) {
    Status status = derivatives_allowed(m);
    if (status != STATUS_OK) return status;
    dx[0] = m->s.state.empty ? 0.0 : m->cache.point.battery_current;
    dx[1] = m->s.state.empty ? 0.0 : m->cache.point.ground_speed;
    return STATUS_OK;
}

void event_indicators(const Model *m, double *z) { charge_indicators(m, &m->s.state, z); }

void get_states(const Model *m, double *x) {
    x[0] = m->s.state.used_charge;
    x[1] = m->s.state.distance;
}

void set_states(Model *m, const double *x) {
    m->s.state.used_charge = x[0];
    m->s.state.distance = x[1];
    m->outputs_fresh = 0;
    if (m->s.values[VR_BATTERY__DISCHARGE_CURVE] != 0) m->cache.chain.dirty = 1; /* the battery voltage follows the charge */
}

/* The nominal sizes of the states, for the solver's error control: the capacity [C], a kilometre. */
void state_nominals(const Model *m, double *nominal) {
    nominal[0] = m->s.values[VR_BATTERY__CAPACITY] * VARIABLES[VR_BATTERY__CAPACITY].to_si;
    nominal[1] = 1000.0;
}

/* Event mode: the reserve and the empty battery latched and said (chain.c); the battery voltage follows a changed
 * charge */
int event_update(Model *m, int *changed) {
    int empty = charge_event_update(m, &m->s.state, m->cache.chain.good ? m->cache.point.battery_current : 0.0, changed);
    if (*changed && m->s.values[VR_BATTERY__DISCHARGE_CURVE] != 0) m->cache.chain.dirty = 1;
    return empty;
}
