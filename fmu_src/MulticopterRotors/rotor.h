/* The rotor-level model of MulticopterRotors (rotors.c): the propulsion chain of model.c per rotor, each rotor's speed
 * its own, one pack. No FMI here: numbers in, numbers out, in SI units. */
#ifndef MULTICOPTER_ROTOR_H
#define MULTICOPTER_ROTOR_H

#include "model.h"

/* the rotors' own parameters, in SI units */
typedef struct {
    double inertia;             /* J [kg.m2] */
    double direction[ROTORS];   /* +1 counter-clockwise seen from above, -1 clockwise */
} Rotors;

/* what drives each rotor: the duty cycle, the air's speed along its axis (up positive: a climb) and in its disc */
typedef struct {
    double throttle[ROTORS], axial_speed[ROTORS], edgewise_speed[ROTORS]; /* [1], [m/s], [m/s] */
} RotorInputs;

/* the rotors at their speeds and the pack; rotors above rotor_count all 0; the flags 0 or 1 */
typedef struct {
    double speed[ROTORS], acceleration[ROTORS];       /* [rad/s], [rad/s2] */
    double thrust[ROTORS], torque[ROTORS];            /* [N], reaction torque on the body about its up axis [N.m] */
    double motor_current[ROTORS], esc_current[ROTORS]; /* [A] */
    double motor_overcurrent[ROTORS], esc_overcurrent[ROTORS];
    double total_thrust, yaw_torque, battery_current, battery_voltage, esc_voltage; /* [N], [N.m], [A], [V], [V] */
    double battery_overcurrent, propeller_extrapolated;
    double time_constant[ROTORS]; /* [s]: each rotor's, J over the damping of its speed's equation */
} RotorsPoint;

/* the rotors at speeds (rad/s) on a pack at the voltage u_b [V], into *p */
void rotors_point(const Propulsion *spec, const Derived *d, const Rotors *rotors, const RotorInputs *inputs,
                  const double *speed, double u_b, RotorsPoint *p);

#endif
