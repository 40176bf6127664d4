/* The rotor-level FMU's policy on the native glue (instance.h): the propulsion chain of model.c per rotor, each
 * rotor's speed a continuous state, one shared battery. The checks of the vehicle's parameters are the propulsion's
 * (chain.c); what this file adds: the rotors' own parameters checked, the rotors' point evaluated at the present
 * speeds, a Co-Simulation step integrated, and the states, derivatives and events of Model Exchange.
 *
 * A Co-Simulation step is integrated by the classical Runge-Kutta method (RK4) in equal sub-steps, none longer than
 * MAX_SUBSTEP nor than TAU_FRACTION of the fastest rotor's time constant at the step's start (model.c:
 * rotor_time_constant): the step is stable and accurate for any host step, and its error does not grow with it.
 * One piece: the rotor-level FMU's policy, from its checks to its states. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "chain.h"
#include "instance.h"
#include "messages.h"
#include "sizes.h"

#define MAX_SUBSTEP 1e-3   /* [s] */
#define TAU_FRACTION 0.25  /* of the fastest rotor's time constant */

/* ---- the cache (invalidate: chain.c) ------------------------------------------------------ */

/* an empty battery ends the flight */
int terminated(const Model *m) { return m->s.state.flight.empty != 0; }

static int rotor_count(const Propulsion *spec) {
    return (int)spec->rotor_count < ROTORS ? (int)spec->rotor_count : ROTORS;
}

/* the values that are fields of a struct (source) into it: the rotors' parameters, the inputs */
static void from_values(const double *values, int source, char *into) {
    int i;
    for (i = 0; i < N_VARIABLES; i++)
        if (VARIABLES[i].source == source) *(double *)(into + VARIABLES[i].offset) = values[i] * VARIABLES[i].to_si;
}

/* ---- evaluating --------------------------------------------------------------------------- */
static void build_spec(Model *m, int log_all) {
    char text[MESSAGE_SIZE], a[64], b[64];
    const double *v = m->s.values;
    int i;
    check_parameters(m, log_all, &m->cache.spec, &m->cache.derived);
    if (v[VR_VEHICLE__ROTOR_COUNT] > ROTORS) {
        snprintf(a, sizeof a, "%d", (int)v[VR_VEHICLE__ROTOR_COUNT]);
        snprintf(b, sizeof b, "%d", ROTORS);
        snprintf(text, sizeof text, MSG_ROTOR_COUNT, a, b);
        note_problem(m, log_all, text);
    }
    for (i = 0; i < N_VARIABLES; i++)
        if (VARIABLES[i].source == SOURCE_ROTORS && VARIABLES[i].type == TYPE_INTEGER && v[i] == 0) {
            snprintf(text, sizeof text, MSG_ROTOR_DIRECTION, VARIABLES[i].name, "0");
            note_problem(m, log_all, text);
        }
    if (!(v[VR_MOTOR__RESISTANCE] + v[VR_ESC__RESISTANCE] > 0)) note_problem(m, log_all, MSG_NO_RESISTANCE);
    from_values(v, SOURCE_ROTORS, (char *)&m->cache.rotors);
    m->cache.spec_stale = m->cache.problems > 0;
}

/* the point at the present speeds and charge */
static RotorsPoint point_now(const Propulsion *spec, const Derived *d, const Rotors *r, const RotorInputs *in,
                             const double *speed, double used_charge, FlightState flight) {
    flight.used_charge = used_charge;
    return rotors_point(spec, d, r, in, speed, battery_voltage(spec, &flight));
}

static void evaluate(Model *m, int log_all) {
    char text[MESSAGE_SIZE], names[512] = "", a[64];
    const double *v = m->s.values;
    const double *field;
    RotorsPoint point;
    int i;
    m->cache.dirty = 0;
    m->cache.problems = 0;
    if (m->cache.spec_stale) build_spec(m, log_all);
    for (i = FIRST_INPUT; i < FIRST_OUTPUT; i++)
        if (range_problem(text, sizeof text, &VARIABLES[i], v[i])) note_problem(m, log_all, text);
    if (m->cache.problems) return;
    from_values(v, SOURCE_INPUTS, (char *)&m->cache.inputs);
    point = point_now(&m->cache.spec, &m->cache.derived, &m->cache.rotors, &m->cache.inputs, m->s.state.speed,
                      m->s.state.flight.used_charge, m->s.state.flight);
    field = (const double *)&point;
    for (i = 0; i < (int)(sizeof point / sizeof(double)); i++)
        if (!isfinite(field[i])) {
            snprintf(names, sizeof names, "field %d", i);
            break;
        }
    if (names[0]) {
        snprintf(text, sizeof text, MSG_ROTORS_NOT_FINITE, names, repr(a, sizeof a, point.battery_voltage));
        note_problem(m, log_all, text);
        return;
    }
    m->cache.good = 1;
    m->cache.good_spec = m->cache.spec;
    m->cache.good_derived = m->cache.derived;
    m->cache.good_rotors = m->cache.rotors;
    m->cache.point = point;
}

void refresh_outputs(Model *m) {
    FlightOutputs flight;
    if (m->outputs_fresh) return;
    if (m->cache.dirty && !m->s.refusal[0]) evaluate(m, 0);
    memset(m->outputs, 0, sizeof m->outputs);
    m->outputs_fresh = 1;
    if (!m->cache.good) return; /* parameters never valid: nothing to report but zeros */
    flight = pack_outputs(&m->cache.good_spec, &m->s.state.flight, m->cache.point.battery_current);
    write_outputs(m, &m->cache.point, &flight);
}

/* initialization ends: every problem of the parameters logged (STATUS_ERROR); the pack full to its initial state of
 * charge, the rotors at rotor.initial_speed */
Status initialize(Model *m) {
    int k;
    m->s.refusal[0] = '\0';
    evaluate(m, 1);
    m->outputs_fresh = 0;
    if (m->cache.problems) {
        m->cache.good = 0;
        return STATUS_ERROR;
    }
    m->s.state.flight = initial_state(&m->cache.spec);
    for (k = 0; k < ROTORS; k++)
        m->s.state.speed[k] = k < rotor_count(&m->cache.spec)
                                  ? m->s.values[VR_ROTOR__INITIAL_SPEED] * VARIABLES[VR_ROTOR__INITIAL_SPEED].to_si
                                  : 0.0;
    evaluate(m, 0);
    return STATUS_OK;
}

/* ---- Co-Simulation: RK4 in sub-steps ------------------------------------------------------- */
/* d(speeds)/dt and the battery current at speeds w (held at 0 or above) and the charge drawn */
static double rates(const Model *m, const double *w, double used, double *dw) {
    const Cache *c = &m->cache;
    double held[ROTORS];
    RotorsPoint p;
    int k, n = rotor_count(&c->good_spec);
    for (k = 0; k < ROTORS; k++) held[k] = w[k] > 0 ? w[k] : 0.0;
    p = point_now(&c->good_spec, &c->good_derived, &c->good_rotors, &c->inputs, held, used, m->s.state.flight);
    for (k = 0; k < ROTORS; k++) dw[k] = k < n ? p.acceleration[k] : 0.0;
    return p.battery_current;
}

static void rk4(const Model *m, double *w, double *used, double h) {
    double k1[ROTORS], k2[ROTORS], k3[ROTORS], k4[ROTORS], y[ROTORS], q1, q2, q3, q4;
    int k;
    q1 = rates(m, w, *used, k1);
    for (k = 0; k < ROTORS; k++) y[k] = w[k] + 0.5 * h * k1[k];
    q2 = rates(m, y, *used + 0.5 * h * q1, k2);
    for (k = 0; k < ROTORS; k++) y[k] = w[k] + 0.5 * h * k2[k];
    q3 = rates(m, y, *used + 0.5 * h * q2, k3);
    for (k = 0; k < ROTORS; k++) y[k] = w[k] + h * k3[k];
    q4 = rates(m, y, *used + h * q3, k4);
    for (k = 0; k < ROTORS; k++) {
        w[k] = w[k] + h / 6 * (k1[k] + 2 * k2[k] + 2 * k3[k] + k4[k]);
        if (w[k] < 0) w[k] = 0.0;
    }
    *used = *used + h / 6 * (q1 + 2 * q2 + 2 * q3 + q4);
}

/* the sub-steps of a step of h: equal, none longer than MAX_SUBSTEP nor TAU_FRACTION of a time constant */
static int substeps(const Model *m, double h) {
    const Cache *c = &m->cache;
    double longest = MAX_SUBSTEP;
    int k, n = rotor_count(&c->good_spec);
    for (k = 0; k < n; k++) {
        double tau = rotor_time_constant(&c->good_spec, &c->good_derived, &c->good_rotors, m->s.state.speed[k]);
        if (TAU_FRACTION * tau < longest) longest = TAU_FRACTION * tau;
    }
    return (int)ceil(h / longest);
}

/* refused (STATUS_DISCARD) on bad inputs or an empty battery, stopped (STATUS_DISCARD) where the battery empties */
Status step(Model *m, double time, double step_size) {
    char t[64], amps[64];
    FlightState *f = &m->s.state.flight;
    double initial, reserve, h;
    int n, j;
    if (f->empty) {
        log_message(m, STATUS_DISCARD, MSG_EMPTY, g(t, sizeof t, time));
        return STATUS_DISCARD;
    }
    if (m->cache.dirty) evaluate(m, 0);
    if (m->cache.problems) {
        log_message(m, STATUS_DISCARD, MSG_INPUT_REFUSED, g(t, sizeof t, time), m->cache.problem);
        return STATUS_DISCARD;
    }
    initial = initial_charge(&m->cache.good_spec);
    reserve = reserve_charge(&m->cache.good_spec);
    n = substeps(m, step_size);
    h = step_size / n;
    for (j = 0; j < n; j++) {
        double before = f->used_charge, at;
        rk4(m, m->s.state.speed, &f->used_charge, h);
        at = time + j * h;
        if (f->used_charge >= initial && f->used_charge > before) { /* empty within this sub-step */
            double when = at + h * (initial - before) / (f->used_charge - before);
            f->used_charge = initial;
            f->empty = f->reserve_reached = 1;
            m->cache.dirty = 1;
            m->last_successful_time = when;
            snprintf(t, sizeof t, "%.6g", when);
            snprintf(amps, sizeof amps, "%.4g", m->cache.point.battery_current);
            log_message(m, STATUS_DISCARD, MSG_EMPTIED, t, amps);
            return STATUS_DISCARD;
        }
        if (!f->reserve_reached && initial - f->used_charge <= reserve && f->used_charge > before) {
            f->reserve_reached = 1;
            snprintf(t, sizeof t, "%.6g", at + h * (initial - reserve - before) / (f->used_charge - before));
            log_message(m, STATUS_WARNING, MSG_RESERVE, t);
        }
    }
    m->cache.dirty = 1; /* the speeds and the charge moved */
    m->last_successful_time = time + step_size;
    return STATUS_OK;
}

/* ---- Model Exchange: the speeds [rpm] and the charge drawn [C] as continuous states ---------- */
static double rpm(void) { return VARIABLES[VR_ROTOR_1__SPEED].to_si; } /* [rad/s] per rpm */

Status derivatives(Model *m, double *dx) {
    char t[64];
    int k, empty = m->s.state.flight.empty;
    if (m->s.refusal[0]) {
        log_message(m, STATUS_ERROR, MSG_STEP_REFUSED, g(t, sizeof t, m->time), m->s.refusal);
        return STATUS_ERROR;
    }
    if (m->cache.dirty) evaluate(m, 0);
    if (m->cache.problems) {
        log_message(m, STATUS_DISCARD, MSG_INPUT_REFUSED, g(t, sizeof t, m->time), m->cache.problem);
        return STATUS_DISCARD;
    }
    for (k = 0; k < ROTORS; k++) dx[k] = empty ? 0.0 : m->cache.point.acceleration[k] / rpm();
    dx[ROTORS] = empty ? 0.0 : m->cache.point.battery_current;
    return STATUS_OK;
}

void event_indicators(const Model *m, double *z) { charge_indicators(m, &m->s.state.flight, z); }

void get_states(const Model *m, double *x) {
    int k;
    for (k = 0; k < ROTORS; k++) x[k] = m->s.state.speed[k] / rpm();
    x[ROTORS] = m->s.state.flight.used_charge;
}

void set_states(Model *m, const double *x) {
    int k;
    for (k = 0; k < ROTORS; k++) m->s.state.speed[k] = x[k] > 0 ? x[k] * rpm() : 0.0;
    m->s.state.flight.used_charge = x[ROTORS];
    m->outputs_fresh = 0;
    m->cache.dirty = 1;
}

/* The nominal sizes of the states, for the solver's error control: the motor's no-load speed K_V0 U_b [rpm], the
 * capacity [C]. */
void state_nominals(const Model *m, double *nominal) {
    int k;
    for (k = 0; k < ROTORS; k++) nominal[k] = m->s.values[VR_MOTOR__KV] * m->s.values[VR_BATTERY__VOLTAGE];
    nominal[ROTORS] = m->s.values[VR_BATTERY__CAPACITY] * VARIABLES[VR_BATTERY__CAPACITY].to_si;
}

int event_update(Model *m, int *changed) {
    int empty = charge_event_update(m, &m->s.state.flight, m->cache.good ? m->cache.point.battery_current : 0.0,
                                    changed);
    m->cache.dirty = 1;
    return empty;
}
