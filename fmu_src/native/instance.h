/* One instance of the native FMU: its values, flight state and evaluation cache (Model), shared by
 * the generic FMI 2 glue (fmi2.c) and the model's own policy (policy.c: what is checked, when the
 * chain is evaluated, what is said). No globals: every instance is its own Model. */
#ifndef MULTICOPTER_INSTANCE_H
#define MULTICOPTER_INSTANCE_H

#include <stdint.h>

#include "fmi2Functions.h"
#include "model.h"
#include "variables.h"

#define MESSAGE_SIZE 2048
#define REFUSAL_SIZE 4096

typedef enum { INSTANTIATED, INITIALIZATION, STEPPING, TERMINATED } Mode;

enum { LOG_WARNING, LOG_DISCARD, LOG_ERROR, LOG_FATAL, LOG_ALL, N_CATEGORIES };
extern const char *const CATEGORIES[N_CATEGORIES];

/* What a saved FMU state holds: the values and what evolves. */
typedef struct {
    double values[N_VARIABLES]; /* parameters and inputs, in the FMU's units (outputs unused) */
    FlightState state;
    char refusal[REFUSAL_SIZE]; /* why every step is refused; empty when none */
} Saved;

/* A serialized state: this header, then the Saved struct. Fixed widths, so that linux64 and win64
 * (where long is 4 bytes) write the same bytes; the version changes with Saved's layout. */
typedef struct {
    char magic[8];     /* "MCPS" and the format version */
    uint64_t size;     /* sizeof(Saved) */
    uint64_t checksum; /* of the variable table: a state of another build of the FMU is refused */
} SerialHeader;

#define SERIAL_MAGIC "MCPSv2"

typedef struct {
    Saved s;
    Mode mode;
    fmi2CallbackFunctions callbacks;
    char instance_name[256];
    int logging[N_CATEGORIES];
    /* evaluation */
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
    int outputs_fresh;         /* outputs[] holds the outputs at the present values and state */
    double outputs[N_VARIABLES];
    double last_successful_time;
} Model;

/* policy.c */
void log_message(Model *m, fmi2Status status, const char *format, ...);
const char *repr(char *buffer, size_t size, double x);
const char *g(char *buffer, size_t size, double x);
double clamped_input(Model *m, const Variable *v, double value);
fmi2Status initialize(Model *m);
void refresh_outputs(Model *m);
fmi2Status step(Model *m, double time, double step_size);

#endif
