/* The propulsion chain and the flight model of [1], in C99: a mirror of the Python package
 * fmu_src/multicopter (the reference). No FMI here: numbers in, numbers out.
 *
 * [1] D. Shi, X. Dai, X. Zhang, Q. Quan, "A Practical Performance Evaluation Method for Electric
 *     Multicopters", IEEE/ASME Trans. Mechatronics 22(3), 2017, doi:10.1109/TMECH.2017.2675913.
 *
 * Every quantity is in SI units. Each function keeps the Python code's order of operations, so
 * that the two agree to the last bits (the tests hold them to 1e-12 relative). */
#ifndef MULTICOPTER_MODEL_H
#define MULTICOPTER_MODEL_H

#include <stddef.h>

#include "sizes.h" /* generated: TABLE_POINTS and the like, from interface.py */

/* The vehicle: powertrain.Propulsion. Integer and Boolean parameters are held as doubles (0 or 1 for
 * Booleans), so that the variable table can map every parameter by its offset. */
typedef struct {
    double altitude, temperature;                      /* h [m], T_t [degC] */
    double rotor_count, frontal_area, drag_c1, drag_c2; /* n_r [1], S [m2], C_1, C_2 [1] */
    double controller_current;                         /* I_control [A] */
    double forward_inflow, inflow_factor;              /* momentum theory in forward flight: on (1) or off, k_f */
    double diameter, pitch, blade_count;               /* D_p [m], H_p [m], B_p [1] */
    double aspect_ratio, downwash_factor, area_correction, position_coefficient;
    double oswald_factor, zero_lift_drag, lift_slope, zero_lift_angle; /* [1], K_0 [1/rad], alpha_0 [rad] */
    double given_thrust_coefficient, given_power_coefficient; /* C_T, C_P measured or calibrated; 0: eq. (6) */
    double table_points;                               /* points of the measured table in use; 0: none */
    double reynolds_thrust, reynolds_power;            /* r_T, r_P of the Reynolds factor [1] */
    double reynolds_speed, reynolds_diameter;          /* n_ref [rad/s], D_ref [m] */
    double data_speed_min, data_speed_max;             /* [rad/s]: the calibrated model's data (max 0: none) */
    double table_speed[TABLE_POINTS], table_thrust[TABLE_POINTS], table_power[TABLE_POINTS]; /* [rad/s], C_T, C_P */
    double kv, motor_max_current, no_load_current, no_load_voltage, motor_resistance; /* K_V0 [rad/(s.V)] */
    double esc_max_current, esc_resistance, loaded_supply;
    double capacity, battery_voltage, battery_resistance, max_discharge_rate; /* C_b [C], K_b [1/s] */
    double reserve_fraction, initial_state_of_charge;
    double discharge_curve, cell_count;                /* the discharge curve: on (1) or off (0), n_s */
    double cell_full_voltage, cell_exponential_voltage, cell_exponential_charge; /* V_full, V_exp [V], f_exp */
    double cell_nominal_voltage, cell_nominal_charge;  /* V_nom [V], f_nom */
} Propulsion;

/* What the Python code computes from the vehicle alone, evaluated here once per change of it: the
 * Propulsion properties, and the powers of D_p that eqs. (1)-(2) take. */
typedef struct {
    double density;            /* rho [kg/m3] */
    double thrust_coefficient; /* C_T [1], constant: the given one or eq. (6) */
    double torque_coefficient; /* C_M [1], likewise */
    int speed_dependent;       /* a table in use or a Reynolds factor: C_T, C_M at each speed */
    double back_emf_constant;  /* K_E [V.s/rad] */
    double diameter4, diameter5; /* D_p^4 [m4], D_p^5 [m5] */
} Derived;

/* powertrain.OperatingPoint, its fields in the same order; the four flags are 0 or 1. */
typedef struct {
    double motor_speed, thrust, total_thrust, torque, motor_voltage, motor_current, duty_cycle;
    double esc_voltage, esc_current, battery_current, battery_voltage, efficiency, forward_speed, ground_speed;
    double motor_overcurrent, esc_overcurrent, battery_overcurrent, throttle_saturated, propeller_extrapolated;
} OperatingPoint;

/* flight.FlightState */
typedef struct {
    double used_charge; /* [C] */
    double distance;    /* [m] */
    int reserve_reached, empty, saturated;
    int unused;         /* 0: no padding, so that a saved state has no undefined bytes */
} FlightState;

/* The outputs of flight.outputs that follow the flight state, in SI units. */
typedef struct {
    double remaining_capacity;  /* [C] */
    double state_of_charge;     /* [1] */
    double remaining_endurance; /* [s], [1] eq. (22) */
    double distance;            /* [m] */
    double charge_drawn;        /* [C] */
    double reserve_reached;     /* 0 or 1 */
} FlightOutputs;

/* flight.StepEvents: times [s], NaN where nothing happened. */
typedef struct {
    double reserve_at, empty_at;
} StepEvents;

/* powertrain.Propulsion's properties */
Derived derived(const Propulsion *spec);

/* powertrain.trim_point and powertrain.throttle_point */
OperatingPoint trim_point(const Propulsion *spec, const Derived *d, double weight, double pitch, double climb_rate,
                          double head_wind);
OperatingPoint throttle_point(const Propulsion *spec, const Derived *d, double duty, double weight, double pitch,
                              double head_wind);

/* The FMU's inputs (flight.operating_point's mapping) */
typedef struct {
    int trim;
    double throttle, weight, pitch, climb_rate, head_wind;
} Inputs;

/* flight */
double battery_voltage(const Propulsion *spec, const FlightState *state);
OperatingPoint operating_point(const Propulsion *spec, const Derived *d, const FlightState *state,
                               const Inputs *inputs);
double initial_charge(const Propulsion *spec);
double reserve_charge(const Propulsion *spec);
double remaining_charge(const Propulsion *spec, const FlightState *state);
FlightState initial_state(const Propulsion *spec);
StepEvents advance(const Propulsion *spec, FlightState *state, const OperatingPoint *point, double step,
                   double time);
FlightOutputs flight_outputs(const Propulsion *spec, const FlightState *state, const OperatingPoint *point);
FlightOutputs pack_outputs(const Propulsion *spec, const FlightState *state, double battery_current);

/* ---- what other C models build on (the rotor-level model: fmu_src/MulticopterRotors/rotors.c) ---- */
#define PI 3.141592653589793 /* numpy.pi */

/* numpy's maximum and minimum: NaN wins (C's fmax and fmin would drop it). */
static inline double maximum(double a, double b) { return (a != a || b != b) ? a + b : (a >= b ? a : b); }
static inline double minimum(double a, double b) { return (a != a || b != b) ? a + b : (a <= b ? a : b); }
/* x ** 2 as numpy squares it: x * x, exactly */
static inline double square(double x) { return x * x; }

/* propeller.thrust, propeller.torque ([1] eqs. (1), (2)) */
double thrust(double ct, double density, double speed, double diameter4);
double torque(double cm, double density, double speed, double diameter5);
/* propeller.climb_power, propeller.inflow_power: momentum theory in a climb, Glauert's inflow in forward flight */
double climb_power(double thrust, double climb_rate, double density, double diameter);
double inflow_power(double thrust, double v_x, double v_z, double density, double diameter);
/* esc.esc_current, esc.esc_input_voltage, battery.max_battery_current ([1] eqs. (14), (16), (19)) */
double esc_current(double duty, double motor_curr);
double esc_input_voltage(double battery_voltage, double battery_curr, double battery_resistance);
double max_battery_current(double capacity, double max_discharge_rate);
/* Propulsion.coefficients (C_T and C_M at a speed) and Propulsion.extrapolated */
void coefficients(const Propulsion *s, const Derived *d, double speed, double *ct, double *cm);
int extrapolated(const Propulsion *s, double speed);

#endif
