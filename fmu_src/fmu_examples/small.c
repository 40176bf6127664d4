/* The policy of the closed-loop example's small FMUs on the native glue (instance.h): parameters outside their
 * range refuse the initialization and every step after it, inputs outside theirs refuse a step (discarded), in
 * the words of the propulsion FMU (messages.h); the outputs follow the values at once (direct feedthrough); a step
 * is the model file's (model_step). Co-Simulation only: the Model Exchange calls are refused before they get here
 * (config.h: MODEL_EXCHANGE 0), and the functions below that serve them have nothing to do. */
#include <stdio.h>
#include <string.h>

#include "instance.h"
#include "messages.h"
#include "small.h"

void invalidate(Model *m, Change change) { (void)m; (void)change; }

int terminated(const Model *m) { (void)m; return 0; }

/* every value of the causality outside its range, said with the status; the first's message in first */
static int out_of_range(Model *m, Causality causality, Status status, char *first, size_t size) {
    char text[MESSAGE_SIZE];
    int i, problems = 0;
    for (i = 0; i < N_VARIABLES; i++)
        if (VARIABLES[i].causality == causality && range_problem(text, sizeof text, &VARIABLES[i], m->s.values[i])) {
            if (problems++ == 0) snprintf(first, size, "%s", text);
            if (status == STATUS_ERROR) {
                size_t used = strlen(m->s.refusal);
                log_message(m, status, "%s", text);
                snprintf(m->s.refusal + used, sizeof m->s.refusal - used, "%s%s", problems == 1 ?
                         MSG_PARAMETERS_REFUSED : "; ", text);
            }
        }
    return problems;
}

Status initialize(Model *m) {
    char first[MESSAGE_SIZE];
    m->s.refusal[0] = '\0';
    m->s.state.time = m->last_successful_time;
    return out_of_range(m, CAUSALITY_PARAMETER, STATUS_ERROR, first, sizeof first) ? STATUS_ERROR : STATUS_OK;
}

void refresh_outputs(Model *m) {
    int i;
    if (m->outputs_fresh) return;
    model_outputs(m->s.values, m->s.state.time);
    for (i = 0; i < N_VARIABLES; i++)
        m->outputs[i] = VARIABLES[i].causality == CAUSALITY_OUTPUT ? m->s.values[i] : 0.0;
    m->outputs_fresh = 1;
}

Status step(Model *m, double time, double step_size) {
    char t[64], why[MESSAGE_SIZE];
    if (out_of_range(m, CAUSALITY_INPUT, STATUS_DISCARD, why, sizeof why)
        || model_step(m->s.values, time, step_size, why, sizeof why)) {
        log_message(m, STATUS_DISCARD, MSG_INPUT_REFUSED, g(t, sizeof t, time), why);
        return STATUS_DISCARD;
    }
    m->s.state.time = m->last_successful_time = time + step_size;
    return STATUS_OK;
}

Status derivatives(Model *m, double *dx) { (void)dx; return misplaced(m, "derivatives", "no Model Exchange"); }
void event_indicators(const Model *m, double *z) { (void)m; (void)z; }
void get_states(const Model *m, double *x) { (void)m; (void)x; }
void set_states(Model *m, const double *x) { (void)m; (void)x; }
void state_nominals(const Model *m, double *nominal) { (void)m; (void)nominal; }
int event_update(Model *m, int *changed) { (void)m; *changed = 0; return 0; }
