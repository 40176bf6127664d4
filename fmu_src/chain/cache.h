/* What the Cache of every FMU on the propulsion chain holds (its config.h: the Cache's member `chain`): the vehicle of
 * the present parameters and of the last good values, and the present values' problems. chain.c keeps it. */
#ifndef FMU_CHAIN_CACHE_H
#define FMU_CHAIN_CACHE_H

#include "messages.h"
#include "model.h"
#include "variables.h" /* FIRST_INPUT, FIRST_OUTPUT */

typedef struct {
    int spec_stale;            /* a parameter changed since the spec was built */
    int spec_new;              /* the spec was built since good_spec was kept */
    Propulsion spec;
    Derived derived;
    int dirty;                 /* a value (or a state) changed since the point was evaluated */
    int inputs_new;            /* a value was set since the inputs' ranges were last found good */
    int inputs_good;           /* checked_inputs holds inputs found in range */
    double checked_inputs[FIRST_OUTPUT - FIRST_INPUT]; /* the inputs as last found in range */
    int good;                  /* good_* hold the spec and point at the last good values */
    Propulsion good_spec;
    Derived good_derived;
    int problems;              /* how many problems the present values have; the first is kept */
    char problem[MESSAGE_SIZE];
} ChainCache;

#endif
