/* The small FMUs' part of the native glue's instance (instance.h): Co-Simulation only; every value of the model,
 * outputs and locals included, is in the values, so what evolves beside them is the time. */
#ifndef FMU_CONFIG_H
#define FMU_CONFIG_H

#define MODEL_EXCHANGE 0
#define N_STATES 0
#define N_EVENT_INDICATORS 0

typedef struct {
    double time; /* the communication point the values are at [s] */
} State;

typedef struct {
    int unused; /* nothing is cached: the outputs are the model file's, from the values */
} Cache;

#endif
