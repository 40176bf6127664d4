/* The propulsion FMU's part of the native glue's instance (instance.h): its flight state, saved with the values, and
 * what policy.c evaluated from them. */
#ifndef FMU_CONFIG_H
#define FMU_CONFIG_H

#include "cache.h"

#define MODEL_EXCHANGE 1
#define N_STATES 2           /* Model Exchange: charge_drawn [C], distance [m] */
#define N_EVENT_INDICATORS 2 /* the charge above the reserve, the charge left [C] */

typedef FlightState State;

typedef struct {
    ChainCache chain;          /* the vehicle and the problems (chain.c) */
    OperatingPoint point;      /* at the last good values */
} Cache;

#endif
