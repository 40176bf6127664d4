/* The rotor-level FMU, MulticopterRotors, on the native glue (instance.h): its model (rotor.h: the propulsion chain of
 * model.c per rotor, each rotor's speed a continuous state, one shared battery) and its policy. The checks of the
 * vehicle's parameters are the propulsion's (chain.c); what the policy adds: the rotors' own parameters checked, the
 * rotors' point evaluated at the present speeds, a Co-Simulation step integrated, and the states, derivatives and
 * events of Model Exchange.
 *
 * A Co-Simulation step is integrated by the explicit midpoint method (RK2) in equal sub-steps, none longer than
 * MAX_SUBSTEP nor than TAU_FRACTION of the fastest rotor's time constant at the step's start
 * (RotorsPoint.time_constant): the step is stable and accurate for any host step, and its error does not grow with
 * it. Two evaluations of the rotors a sub-step, the first the point the FMU holds at the step's start, which also
 * gives the time constants; the midpoint stage computes only the accelerations and the pack's current
 * (rotors_rates). The FMU holds two points and flips between them (Cache.points, held), so that an evaluation
 * writes in place and the last good point stays where a new one is not finite. RK4, before, cost twice the
 * evaluations for the same time constant to the printed digits at the default rotor's 1 ms steps; the tests'
 * tolerances hold either (docs/hosts.md, issue 34).
 * One piece: the rotor-level FMU's model and policy, from its checks to its states; its model mirrors no Python module
 * (the tests hold it to the propulsion FMU's chain at a steady state). */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "chain.h"
#include "instance.h"
#include "messages.h"
#include "rotor.h"
#include "sizes.h"

/* ---- the rotor-level model (rotor.h): model.c's chain per rotor ---------------------------- */
/* A rotor's thrust ([1] eq. (1)) at its speed, and the torque that loads it: the propeller's ([1] eq. (2)) and the
 * inflow's power over the speed, as trim_point adds a climb's: momentum theory in an axial climb (hover power in a
 * descent), and with forward_inflow the change Glauert's inflow makes of the edgewise speed, times k_f (at the axial
 * speed, held at 0 in a descent). */
static void rotor_load(const Propulsion *s, const Derived *d, double speed, double axial, double edgewise,
                       double *t, double *m, double *cm_out) {
    double ct, cm, extra;
    coefficients(s, d, speed, &ct, &cm);
    *cm_out = cm;
    *t = thrust(ct, d->density, speed, d->diameter4);
    extra = *t > 0 ? climb_power(*t, axial, d->density, s->diameter) : 0.0;
    if (s->forward_inflow != 0 && edgewise > 0 && *t > 0) {
        double through = maximum(axial, 0.0);
        extra = extra + s->inflow_factor * (inflow_power(*t, edgewise, through, d->density, s->diameter)
                                            - inflow_power(*t, 0.0, through, d->density, s->diameter));
    }
    *m = torque(cm, d->density, speed, d->diameter5) + (speed > 0 ? extra / speed : 0.0);
}

/* the time constant of a rotor [s] at a speed where the torque coefficient is cm */
static double time_constant_at(const Propulsion *s, const Derived *d, const Rotors *r, double cm, double speed) {
    double k = cm * d->density * d->diameter5 / square(2 * PI); /* M = k w^2 */
    /* -d(dw/dt)/dw = (K_T K_E / (R_m + R_e) + 2 k w) / J, the battery's share left out (it only slows the rotor) */
    return r->inertia / (square(d->back_emf_constant) / (s->motor_resistance + s->esc_resistance) + 2 * k * speed);
}

/* The motor currents of the rotors at their speeds w and duty cycles sigma, all on one pack at U_b: each motor's
 * equivalent circuit ([1] eqs. (10)-(12)) K_E w_k + (R_m + R_e) I_k = sigma_k U_e, with U_e = U_b - R_b I_b and I_b =
 * sum sigma_j I_j + I_control ([1] eqs. (14), (16), (17)) where loaded_supply (else U_e = U_b, [1] eq. (13)). Linear
 * in the currents: solved at once, then again without the rotors whose current would flow back (an ESC passes none:
 * I_k = 0). Returns U_e. */
static double motor_currents(const Propulsion *s, const Derived *d, int n, const double *duty, const double *speed,
                             double u_b, double *current) {
    double a = s->motor_resistance + s->esc_resistance, ke = d->back_emf_constant, u_e = u_b;
    int on[ROTORS], k, pass;
    for (k = 0; k < n; k++) on[k] = 1;
    for (pass = 0; pass <= n; pass++) {
        int changed = 0;
        if (s->loaded_supply != 0) {
            double supply = u_b - s->battery_resistance * s->controller_current, squares = 0.0, weighted = 0.0, sum;
            for (k = 0; k < n; k++)
                if (on[k]) {
                    squares += square(duty[k]);
                    weighted += duty[k] * speed[k];
                }
            sum = (supply * squares - ke * weighted) / (a + s->battery_resistance * squares); /* sum sigma_j I_j */
            u_e = supply - s->battery_resistance * sum;
        }
        for (k = 0; k < n; k++) {
            current[k] = on[k] ? (duty[k] * u_e - ke * speed[k]) / a : 0.0;
            if (current[k] < 0) {
                on[k] = 0;
                current[k] = 0.0;
                changed = 1;
            }
        }
        if (!changed) break;
    }
    return u_e;
}

/* the rotors in use: the vehicle's count, at most ROTORS */
static int rotor_count(const Propulsion *spec) {
    return (int)spec->rotor_count < ROTORS ? (int)spec->rotor_count : ROTORS;
}

/* rotor k's acceleration [rad/s2] at its speed and motor current, with its thrust, torque coefficient and the motor's
 * drive on it */
static double rotor_acceleration(const Propulsion *s, const Derived *d, const Rotors *r, const RotorInputs *in, int k,
                                 double speed, double current, double *t, double *cm, double *drive_out) {
    double m, drive, acceleration;
    rotor_load(s, d, speed, in->axial_speed[k], in->edgewise_speed[k], t, &m, cm);
    drive = d->back_emf_constant * (current - s->no_load_current); /* K_T (I_m - I_m0): the motor's torque */
    /* At rest the friction K_T I_m0 only holds: it meets a drive below it and no more, so a stopped rotor puts no
     * torque on the body; it acts as K_T I_m0 only while the rotor turns. */
    if (speed <= 0 && drive < 0) drive = 0.0;
    acceleration = (drive - m) / r->inertia;
    if (speed <= 0 && acceleration < 0) acceleration = 0.0; /* nor is a rotor at rest turned back */
    *drive_out = drive;
    return acceleration;
}

/* A sub-step's stage: the rotors' accelerations (into dw, 0 above the count) and the pack's current [A] at speeds w,
 * the same arithmetic as rotors_point's, without what a stage does not need (time constants, flags, torques). */
static double rotors_rates(const Propulsion *s, const Derived *d, const Rotors *r, const RotorInputs *in,
                           const double *speed, double u_b, double *dw) {
    double current[ROTORS], esc_sum = 0.0;
    int n = rotor_count(s), k;
    motor_currents(s, d, n, in->throttle, speed, u_b, current);
    for (k = 0; k < ROTORS; k++) dw[k] = 0.0;
    for (k = 0; k < n; k++) {
        double t, cm, drive;
        dw[k] = rotor_acceleration(s, d, r, in, k, speed[k], current[k], &t, &cm, &drive);
        esc_sum += esc_current(in->throttle[k], current[k]);
    }
    return esc_sum + s->controller_current; /* [1] eq. (17), rotor by rotor */
}

void rotors_point(const Propulsion *s, const Derived *d, const Rotors *r, const RotorInputs *in, const double *speed,
                  double u_b, RotorsPoint *p) {
    double current[ROTORS], esc_sum = 0.0, i_b_max;
    int n = rotor_count(s), k, extrapolated_any = 0;
    memset(p, 0, sizeof *p);
    motor_currents(s, d, n, in->throttle, speed, u_b, current);
    for (k = 0; k < n; k++) {
        double t, drive, cm;
        p->acceleration[k] = rotor_acceleration(s, d, r, in, k, speed[k], current[k], &t, &cm, &drive);
        p->time_constant[k] = time_constant_at(s, d, r, cm, speed[k]);
        p->speed[k] = speed[k];
        p->thrust[k] = t;
        p->torque[k] = drive != 0 ? -r->direction[k] * drive : 0.0; /* no -0 from a rotor at rest */
        p->motor_current[k] = current[k];
        p->esc_current[k] = esc_current(in->throttle[k], current[k]);
        p->motor_overcurrent[k] = current[k] > s->motor_max_current;
        p->esc_overcurrent[k] = p->esc_current[k] > s->esc_max_current;
        p->total_thrust += t;
        p->yaw_torque += p->torque[k];
        esc_sum += p->esc_current[k];
        extrapolated_any |= d->speed_dependent && extrapolated(s, speed[k]);
    }
    p->battery_current = esc_sum + s->controller_current; /* [1] eq. (17), rotor by rotor */
    p->battery_voltage = u_b;
    p->esc_voltage = esc_input_voltage(u_b, p->battery_current, s->battery_resistance);
    i_b_max = max_battery_current(s->capacity, s->max_discharge_rate);
    p->battery_overcurrent = s->max_discharge_rate > 0 && p->battery_current > i_b_max;
    p->propeller_extrapolated = extrapolated_any;
}


/* ---- the policy (the cache's invalidate: chain.c) ----------------------------------------- */
#define MAX_SUBSTEP 1e-3   /* [s] */
#define TAU_FRACTION 0.05  /* of the fastest rotor's time constant: the midpoint rule's error in it is x^2 / 6, 4e-4 */

/* an empty battery ends the flight */
int terminated(const Model *m) { return m->s.state.flight.empty != 0; }

/* the values of variables first to last - 1 that are fields of a struct (source) into it: the rotors' parameters
 * (among the parameters, before FIRST_INPUT), the inputs (FIRST_INPUT to FIRST_OUTPUT: evaluated at every step, so
 * the loop keeps to them) */
static void from_values(const double *values, int source, char *into, int first, int last) {
    int i;
    for (i = first; i < last; i++)
        if (VARIABLES[i].source == source) *(double *)(into + VARIABLES[i].offset) = values[i] * VARIABLES[i].to_si;
}

/* ---- evaluating --------------------------------------------------------------------------- */
/* past the vehicle's checks (chain.c): the rotor count, the directions, a resistance to limit the currents */
void check_own_parameters(Model *m, int log_all) {
    char text[MESSAGE_SIZE], a[64], b[64];
    const double *v = m->s.values;
    int i;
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
    from_values(v, SOURCE_ROTORS, (char *)&m->cache.rotors, 0, FIRST_INPUT);
}

/* the point the FMU holds: at the last good values */
static const RotorsPoint *held(const Model *m) { return &m->cache.points[m->cache.held]; }

/* the index, among the point's doubles, of its first field that is not finite; -1 where all are. The rotors above
 * the count are zeros (rotors_point), so only the count's are looked at, in the order of the fields. */
static int first_not_finite(const RotorsPoint *p, int n) {
    const double *field = (const double *)p;
    const int arrays = (int)(offsetof(RotorsPoint, total_thrust) / sizeof(double)) / ROTORS;
    const int scalars = (int)((offsetof(RotorsPoint, time_constant) - offsetof(RotorsPoint, total_thrust))
                              / sizeof(double));
    double sum = 0.0;
    int a, k, i;
    for (i = 0; i < (int)(sizeof *p / sizeof(double)); i++) sum += 0.5 * field[i]; /* halved: no overflow to inf */
    if (isfinite(sum)) return -1; /* NaN and inf carry through a sum: the fields one by one only where it is not */
    for (a = 0; a < arrays; a++)
        for (k = 0; k < n; k++)
            if (!isfinite(field[a * ROTORS + k])) return a * ROTORS + k;
    for (i = arrays * ROTORS; i < arrays * ROTORS + scalars; i++)
        if (!isfinite(field[i])) return i;
    for (k = 0; k < n; k++)
        if (!isfinite(p->time_constant[k])) return arrays * ROTORS + scalars + k;
    return -1;
}

void evaluate(Model *m, int log_all) {
    char text[MESSAGE_SIZE], names[512], a[64];
    RotorsPoint *next = &m->cache.points[1 - m->cache.held]; /* the held point stays until this one is good */
    int i;
    /* the inputs as set (checked next): copied only where a value was set since, not at a step's own evaluation */
    if (m->cache.chain.inputs_new)
        from_values(m->s.values, SOURCE_INPUTS, (char *)&m->cache.inputs, FIRST_INPUT, FIRST_OUTPUT);
    if (!inputs_checked(m, log_all)) return;
    rotors_point(&m->cache.chain.spec, &m->cache.chain.derived, &m->cache.rotors, &m->cache.inputs, m->s.state.speed,
                 battery_voltage(&m->cache.chain.spec, &m->s.state.flight), next);
    i = first_not_finite(next, rotor_count(&m->cache.chain.spec));
    if (i >= 0) {
        snprintf(names, sizeof names, "field %d", i);
        snprintf(text, sizeof text, MSG_ROTORS_NOT_FINITE, names, repr(a, sizeof a, next->battery_voltage));
        note_problem(m, log_all, text);
        return;
    }
    keep_good(m);
    m->cache.good_rotors = m->cache.rotors;
    m->cache.held = 1 - m->cache.held;
}

void refresh_outputs(Model *m) {
    FlightOutputs flight;
    if (!outputs_due(m)) return;
    flight = pack_outputs(&m->cache.chain.good_spec, &m->s.state.flight, held(m)->battery_current);
    write_outputs(m, held(m), &flight);
}

/* initialization ends: every problem of the parameters logged (STATUS_ERROR); the pack full to its initial state of
 * charge, the rotors at rotor.initial_speed */
Status initialize(Model *m) {
    int k;
    if (parameters_checked(m) != STATUS_OK) return STATUS_ERROR;
    m->s.state.flight = initial_state(&m->cache.chain.spec);
    for (k = 0; k < ROTORS; k++)
        m->s.state.speed[k] = k < rotor_count(&m->cache.chain.spec)
                                  ? m->s.values[VR_ROTOR__INITIAL_SPEED] * VARIABLES[VR_ROTOR__INITIAL_SPEED].to_si
                                  : 0.0;
    evaluate(m, 0);
    return STATUS_OK;
}

/* ---- Co-Simulation: RK2 in sub-steps ------------------------------------------------------- */
/* d(speeds)/dt and the battery current at speeds w (held at 0 or above) and the charge drawn */
static double rates(const Model *m, const double *w, double used, double *dw) {
    const Cache *c = &m->cache;
    FlightState flight = m->s.state.flight;
    double held[ROTORS];
    int k;
    for (k = 0; k < ROTORS; k++) held[k] = w[k] > 0 ? w[k] : 0.0;
    flight.used_charge = used;
    return rotors_rates(&c->chain.good_spec, &c->chain.good_derived, &c->good_rotors, &c->inputs, held,
                        battery_voltage(&c->chain.good_spec, &flight), dw);
}

/* one midpoint sub-step of h from w and the charge drawn, given their rates k1, q1 there */
static void rk2(const Model *m, double *w, double *used, double h, const double *k1, double q1) {
    double k2[ROTORS], y[ROTORS], q2;
    int k;
    for (k = 0; k < ROTORS; k++) y[k] = w[k] + 0.5 * h * k1[k];
    q2 = rates(m, y, *used + 0.5 * h * q1, k2);
    for (k = 0; k < ROTORS; k++) {
        w[k] = w[k] + h * k2[k];
        if (w[k] < 0) w[k] = 0.0;
    }
    *used = *used + h * q2;
}

/* the sub-steps of a step of h: equal, none longer than MAX_SUBSTEP nor TAU_FRACTION of a time constant of the rotors
 * at the point (the step's start) */
static int substeps(const Model *m, const RotorsPoint *start, double h) {
    double longest = MAX_SUBSTEP;
    int k, n = rotor_count(&m->cache.chain.good_spec);
    for (k = 0; k < n; k++)
        if (TAU_FRACTION * start->time_constant[k] < longest) longest = TAU_FRACTION * start->time_constant[k];
    return (int)ceil(h / longest);
}

/* refused (STATUS_DISCARD) on bad inputs or an empty battery, stopped (STATUS_DISCARD) where the battery empties */
Status step(Model *m, double time, double step_size) {
    FlightState *f = &m->s.state.flight;
    double initial, reserve, h, k1[ROTORS], q1;
    int n, j;
    if (step_allowed(m, f, time) != STATUS_OK) return STATUS_DISCARD;
    initial = initial_charge(&m->cache.chain.good_spec);
    reserve = reserve_charge(&m->cache.chain.good_spec);
    /* the first stage is the point step_allowed left evaluated at the step's start (the speeds, the charge and
     * the inputs as they are): what rates would compute there */
    for (j = 0; j < ROTORS; j++) k1[j] = held(m)->acceleration[j];
    q1 = held(m)->battery_current;
    n = substeps(m, held(m), step_size);
    h = step_size / n;
    for (j = 0; j < n; j++) {
        double before = f->used_charge, at;
        if (j > 0) q1 = rates(m, m->s.state.speed, f->used_charge, k1);
        rk2(m, m->s.state.speed, &f->used_charge, h, k1, q1);
        at = time + j * h;
        if (f->used_charge >= initial && f->used_charge > before) { /* empty within this sub-step */
            double when = at + h * (initial - before) / (f->used_charge - before);
            f->used_charge = initial;
            f->empty = f->reserve_reached = 1;
            m->cache.chain.dirty = 1;
            return emptied(m, when, held(m)->battery_current);
        }
        if (!f->reserve_reached && initial - f->used_charge <= reserve && f->used_charge > before) {
            f->reserve_reached = 1;
            reserve_reached(m, at + h * (initial - reserve - before) / (f->used_charge - before));
        }
    }
    m->cache.chain.dirty = 1; /* the speeds and the charge moved */
    m->last_successful_time = time + step_size;
    return STATUS_OK;
}

/* ---- Model Exchange: the speeds [rpm] and the charge drawn [C] as continuous states ---------- */
static double rpm(void) { return VARIABLES[VR_ROTOR_1__SPEED].to_si; } /* [rad/s] per rpm */

Status derivatives(Model *m, double *dx) {
    int k, empty = m->s.state.flight.empty;
    Status status = derivatives_allowed(m);
    if (status != STATUS_OK) return status;
    for (k = 0; k < ROTORS; k++) dx[k] = empty ? 0.0 : held(m)->acceleration[k] / rpm();
    dx[ROTORS] = empty ? 0.0 : held(m)->battery_current;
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
    m->cache.chain.dirty = 1;
}

/* The nominal sizes of the states, for the solver's error control: the motor's no-load speed K_V0 U_b [rpm], the
 * capacity [C]. */
void state_nominals(const Model *m, double *nominal) {
    int k;
    for (k = 0; k < ROTORS; k++) nominal[k] = m->s.values[VR_MOTOR__KV] * m->s.values[VR_BATTERY__VOLTAGE];
    nominal[ROTORS] = m->s.values[VR_BATTERY__CAPACITY] * VARIABLES[VR_BATTERY__CAPACITY].to_si;
}

int event_update(Model *m, int *changed) {
    int empty = charge_event_update(m, &m->s.state.flight, m->cache.chain.good ? held(m)->battery_current : 0.0,
                                    changed);
    m->cache.chain.dirty = 1;
    return empty;
}
