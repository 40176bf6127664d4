/* One instance of the native FMU: its values, flight state and evaluation cache (Model), shared by the
 * FMI glue of each standard (fmi2.c, fmi3.c), the generic handling both share (glue.c: values, states,
 * saved states) and the model's own policy (policy.c: what is checked, when the chain is evaluated, what
 * is said). No FMI header here: the glue wraps a Model with its host's callbacks. No globals: every
 * instance is its own Model. */
#ifndef MULTICOPTER_INSTANCE_H
#define MULTICOPTER_INSTANCE_H

#include <stdint.h>

#include "model.h"
#include "variables.h"

#define MESSAGE_SIZE 2048
#define REFUSAL_SIZE 4096
#define N_STATES 2           /* Model Exchange: charge_drawn [C], distance [m] */
#define N_EVENT_INDICATORS 2 /* the charge above the reserve, the charge left [C] */

/* FMI 2 and FMI 3 number their statuses alike: fmi2OK = fmi3OK = 0 ... fmi2Fatal = fmi3Fatal = 4 */
typedef enum { STATUS_OK, STATUS_WARNING, STATUS_DISCARD, STATUS_ERROR, STATUS_FATAL } Status;

typedef enum { INSTANTIATED, INITIALIZATION, STEPPING, EVENT_MODE, CONTINUOUS_MODE, TERMINATED } Mode;

/* in the order of the build's LOG_CATEGORIES (fmu_build/native.py), whose names sizes.h gives */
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
};

/* policy.c: the model's policy */
void log_message(Model *m, Status status, const char *format, ...);
const char *repr(char *buffer, size_t size, double x);
const char *g(char *buffer, size_t size, double x);
double clamped_input(Model *m, const Variable *v, double value);
Status initialize(Model *m);
void refresh_outputs(Model *m);
Status step(Model *m, double time, double step_size);
Status derivatives(Model *m, double dx[N_STATES]);
void event_indicators(const Model *m, double z[N_EVENT_INDICATORS]);
void get_states(const Model *m, double x[N_STATES]);
void set_states(Model *m, const double x[N_STATES]);
void state_nominals(const Model *m, double nominal[N_STATES]);
int event_update(Model *m, int *changed);

/* glue.c: what every FMI standard's glue does alike */
void start_values(Model *m);
void init_instance(Model *m, const char *instance_name, int model_exchange, int logging, Emit emit);
Status misplaced(Model *m, const char *call, const char *why);
const Variable *lookup(Model *m, const char *call, uint32_t vr, VariableType type);
Status get_value(Model *m, const char *call, uint32_t vr, VariableType type, double *out);
Status set_value(Model *m, const char *call, uint32_t vr, VariableType type, double value);
Status set_debug_logging(Model *m, const char *call, int on, size_t n, const char *const categories[]);
Model *exchanging(void *instance, const char *call, int mode, size_t n, size_t expected);
Status exit_initialization(Model *m);
typedef void *(*Allocate)(size_t count, size_t size); /* the host's (FMI 2) or calloc (FMI 3) */
Status save_state(Model *m, const char *call, void **state, Allocate allocate);
void restore_state(Model *m, const void *state);
Status deserialized_state(Model *m, const char *call, const unsigned char *in, size_t size, void **state,
                          Allocate allocate, void (*release)(void *));
size_t serialized_size(void);
void serialize(const Saved *saved, unsigned char *out);
int deserialize(const unsigned char *in, size_t size, Saved *saved); /* 0: not a state of this FMU */

#endif
