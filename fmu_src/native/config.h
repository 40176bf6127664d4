/* The propulsion FMU's part of the native glue's instance (instance.h): its flight state, saved with the values, and
 * what policy.c evaluated from them. */
#ifndef FMU_CONFIG_H
#define FMU_CONFIG_H

#include "model.h"

#define MODEL_EXCHANGE 1
#define N_STATES 2           /* Model Exchange: charge_drawn [C], distance [m] */
#define N_EVENT_INDICATORS 2 /* the charge above the reserve, the charge left [C] */

typedef FlightState State;

typedef struct {
    int spec_stale;            /* a parameter changed since the spec was built */
    Propulsion spec;
    Derived derived;
    int dirty;                 /* a value changed since the operating point was evaluated */
    int good;                  /* good_* hold the spec and point at the last good values */
    Propulsion good_spec;
    Derived good_derived;
    OperatingPoint point;
    int problems;              /* how many problems the present values have; the first is kept */
    char problem[MESSAGE_SIZE];
} Cache;

#endif
