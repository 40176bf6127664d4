/* The propulsion chain on whole arrays: a back end the sweeps and the uncertainty bands can take (validation/batch.py
 * loads it). Each element is what the native propulsion FMU would output at the start of a flight with those parameters
 * and inputs: the same model.c, the same variable table (variables.c, from interface.py) and its units, compiled with
 * the FMU's flags, so that the two agree to the last bit. No FMI, no checks of the values: like the vectorised model
 * (multicopter.problems.Model) it evaluates what it is given, and a value it cannot evaluate comes out NaN.
 *
 * The elements come as `outer` groups of `inner`: the parameters change only from one group to the next (one vehicle,
 * its spec and derived quantities built once per group), the inputs from element to element. A parameter or input
 * column holds one value (varies 0: the same for every element) or one per group (parameters) or per element
 * (inputs); outputs[k], for each output in the table's order, is NULL (not wanted) or room for outer * inner values,
 * group after group. */
#include <math.h>
#include <stddef.h>

#include "model.h"
#include "variables.h"

#if defined(_WIN32)
#define EXPORT __declspec(dllexport)
#else
#define EXPORT __attribute__((visibility("default")))
#endif

#define N_PARAMETERS FIRST_INPUT
#define N_INPUTS (FIRST_OUTPUT - FIRST_INPUT)
#define N_OUTPUTS (N_VARIABLES - FIRST_OUTPUT)

/* a variable's name by value reference (NULL past the table): the loader checks the table against interface.py */
EXPORT const char *batch_name(int vr) { return vr >= 0 && vr < N_VARIABLES ? VARIABLES[vr].name : NULL; }

/* The parameters that vary from group to group, by value reference: the others are copied once (constants). */
typedef struct {
    int n, vr[N_PARAMETERS];
} Varying;

static Varying constants(const double *const *parameters, const unsigned char *varies, double *values) {
    Varying v;
    int j;
    v.n = 0;
    for (j = 0; j < N_PARAMETERS; j++) {
        values[j] = parameters[j][0];
        if (varies[j]) v.vr[v.n++] = j;
    }
    return v;
}

/* group g's parameter values into values[0, N_PARAMETERS) and its vehicle */
static void vehicle_of(size_t g, const double *const *parameters, const Varying *varying, double *values,
                       Propulsion *spec, Derived *d) {
    int j;
    for (j = 0; j < varying->n; j++) values[varying->vr[j]] = parameters[varying->vr[j]][g];
    propulsion_from_values(values, spec);
    *d = derived(spec);
}

/* element e's inputs, mapped as the FMU's evaluate maps them (inputs_from_values, generated) */
static Inputs inputs_of(size_t e, const double *const *inputs, const unsigned char *varies, double *values) {
    Inputs in;
    int j;
    for (j = 0; j < N_INPUTS; j++) values[FIRST_INPUT + j] = inputs[j][varies[j] ? e : 0];
    inputs_from_values(values, &in);
    return in;
}

/* every output at the start of a flight, in the FMU's units (chain.c's write_outputs) */
EXPORT void batch_start(size_t outer, size_t inner, const double *const *parameters, const unsigned char *pvaries,
                        const double *const *inputs, const unsigned char *ivaries, double *const *outputs) {
    double values[FIRST_OUTPUT];
    Varying varying = constants(parameters, pvaries, values);
    Propulsion spec;
    Derived d;
    size_t g, i;
    int k;
    for (g = 0; g < outer; g++) {
        FlightState state;
        vehicle_of(g, parameters, &varying, values, &spec, &d);
        state = initial_state(&spec);
        for (i = 0; i < inner; i++) {
            size_t e = g * inner + i;
            Inputs in = inputs_of(e, inputs, ivaries, values);
            OperatingPoint point = operating_point(&spec, &d, &state, &in);
            FlightOutputs flight = flight_outputs(&spec, &state, &point);
            for (k = 0; k < N_OUTPUTS; k++) {
                const Variable *v = &VARIABLES[FIRST_OUTPUT + k];
                const char *source = v->source == SOURCE_POINT ? (const char *)&point : (const char *)&flight;
                double x = *(const double *)(source + v->offset);
                if (outputs[k]) outputs[k][e] = v->type == TYPE_BOOLEAN ? (x != 0) : x / v->to_si;
            }
        }
    }
}

/* Problem 1 with the discharge curve (multicopter.problems.Model.hover_to_reserve, the FMU flown by
 * validation.backend.FmuBackend): explicit Euler at `step` [s], as the FMU steps, each flight until the reserve is
 * within its next step, where [1] eq. (22) at that step's current gives the rest; minutes[e] the time to the reserve
 * [min], inf where the endurance is not finite. The endurance goes through the FMU's unit (minutes) and back, as the
 * FMU back end reads it. */
EXPORT void batch_hover_to_reserve(size_t outer, size_t inner, const double *const *parameters,
                                   const unsigned char *pvaries, const double *const *inputs,
                                   const unsigned char *ivaries, double step, double *minutes) {
    const double minute = VARIABLES[VR_REMAINING_ENDURANCE].to_si; /* [s] */
    double values[FIRST_OUTPUT];
    Varying varying = constants(parameters, pvaries, values);
    Propulsion spec;
    Derived d;
    size_t g, i;
    for (g = 0; g < outer; g++) {
        vehicle_of(g, parameters, &varying, values, &spec, &d);
        for (i = 0; i < inner; i++) {
            size_t e = g * inner + i;
            Inputs in = inputs_of(e, inputs, ivaries, values);
            FlightState state = initial_state(&spec);
            double time = 0.0;
            for (;;) {
                OperatingPoint point = operating_point(&spec, &d, &state, &in);
                FlightOutputs flight = flight_outputs(&spec, &state, &point);
                double left = minute * (flight.remaining_endurance / minute); /* [s] */
                if (left <= step) {
                    minutes[e] = (time + left) / minute;
                    break;
                }
                if (!isfinite(left)) {
                    minutes[e] = INFINITY;
                    break;
                }
                advance(&spec, &state, &point, step, time);
                time += step;
            }
        }
    }
}
