/* make bench's C host: the per-step cost of an FMI 2.0 co-simulation FMU with no Python in the loop.
 *
 * usage: bench_host LIBRARY RESOURCE_URI GUID STEPS STEP_SIZE INPUT_VRS OUTPUT_VRS [r:VR=VALUE ...]
 *
 * INPUT_VRS: the value references of pitch, weight and throttle, comma-separated; OUTPUT_VRS: of every
 * Real output. The r: values are set during initialization. Each step sets the three inputs (the pitch
 * different every step, so that no cache can help), takes fmi2DoStep and reads every Real output with
 * one fmi2GetReal. Prints the seconds per step, then the outputs after the last step (%.17g).
 * Build: cc -O2 -I <fmpy>/c-code -o bench_host bench_host.c -ldl */
#define _POSIX_C_SOURCE 199309L
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2Functions.h"

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    (void)env; (void)name; (void)category;
    if (status > fmi2Warning) fprintf(stderr, "[%d] %s\n", (int)status, message);
}

static int parse(char *list, fmi2ValueReference *out, int max) {
    int n = 0;
    char *token;
    for (token = strtok(list, ","); token && n < max; token = strtok(NULL, ",")) out[n++] = atoi(token);
    return n;
}

#define LOAD(name) fmi2##name##TYPE *name; *(void **)&name = dlsym(lib, "fmi2" #name); \
    if (!name) { fprintf(stderr, "missing fmi2" #name "\n"); return 2; }
#define CHECK(call) do { if ((call) > fmi2Warning) { fprintf(stderr, "%s failed\n", #call); return 3; } } while (0)

int main(int argc, char **argv) {
    fmi2ValueReference inputs[3], outputs[64];
    fmi2Real values[64], in[3];
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    struct timespec start, stop;
    long steps, k;
    double h, seconds;
    int n_out, i;
    void *lib;
    fmi2Component c;
    if (argc < 8) { fprintf(stderr, "usage: see the source\n"); return 2; }
    lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "dlopen: %s\n", dlerror()); return 2; }
    {
        LOAD(Instantiate) LOAD(SetupExperiment) LOAD(EnterInitializationMode) LOAD(ExitInitializationMode)
        LOAD(SetReal) LOAD(GetReal) LOAD(DoStep) LOAD(Terminate) LOAD(FreeInstance)
        steps = atol(argv[4]);
        h = atof(argv[5]);
        if (parse(argv[6], inputs, 3) != 3) { fprintf(stderr, "three input VRs\n"); return 2; }
        n_out = parse(argv[7], outputs, 64);
        c = Instantiate("bench", fmi2CoSimulation, argv[3], argv[2], &callbacks, fmi2False, fmi2False);
        if (!c) { fprintf(stderr, "instantiate failed\n"); return 3; }
        CHECK(SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
        CHECK(EnterInitializationMode(c));
        for (i = 8; i < argc; i++) {
            fmi2ValueReference vr = (fmi2ValueReference)atoi(argv[i] + 2);
            fmi2Real v = atof(strchr(argv[i], '=') + 1);
            CHECK(SetReal(c, &vr, 1, &v));
        }
        CHECK(ExitInitializationMode(c));
        in[1] = 14.7;
        in[2] = 0.5;
        clock_gettime(CLOCK_MONOTONIC, &start);
        for (k = 0; k < steps; k++) {
            in[0] = 0.5 * (double)(k % 1000) / 1000.0; /* pitch [rad], new every step */
            CHECK(SetReal(c, inputs, 3, in));
            CHECK(DoStep(c, k * h, h, fmi2True));
            CHECK(GetReal(c, outputs, (size_t)n_out, values));
        }
        clock_gettime(CLOCK_MONOTONIC, &stop);
        seconds = (double)(stop.tv_sec - start.tv_sec) + 1e-9 * (double)(stop.tv_nsec - start.tv_nsec);
        printf("%.17g\n", seconds / (double)steps);
        for (i = 0; i < n_out; i++) printf("%s%.17g", i ? "," : "", values[i]);
        printf("\n");
        CHECK(Terminate(c));
        FreeInstance(c);
    }
    /* pythonfmu 0.7's library destructor can abort the process at exit (README): leave without it */
    fflush(stdout);
    _Exit(0);
}
