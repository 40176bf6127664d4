/* Exercise every part of an FMI 2.0 co-simulation FMU's life, for valgrind and for threads.
 *
 * usage: fmi2_exercise LIBRARY GUID VR_PITCH VR_THROTTLE VR_TRIM VR_OUTPUT [THREADS]
 *
 * Instantiate, 1000 steps of 0.1 s with the pitch (and every 100 steps the mode and throttle) changing, a saved
 * state and a serialized one restored into a second instance, reset, initialize again, a few steps,
 * free. With THREADS > 1 that many threads each run it at once on their own instance. Prints the
 * output VR_OUTPUT at the end of each run (they must agree) and exits 0 when every call answered as
 * expected. Build: cc -I <fmpy>/c-code -o fmi2_exercise fmi2_exercise.c -ldl -lpthread */
#include <dlfcn.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    (void)env; (void)name; (void)status; (void)category; (void)message;
}

#define NO_VR ((fmi2ValueReference)-1) /* a "-" for the Boolean input: the FMU has none */

typedef struct {
    void *lib;
    const char *guid;
    fmi2ValueReference pitch, throttle, trim, output;
    double result;
    int failed;
} Job;

#define F(name) ((fmi2##name##TYPE *)dlsym(job->lib, "fmi2" #name))
#define CHECK(call) do { if ((call) > fmi2Warning) { fprintf(stderr, "failed: %s\n", #call); job->failed = 1; \
    return NULL; } } while (0)

static void *run(void *arg) {
    Job *job = (Job *)arg;
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    fmi2Component a = F(Instantiate)("a", fmi2CoSimulation, job->guid, "", &callbacks, fmi2False, fmi2True);
    fmi2Component b = F(Instantiate)("b", fmi2CoSimulation, job->guid, "", &callbacks, fmi2False, fmi2True);
    fmi2FMUstate saved = NULL, copy = NULL;
    fmi2Byte *bytes;
    size_t size;
    double x, y;
    int k;
    if (!a || !b) { job->failed = 1; return NULL; }
    CHECK(F(SetupExperiment)(a, fmi2False, 0.0, 0.0, fmi2False, 0.0));
    CHECK(F(EnterInitializationMode)(a));
    CHECK(F(ExitInitializationMode)(a));
    for (k = 0; k < 1000; k++) {
        fmi2Real pitch = 0.001 * (k % 700), throttle = 0.01 * (k % 100);
        fmi2Boolean trim = (k / 100) % 2 == 0;
        CHECK(F(SetReal)(a, &job->pitch, 1, &pitch));
        CHECK(F(SetReal)(a, &job->throttle, 1, &throttle));
        if (job->trim != NO_VR) CHECK(F(SetBoolean)(a, &job->trim, 1, &trim));
        CHECK(F(DoStep)(a, 0.1 * k, 0.1, fmi2True));
        CHECK(F(GetReal)(a, &job->output, 1, &x));
        if (k == 500) CHECK(F(GetFMUstate)(a, &saved));
    }
    /* the saved state, serialized, moves to instance b; a goes back to it: both continue alike */
    CHECK(F(SerializedFMUstateSize)(a, saved, &size));
    bytes = (fmi2Byte *)malloc(size);
    CHECK(F(SerializeFMUstate)(a, saved, bytes, size));
    CHECK(F(SetupExperiment)(b, fmi2False, 0.0, 0.0, fmi2False, 0.0));
    CHECK(F(EnterInitializationMode)(b));
    CHECK(F(ExitInitializationMode)(b));
    CHECK(F(DeSerializeFMUstate)(b, bytes, size, &copy));
    free(bytes);
    CHECK(F(SetFMUstate)(b, copy));
    CHECK(F(SetFMUstate)(a, saved));
    CHECK(F(DoStep)(a, 50.1, 0.1, fmi2True));
    CHECK(F(DoStep)(b, 50.1, 0.1, fmi2True));
    CHECK(F(GetReal)(a, &job->output, 1, &x));
    CHECK(F(GetReal)(b, &job->output, 1, &y));
    if (x != y) { fprintf(stderr, "restored states differ: %.17g %.17g\n", x, y); job->failed = 1; }
    CHECK(F(FreeFMUstate)(a, &saved));
    CHECK(F(FreeFMUstate)(b, &copy));
    /* reset, initialize again, a few steps */
    CHECK(F(Reset)(a));
    CHECK(F(SetupExperiment)(a, fmi2False, 0.0, 0.0, fmi2False, 0.0));
    CHECK(F(EnterInitializationMode)(a));
    CHECK(F(ExitInitializationMode)(a));
    for (k = 0; k < 10; k++) CHECK(F(DoStep)(a, 0.5 * k, 0.5, fmi2True));
    CHECK(F(GetReal)(a, &job->output, 1, &job->result));
    CHECK(F(Terminate)(a));
    CHECK(F(Terminate)(b));
    F(FreeInstance)(a);
    F(FreeInstance)(b);
    return NULL;
}

int main(int argc, char **argv) {
    int threads = argc > 7 ? atoi(argv[7]) : 1, i, failed = 0;
    Job jobs[16];
    pthread_t ids[16];
    void *lib;
    if (argc < 7 || threads < 1 || threads > 16) { fprintf(stderr, "usage: see the source\n"); return 2; }
    lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "dlopen: %s\n", dlerror()); return 2; }
    for (i = 0; i < threads; i++) {
        Job job = {lib, argv[2], (fmi2ValueReference)atoi(argv[3]), (fmi2ValueReference)atoi(argv[4]),
                   (strcmp(argv[5], "-") == 0 ? NO_VR : (fmi2ValueReference)atoi(argv[5])), (fmi2ValueReference)atoi(argv[6]), 0.0, 0};
        jobs[i] = job;
    }
    for (i = 0; i < threads; i++) pthread_create(&ids[i], NULL, run, &jobs[i]);
    for (i = 0; i < threads; i++) {
        pthread_join(ids[i], NULL);
        failed |= jobs[i].failed;
        printf("%.17g\n", jobs[i].result);
    }
    dlclose(lib);
    return failed;
}
