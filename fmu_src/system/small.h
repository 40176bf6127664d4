/* A small FMI 2.0 co-simulation FMU of the closed-loop example (validation/systems): every variable is a
 * double in one array, by value reference; the model file (vertical.c, controller.c) says what a step
 * does and what the outputs are. Generated per model by fmu_src/build_system.py: variables.h (N_VALUES,
 * the VR_ names, INSTANTIATION_TOKEN) and variables.c (the VARIABLES table). */
#ifndef SMALL_H
#define SMALL_H

#include <stddef.h>

typedef enum { REAL, BOOLEAN } Kind;
typedef enum { PARAMETER, INPUT, OUTPUT, LOCAL } Role;

typedef struct {
    const char *name;
    Kind kind;
    Role role;
    double start;
    double low, high; /* the allowed range of parameters and inputs (outputs: unused) */
    const char *unit;
} Variable;

#include "variables.h"

extern const Variable VARIABLES[N_VALUES];

/* the model file's: outputs from parameters, inputs and states (no step taken); one step of h [s] from t.
 * Return 0, or write why not into why (at most size bytes) and return 1. */
void model_outputs(double *v, double time);
int model_step(double *v, double time, double h, char *why, size_t size);

#endif
