/* The propulsion chain and the flight model of [1] (see model.h): one section per Python module
 * of fmu_src/multicopter, each function beside the one it mirrors. The readings of the paper and
 * the departures from it are the Python package's, documented there and in README.md.
 * One piece: the model's C arithmetic, read against the Python package section by section; split by module it
 * would only gain headers. */
#include "model.h"

#include <math.h>
#include <string.h>


/* ---- atmosphere.py ------------------------------------------------------------------------ */
#define STANDARD_PRESSURE 101325.0 /* [Pa] */
#define STANDARD_DENSITY 1.293     /* [kg/m3] */

static double air_pressure(double altitude, double temperature) {
    return STANDARD_PRESSURE * pow(1.0 - 0.0065 * altitude / (273.0 + temperature), 5.2561); /* [1] eq. (4) */
}

static double air_density(double altitude, double temperature) {
    double p = air_pressure(altitude, temperature);
    return 273.0 * p / (STANDARD_PRESSURE * (273.0 + temperature)) * STANDARD_DENSITY; /* [1] eq. (3) */
}

/* ---- propeller.py ------------------------------------------------------------------------- */
static double blade_angle(double diameter, double pitch) {
    return atan(pitch / (PI * diameter)); /* [1] eq. (44) */
}

static double absolute_angle_of_attack(const Propulsion *s) {
    return s->downwash_factor * blade_angle(s->diameter, s->pitch) - s->zero_lift_angle; /* [1] eqs. (45)-(46) */
}

static double thrust_coefficient(const Propulsion *s) {
    double alpha = absolute_angle_of_attack(s);
    return 0.25 * pow(PI, 3) * s->area_correction * square(s->position_coefficient) * s->blade_count
           * s->lift_slope * alpha / (PI * s->aspect_ratio + s->lift_slope); /* [1] eq. (6) */
}

static double blade_drag_coefficient(const Propulsion *s) {
    double alpha = absolute_angle_of_attack(s);
    return s->zero_lift_drag + PI * s->aspect_ratio * square(s->lift_slope) / s->oswald_factor
           * square(alpha) / square(PI * s->aspect_ratio + s->lift_slope); /* [1] eq. (7) */
}

static double torque_coefficient(const Propulsion *s) {
    return pow(PI, 2) * blade_drag_coefficient(s) * square(s->position_coefficient) * s->area_correction
           * square(s->blade_count) / (8.0 * s->aspect_ratio); /* [1] eq. (6), not eq. (53)'s 1/84 */
}

/* The powers of the diameter come in precomputed (Derived): D4 = D_p^4, D5 = D_p^5. */
double thrust(double ct, double density, double speed, double diameter4) {
    return ct * density * square(speed / (2 * PI)) * diameter4; /* [1] eq. (1) */
}

double torque(double cm, double density, double speed, double diameter5) {
    return cm * density * square(speed / (2 * PI)) * diameter5; /* [1] eq. (2) */
}

static double speed_for_thrust(double required, double ct, double density, double diameter4) {
    return 2 * PI * sqrt(required / (density * diameter4 * ct)); /* [1] eqs. (25), (38) */
}

/* propeller.climb_power: momentum theory in axial climb; hover power (0 more) in descent */
double climb_power(double thrust, double climb_rate, double density, double diameter) {
    double v_h = sqrt(thrust / (2 * density * PI * square(diameter) / 4)); /* hover induced velocity [m/s] */
    double excess = climb_rate / 2 + sqrt(square(climb_rate) / 4 + square(v_h)) - v_h;
    return climb_rate > 0 ? thrust * excess : 0.0;
}

/* propeller.forward_flight_power: Glauert's inflow by Newton from v_h, T (v_z + v_i - v_h), the air's speed v_x in
 * the disc and v_z through it */
double inflow_power(double thrust, double v_x, double v_z, double density, double diameter) {
    double v_h = sqrt(thrust / (2 * density * PI * square(diameter) / 4));
    double v = v_h, root, slope;
    int k;
    for (k = 0; k < INFLOW_ITERATIONS; k++) {
        root = sqrt(square(v_x) + square(v_z + v));
        slope = root + v * (v_z + v) / root;
        v = v - (v * root - square(v_h)) / slope;
    }
    return thrust * (v_z + v - v_h);
}

/* the same, at an airspeed and pitch: v_x = V cos(theta) in the disc, v_z = V sin(theta) through it */
static double forward_flight_power(double thrust, double airspeed, double pitch, double density, double diameter) {
    return inflow_power(thrust, airspeed * cos(pitch), airspeed * sin(pitch), density, diameter);
}

/* propeller.tabulated: linear between the points in use, the ends held */
static double tabulated(double x, int n, const double *xs, const double *ys) {
    int j = 0, k, top = n - 2 > 0 ? n - 2 : 0;
    if (n < 2) return ys[0];
    x = minimum(maximum(x, xs[0]), xs[n - 1]);
    for (k = 0; k < n; k++) j += xs[k] <= x;
    j = j - 1 < 0 ? 0 : (j - 1 > top ? top : j - 1);
    k = j + 1 < TABLE_POINTS ? j + 1 : TABLE_POINTS - 1;
    return ys[j] + (ys[k] - ys[j]) / (xs[k] - xs[j]) * (x - xs[j]);
}

/* propeller.reynolds_ratio: n D^2 / (n_ref D_ref^2), held within [1e-3, 1e3] */
static double reynolds_ratio(double speed, const Propulsion *s) {
    double ratio = (speed / s->reynolds_speed) * square(s->diameter / s->reynolds_diameter);
    return minimum(maximum(ratio, REYNOLDS_RATIO_LOW), REYNOLDS_RATIO_HIGH);
}

/* ---- motor.py ----------------------------------------------------------------------------- */
static double back_emf_constant(const Propulsion *s) {
    return (s->no_load_voltage - s->no_load_current * s->motor_resistance)
           / (s->kv * s->no_load_voltage); /* [1] eq. (61); K_T = K_E in SI units, eqs. (62)-(63) */
}

static double motor_current(double load_torque, double torque_const, double no_load_current) {
    return load_torque / torque_const + no_load_current; /* [1] eq. (57) */
}

static double motor_voltage(double speed, double current, double back_emf_const, double resistance) {
    return back_emf_const * speed + current * resistance; /* [1] eq. (59) */
}

/* ---- esc.py ------------------------------------------------------------------------------- */
static double equivalent_dc_voltage(double motor_volt, double motor_curr, double esc_resistance) {
    return motor_volt + motor_curr * esc_resistance; /* [1] eq. (12) */
}

static double duty_cycle(double output_voltage, double supply_voltage) {
    return output_voltage / supply_voltage; /* [1] eqs. (13), (18) */
}

/* sigma (U_b - R_b (n_r sigma I_m + I_control)) = U_eo, the smaller root; inf where none. */
static double loaded_duty_cycle(double output_voltage, double motor_curr, double rotor_count,
                                double battery_voltage, double battery_resistance, double controller_current) {
    double supply = battery_voltage - battery_resistance * controller_current;
    double quad = battery_resistance * rotor_count * motor_curr;
    double disc = square(supply) - 4.0 * quad * output_voltage;
    double sigma = 2.0 * output_voltage / (supply + sqrt(maximum(disc, 0.0)));
    return (disc < 0 || supply <= 0) ? INFINITY : sigma;
}

double esc_current(double duty, double motor_curr) { return duty * motor_curr; } /* [1] eqs. (14), (19) */

double esc_input_voltage(double battery_voltage, double battery_curr, double battery_resistance) {
    return battery_voltage - battery_curr * battery_resistance; /* [1] eqs. (16), (20) */
}

/* ---- battery.py --------------------------------------------------------------------------- */
static double battery_current(double esc_curr, double rotor_count, double controller_current) {
    return rotor_count * esc_curr + controller_current; /* [1] eq. (17) */
}

static double endurance(double charge, double reserve, double battery_curr) {
    double usable = maximum(charge - reserve, 0.0);
    return usable > 0 ? usable / battery_curr : 0.0; /* [1] eq. (22) */
}

double max_battery_current(double capacity, double max_discharge_rate) {
    return capacity * max_discharge_rate; /* [1] eq. (23) */
}

/* battery.cell_voltage: E after drawing the fraction x of the capacity, Tremblay & Dessaint (2009) */
static double cell_voltage(double x, const Propulsion *s) {
    double a = s->cell_full_voltage - s->cell_exponential_voltage; /* A */
    double e0 = s->cell_full_voltage - a;                          /* E0 */
    double kq = (e0 + a * exp(-3 * s->cell_nominal_charge / s->cell_exponential_charge) - s->cell_nominal_voltage)
                * (1 - s->cell_nominal_charge) / s->cell_nominal_charge; /* K Q, from E(f_nom Q) = V_nom */
    return e0 - kq * x / (1 - x) + a * exp(-3 * x / s->cell_exponential_charge);
}

/* ---- airframe.py -------------------------------------------------------------------------- */
/* The pitch comes in as its cosine, sine and tangent, each evaluated once per operating point. */
typedef struct {
    double cos, sin, tan;
} Attitude;

static Attitude attitude(double pitch) {
    Attitude a;
    a.cos = cos(pitch);
    a.sin = sin(pitch);
    a.tan = tan(pitch);
    return a;
}

static double rotor_thrust(double weight, double rotor_count, const Attitude *a) {
    return weight / (rotor_count * a->cos); /* [1] eqs. (24), (65) */
}

static double drag_coefficient(const Attitude *a, double c1, double c2) {
    return c1 * (1 - pow(a->cos, 3)) + c2 * (1 - pow(a->sin, 3)); /* [1] eq. (67) */
}

static double forward_speed(double weight, const Attitude *a, double density, double area, double c1, double c2) {
    double cd = drag_coefficient(a, c1, c2);
    return sqrt(2 * weight * a->tan / (density * area * cd)); /* [1] eq. (37) */
}

static double ground_speed(double airspeed, double head_wind) { return airspeed - head_wind; }

/* ---- powertrain.py ------------------------------------------------------------------------ */
/* Propulsion.coefficients: C_T and C_M at a speed */
void coefficients(const Propulsion *s, const Derived *d, double speed, double *ct, double *cm) {
    int n = (int)s->table_points;
    double ratio;
    *ct = d->thrust_coefficient;
    *cm = d->torque_coefficient;
    if (!d->speed_dependent) return;
    if (n > 0) {
        *ct = tabulated(speed, n, s->table_speed, s->table_thrust);
        *cm = tabulated(speed, n, s->table_speed, s->table_power) / (2 * PI);
    }
    ratio = reynolds_ratio(speed, s);
    *ct = *ct * pow(ratio, s->reynolds_thrust);
    *cm = *cm * pow(ratio, s->reynolds_power);
}

/* Propulsion.extrapolated */
int extrapolated(const Propulsion *s, double speed) {
    int n = (int)s->table_points;
    if (n > 0) return speed < s->table_speed[0] || speed > s->table_speed[n - 1];
    return s->data_speed_max > 0 && (speed < s->data_speed_min || speed > s->data_speed_max);
}

/* powertrain.settled_speed: the fixed point w = speed_at(C_T(w), C_M(w)); NaN where it does not settle */
typedef double (*SpeedAt)(const Propulsion *s, const Derived *d, double parameter, double ct, double cm);

static double settled_speed(const Propulsion *s, const Derived *d, SpeedAt speed_at, double parameter,
                            double start) {
    double w = start;
    int i;
    for (i = 0; i < SPEED_ITERATIONS; i++) {
        double ct, cm, next;
        int settled;
        coefficients(s, d, w, &ct, &cm);
        next = speed_at(s, d, parameter, ct, cm);
        settled = fabs(next - w) <= SPEED_TOLERANCE * fabs(next);
        w = next;
        if (settled) return w;
    }
    return NAN;
}

Derived derived(const Propulsion *spec) {
    Derived d;
    d.density = air_density(spec->altitude, spec->temperature);
    /* powertrain.Propulsion: a given C_T, or C_P (as C_M = C_P / (2 pi)), replaces eq. (6) where set */
    d.thrust_coefficient = spec->given_thrust_coefficient > 0 ? spec->given_thrust_coefficient : thrust_coefficient(spec);
    d.torque_coefficient = spec->given_power_coefficient > 0 ? spec->given_power_coefficient / (2 * PI)
                                                             : torque_coefficient(spec);
    d.speed_dependent = spec->table_points > 0 || spec->reynolds_thrust != 0 || spec->reynolds_power != 0;
    d.back_emf_constant = back_emf_constant(spec);
    d.diameter4 = pow(spec->diameter, 4);
    d.diameter5 = pow(spec->diameter, 5);
    return d;
}

static OperatingPoint point_at(const Propulsion *s, const Derived *d, double speed, double duty, double weight,
                               const Attitude *a, int saturated, double climb_torque, double head_wind) {
    OperatingPoint p;
    double ct, cm, m, t, ke = d->back_emf_constant;
    double i_m, u_m, i_e, i_b, u_e, i_b_max, power;
    coefficients(s, d, speed, &ct, &cm);
    m = torque(cm, d->density, speed, d->diameter5) + climb_torque;
    t = thrust(ct, d->density, speed, d->diameter4);
    i_m = motor_current(m, ke, s->no_load_current);
    u_m = motor_voltage(speed, i_m, ke, s->motor_resistance);
    i_e = esc_current(duty, i_m);
    i_b = battery_current(i_e, s->rotor_count, s->controller_current);
    u_e = esc_input_voltage(s->battery_voltage, i_b, s->battery_resistance);
    i_b_max = max_battery_current(s->capacity, s->max_discharge_rate);
    power = s->battery_voltage * i_b; /* [W], zero too when an empty pack gives no voltage */
    p.motor_speed = speed;
    p.thrust = t;
    p.total_thrust = s->rotor_count * t;
    p.torque = m;
    p.motor_voltage = u_m;
    p.motor_current = i_m;
    p.duty_cycle = duty;
    p.esc_voltage = u_e;
    p.esc_current = i_e;
    p.battery_current = i_b;
    p.battery_voltage = s->battery_voltage;
    p.efficiency = power > 0 ? s->rotor_count * m * speed / power : 0.0; /* [1] eq. (32) */
    p.forward_speed = forward_speed(weight, a, d->density, s->frontal_area, s->drag_c1, s->drag_c2);
    p.ground_speed = ground_speed(p.forward_speed, head_wind);
    p.motor_overcurrent = i_m > s->motor_max_current;
    p.esc_overcurrent = i_e > s->esc_max_current;
    p.battery_overcurrent = s->max_discharge_rate > 0 && i_b > i_b_max;
    p.throttle_saturated = saturated;
    p.propeller_extrapolated = d->speed_dependent && extrapolated(s, speed);
    return p;
}

/* K_E w + R I_m(w) = sigma U, a quadratic in w ([1] eqs. (30), (33); powertrain._throttle_speed), C_M held. */
static double throttle_speed_at(const Propulsion *s, const Derived *d, double duty, double ct, double cm) {
    double ke = d->back_emf_constant;
    double k = d->density * d->diameter5 * cm / pow(2 * PI, 2);
    double r = s->motor_resistance + s->esc_resistance;
    double u = s->battery_voltage;
    double drive, a;
    if (s->loaded_supply != 0) {
        r = r + square(duty) * s->battery_resistance * s->rotor_count;
        u = u - s->battery_resistance * s->controller_current;
    }
    drive = maximum(duty * u - r * s->no_load_current, 0.0);
    a = r * k / ke;
    (void)ct;
    return 2 * drive / (ke + sqrt(square(ke) + 4 * a * drive));
}

/* powertrain.throttle_speed */
static double throttle_speed(const Propulsion *s, const Derived *d, double duty) {
    double speed = throttle_speed_at(s, d, duty, d->thrust_coefficient, d->torque_coefficient);
    return d->speed_dependent ? settled_speed(s, d, throttle_speed_at, duty, speed) : speed;
}

/* propeller.speed_for_thrust at a constant C_T: the speed_at of a trim */
static double trim_speed_at(const Propulsion *s, const Derived *d, double required, double ct, double cm) {
    (void)s; (void)cm;
    return speed_for_thrust(required, ct, d->density, d->diameter4);
}

OperatingPoint throttle_point(const Propulsion *spec, const Derived *d, double duty, double weight, double pitch,
                              double head_wind) {
    Attitude a = attitude(pitch);
    return point_at(spec, d, throttle_speed(spec, d, duty), duty, weight, &a, 0, 0.0, head_wind);
}

/* powertrain.trim_point: a climb (and, with forward_inflow, the forward flight) keeps the thrust and adds Delta P / w to
 * the torque (powertrain.trim_duty_cycle) */
OperatingPoint trim_point(const Propulsion *s, const Derived *d, double weight, double pitch, double climb_rate,
                          double head_wind) {
    Attitude a = attitude(pitch);
    double t = rotor_thrust(weight, s->rotor_count, &a);
    double speed = speed_for_thrust(t, d->thrust_coefficient, d->density, d->diameter4);
    double ct, cm, extra, climb_torque, m, ke = d->back_emf_constant, i_m, u_m, u_eo, duty;
    int saturated;
    if (d->speed_dependent) speed = settled_speed(s, d, trim_speed_at, t, speed);
    coefficients(s, d, speed, &ct, &cm);
    extra = climb_power(t, climb_rate, d->density, s->diameter);
    if (s->forward_inflow != 0)
        extra = extra + s->inflow_factor * forward_flight_power(
            t, forward_speed(weight, &a, d->density, s->frontal_area, s->drag_c1, s->drag_c2), pitch, d->density,
            s->diameter);
    climb_torque = extra / speed;
    m = torque(cm, d->density, speed, d->diameter5) + climb_torque; /* [1] (25), (39) */
    i_m = motor_current(m, ke, s->no_load_current); /* [1] eq. (26) */
    u_m = motor_voltage(speed, i_m, ke, s->motor_resistance);
    u_eo = equivalent_dc_voltage(u_m, i_m, s->esc_resistance);
    duty = s->loaded_supply != 0
                      ? loaded_duty_cycle(u_eo, i_m, s->rotor_count, s->battery_voltage, s->battery_resistance,
                                          s->controller_current)
                      : duty_cycle(u_eo, s->battery_voltage); /* [1] eqs. (18), (27) */
    saturated = duty > 1;
    if (saturated) { /* full throttle's point: the thrust falls short, the climb is not flown */
        speed = throttle_speed(s, d, 1.0);
        duty = minimum(duty, 1.0);
        climb_torque = 0.0;
    }
    return point_at(s, d, speed, duty, weight, &a, saturated, climb_torque, head_wind);
}

/* ---- flight.py ---------------------------------------------------------------------------- */
double battery_voltage(const Propulsion *spec, const FlightState *state) {
    double drawn;
    if (spec->discharge_curve == 0) return spec->battery_voltage;
    drawn = (spec->capacity - remaining_charge(spec, state)) / spec->capacity;
    return spec->cell_count * maximum(cell_voltage(drawn, spec), 0.0); /* no negative voltage: 0 at empty */
}

OperatingPoint operating_point(const Propulsion *spec, const Derived *d, const FlightState *state,
                               const Inputs *in) {
    Propulsion at_charge;
    if (spec->discharge_curve != 0) { /* the chain at the present battery voltage */
        at_charge = *spec;
        at_charge.battery_voltage = battery_voltage(spec, state);
        spec = &at_charge;
    }
    return in->trim ? trim_point(spec, d, in->weight, in->pitch, in->climb_rate, in->head_wind)
                    : throttle_point(spec, d, in->throttle, in->weight, in->pitch, in->head_wind);
}

double initial_charge(const Propulsion *spec) { return spec->initial_state_of_charge * spec->capacity; }

double reserve_charge(const Propulsion *spec) { return spec->reserve_fraction * spec->capacity; }

double remaining_charge(const Propulsion *spec, const FlightState *state) {
    return maximum(initial_charge(spec) - state->used_charge, 0.0);
}

FlightState initial_state(const Propulsion *spec) {
    FlightState state = {0.0, 0.0, 0, 0, 0, 0};
    state.reserve_reached = remaining_charge(spec, &state) <= reserve_charge(spec);
    return state;
}

StepEvents advance(const Propulsion *spec, FlightState *state, const OperatingPoint *point, double step,
                   double time) {
    StepEvents events = {NAN, NAN};
    double current = point->battery_current, speed = point->ground_speed;
    double remaining = remaining_charge(spec, state);
    double reserve = reserve_charge(spec);
    if (current * step >= remaining && current > 0) {
        double duration = remaining / current; /* until empty [s] */
        state->used_charge = initial_charge(spec);
        state->distance = state->distance + speed * duration;
        state->reserve_reached = state->empty = 1;
        events.empty_at = time + duration;
        return events;
    }
    state->used_charge = state->used_charge + current * step;
    state->distance = state->distance + speed * step;
    if (!state->reserve_reached && maximum(initial_charge(spec) - state->used_charge, 0.0) <= reserve) {
        state->reserve_reached = 1;
        events.reserve_at = time + (remaining - reserve) / current;
    }
    return events;
}

FlightOutputs flight_outputs(const Propulsion *spec, const FlightState *state, const OperatingPoint *point) {
    return pack_outputs(spec, state, point->battery_current);
}

FlightOutputs pack_outputs(const Propulsion *spec, const FlightState *state, double battery_curr) {
    FlightOutputs out;
    double remaining = remaining_charge(spec, state);
    out.remaining_capacity = remaining;
    out.state_of_charge = remaining / spec->capacity;
    out.remaining_endurance = endurance(remaining, reserve_charge(spec), battery_curr);
    out.distance = state->distance;
    out.charge_drawn = state->used_charge;
    out.reserve_reached = state->reserve_reached;
    return out;
}
