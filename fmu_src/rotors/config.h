/* The rotor-level FMU's part of the native glue's instance (instance.h): each rotor's speed and the pack's charge,
 * saved with the values, and what rotors.c evaluated from them. */
#ifndef FMU_CONFIG_H
#define FMU_CONFIG_H

#include "model.h"

#define MODEL_EXCHANGE 1
#define N_STATES (ROTORS + 1)  /* Model Exchange: rotor[k].speed [rpm] for k = 1 ... ROTORS, charge_drawn [C] */
#define N_EVENT_INDICATORS 2   /* the charge above the reserve, the charge left [C] */

typedef struct {
    FlightState flight;        /* the pack: the charge drawn, the reserve and the empty battery (distance unused) */
    double speed[ROTORS];      /* [rad/s] */
} State;

typedef struct {
    int spec_stale;            /* a parameter changed since the spec was built */
    Propulsion spec;
    Derived derived;
    Rotors rotors;
    int dirty;                 /* a value or the state changed since the point was evaluated */
    int good;                  /* good_* hold the spec and point at the last good values */
    Propulsion good_spec;
    Derived good_derived;
    Rotors good_rotors;
    RotorInputs inputs;
    RotorsPoint point;
    int problems;              /* how many problems the present values have; the first is kept (chain.c) */
    char problem[MESSAGE_SIZE];
} Cache;

#endif
