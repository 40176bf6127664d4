/* The rotor-level FMU's part of the native glue's instance (instance.h): each rotor's speed and the pack's charge,
 * saved with the values, and what rotors.c evaluated from them. */
#ifndef FMU_CONFIG_H
#define FMU_CONFIG_H

#include "cache.h"
#include "rotor.h"

#define MODEL_EXCHANGE 1
#define N_STATES (ROTORS + 1)  /* Model Exchange: rotor[k].speed [rpm] for k = 1 ... ROTORS, charge_drawn [C] */
#define N_EVENT_INDICATORS 2   /* the charge above the reserve, the charge left [C] */

typedef struct {
    FlightState flight;        /* the pack: the charge drawn, the reserve and the empty battery (distance unused) */
    double speed[ROTORS];      /* [rad/s] */
} State;

typedef struct {
    ChainCache chain;          /* the vehicle and the problems (chain.c) */
    Rotors rotors, good_rotors; /* the rotors' parameters: present, and at the last good values */
    RotorInputs inputs;
    RotorsPoint points[2];     /* points[held]: at the last good values; the other the next evaluation's */
    int held;
} Cache;

#endif
