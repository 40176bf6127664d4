/* The policy the FMUs on the propulsion chain share (chain.c): see there. */
#ifndef FMU_CHAIN_H
#define FMU_CHAIN_H

#include "instance.h"

/* ---- what each chain FMU's policy defines, and chain.c calls ---- */
/* the present values evaluated into the cache (its point, the good spec), every problem noted; begins with
 * inputs_checked */
void evaluate(Model *m, int log_all);
/* the FMU's own checks of its parameters, past the vehicle's (check_parameters): each problem noted */
void check_own_parameters(Model *m, int log_all);

/* ---- what chain.c gives them ---- */
/* outputs[] from the policy's point and the pack's outputs, by the variable table's sources */
void write_outputs(Model *m, const void *point, const FlightOutputs *flight);
/* a problem of the present values: counted, the first kept; with log_all logged as an error and added to why every
 * step is refused (s.refusal) */
void note_problem(Model *m, int log_all, const char *text);
/* evaluate's beginning: the vehicle rebuilt and checked where a parameter changed, the inputs checked where a value
 * was set since they were last found in range; 1 when the present values have no problem */
int inputs_checked(Model *m, int log_all);
/* evaluate's end: the present spec kept as the last good one */
void keep_good(Model *m);
/* refresh_outputs' beginning: 0 when outputs[] is fresh or holds only zeros (no good values yet), else 1: outputs[] to
 * be written from the last good point */
int outputs_due(Model *m);
/* initialize's beginning: every problem of the parameters logged; STATUS_ERROR on any, else STATUS_OK */
Status parameters_checked(Model *m);
/* a step's or the derivatives' beginning: refused, and said, after bad parameters (STATUS_ERROR: derivatives only),
 * on an empty battery (steps only) or on bad inputs (STATUS_DISCARD); else STATUS_OK */
Status step_allowed(Model *m, const FlightState *flight, double time);
Status derivatives_allowed(Model *m);
/* a step's end: the battery emptied at `when` [s] at `current` [A] (said, STATUS_DISCARD), the reserve reached */
Status emptied(Model *m, double when, double current);
void reserve_reached(Model *m, double when);
/* Model Exchange: the reserve and the empty battery as event indicators, and their event update */
void charge_indicators(const Model *m, const FlightState *state, double *z);
int charge_event_update(Model *m, FlightState *state, double current, int *changed);

#endif
