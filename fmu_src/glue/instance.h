/* One instance of a native FMU (Model): its values, what its model keeps between steps and its evaluation cache,
 * shared by the FMI glue of each standard (fmi2.c, fmi3.c), the generic handling both share (glue.c: values,
 * logging, range checks, saved states) and the FMU's own policy (what is checked, when the model is evaluated, what a
 * step does and says), which its folder of fmu_src brings. Every native FMU the project builds has this glue; what
 * differs is its config.h and its policy, as the Reference FMUs' models differ by their config.h and model.c.
 *
 * A model's config.h gives the glue
 *   State        what evolves beside the values, saved with them (a struct of fixed-width fields, no padding);
 *   Cache        what the policy evaluated from the values and state: not saved, rebuilt after a restore;
 *   N_STATES, N_EVENT_INDICATORS   Model Exchange's sizes; MODEL_EXCHANGE 1 where the model has it.
 * No FMI header here: the glue wraps a Model with its host's callbacks. No globals: every instance is its own
 * Model. */
#ifndef FMU_INSTANCE_H
#define FMU_INSTANCE_H

#include <stddef.h>
#include <stdint.h>

#define MESSAGE_SIZE 2048
#define REFUSAL_SIZE 4096

#include "variables.h"
#include "config.h"

/* FMI 2 and FMI 3 number their statuses alike: fmi2OK = fmi3OK = 0 ... fmi2Fatal = fmi3Fatal = 4 */
typedef enum { STATUS_OK, STATUS_WARNING, STATUS_DISCARD, STATUS_ERROR, STATUS_FATAL } Status;

typedef enum { INSTANTIATED, INITIALIZATION, STEPPING, EVENT_MODE, CONTINUOUS_MODE, TERMINATED } Mode;

/* in the order of the modelDescription's log categories (fmu_build/description.py: LOG_CATEGORIES), whose names
 * variables.h gives */
enum { LOG_WARNING, LOG_DISCARD, LOG_ERROR, LOG_FATAL, LOG_ALL, N_CATEGORIES };
extern const char *const CATEGORIES[N_CATEGORIES];

/* What a saved FMU state holds: the values and what evolves. */
typedef struct {
    double values[N_VARIABLES]; /* parameters, inputs and locals, in the FMU's units (outputs: the policy's) */
    State state;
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

typedef struct Model Model;
/* hands a finished message to the host's logger (the glue's: FMI 2 and FMI 3 loggers differ) */
typedef void (*Emit)(const Model *m, Status status, const char *category, const char *text);

struct Model {
    Saved s;
    Mode mode;
    int model_exchange;        /* instantiated for Model Exchange (else Co-Simulation) */
    double time;               /* Model Exchange: the time the host set [s] */
    Emit emit;                 /* NULL: the host gave no logger */
    char instance_name[256];
    int logging[N_CATEGORIES];
    int outputs_fresh;         /* outputs[] holds the outputs at the present values and state */
    double outputs[N_VARIABLES];
    double last_successful_time;
    Cache cache;               /* the policy's */
};

/* what changed, for the policy's cache (invalidate) */
typedef enum { CHANGED_ALL, CHANGED_PARAMETER, CHANGED_INPUT } Change;

/* the model's policy (policy.c, small.c) */
void invalidate(Model *m, Change change);
Status initialize(Model *m);
void refresh_outputs(Model *m); /* outputs[] at the present values and state; outputs_fresh */
Status step(Model *m, double time, double step_size); /* past do_step's checks */
int terminated(const Model *m);  /* the simulation is over (fmi2Terminated, terminateSimulation) */
Status derivatives(Model *m, double *dx);
void event_indicators(const Model *m, double *z);
void get_states(const Model *m, double *x);
void set_states(Model *m, const double *x);
void state_nominals(const Model *m, double *nominal);
int event_update(Model *m, int *changed);

/* glue.c: what every FMI standard's glue does alike */
void log_message(Model *m, Status status, const char *format, ...);
const char *repr(char *buffer, size_t size, double x);
const char *g(char *buffer, size_t size, double x);
void allowed(char *buffer, size_t size, const Variable *v);
int range_problem(char *buffer, size_t size, const Variable *v, double x);
/* 1 where x lies outside v's range (range_problem's test, inline: the inputs are checked at every evaluation) */
static inline int outside_range(const Variable *v, double x) {
    return v->type != TYPE_BOOLEAN && (x != x || (v->has_low && (x < v->low || (v->low_open && x == v->low)))
                                       || (v->has_high && (x > v->high || (v->high_open && x == v->high)))
                                       || (v->least_nonzero > 0 && 0 < x && x < v->least_nonzero));
}
double clamped_input(Model *m, const Variable *v, double value);
void start_values(Model *m);
void init_instance(Model *m, const char *instance_name, int model_exchange, int logging, Emit emit);
Status misplaced(Model *m, const char *call, const char *why);
const Variable *lookup(Model *m, const char *call, uint32_t vr, VariableType type);
Status get_value(Model *m, const char *call, uint32_t vr, VariableType type, double *out);
Status set_value(Model *m, const char *call, uint32_t vr, VariableType type, double value);
Status set_debug_logging(Model *m, const char *call, int on, size_t n, const char *const categories[]);
Model *exchanging(void *instance, const char *call, int mode, size_t n, size_t expected);
Status exit_initialization(Model *m);
Status do_step(Model *m, double time, double step_size);
typedef void *(*Allocate)(size_t count, size_t size); /* the host's (FMI 2) or calloc (FMI 3) */
Status save_state(Model *m, const char *call, void **state, Allocate allocate);
void restore_state(Model *m, const void *state);
Status deserialized_state(Model *m, const char *call, const unsigned char *in, size_t size, void **state,
                          Allocate allocate, void (*release)(void *));
size_t serialized_size(void);
void serialize(const Saved *saved, unsigned char *out);
int deserialize(const unsigned char *in, size_t size, Saved *saved); /* 0: not a state of this FMU */

#endif
