/* The policy the FMUs on the propulsion chain share (chain.c): see there. */
#ifndef FMU_CHAIN_H
#define FMU_CHAIN_H

#include "instance.h"

/* outputs[] from the policy's point and the pack's outputs, by the variable table's sources */
void write_outputs(Model *m, const void *point, const FlightOutputs *flight);
/* a problem of the present values: counted, the first kept; with log_all logged as an error and added to why every
 * step is refused (s.refusal) */
void note_problem(Model *m, int log_all, const char *text);
/* every parameter in its range, then the vehicle they make (spec, d) checked: each problem noted */
void check_parameters(Model *m, int log_all, Propulsion *spec, Derived *d);
/* Model Exchange: the reserve and the empty battery as event indicators, and their event update */
void charge_indicators(const Model *m, const FlightState *state, double *z);
int charge_event_update(Model *m, FlightState *state, double current, int *changed);

#endif
