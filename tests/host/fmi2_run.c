/* A minimal non-Python FMI 2.0 co-simulation host, for testing the FMU outside Python.
 *
 * usage: fmi2_run UNZIPDIR MODEL_ID GUID STEPS STEP_SIZE OUT_VRS [r:VR=VALUE | b:VR=0|1 | i:VR=VALUE |
 *                                                                    s:PATH ...]
 *
 * Sets the given Real/Boolean/Integer values during initialization (s:PATH: writes the serialized
 * FMU state to PATH after initialization and to PATH.end after the last step), then takes
 * STEPS steps and prints CSV: time, then the Real outputs OUT_VRS (comma-separated
 * value references), once before the first step and after each step. FMU log
 * messages go to stderr. Exit code: 0, or the first FMI status above warning + 10.
 * Build: cc -I <fmpy>/c-code -o fmi2_run fmi2_run.c -ldl
 * or, for win64 (run with wine): x86_64-w64-mingw32-gcc -I <fmpy>/c-code -o fmi2_run.exe fmi2_run.c -static
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _WIN32
#include <windows.h>
#define LIBRARY "%s\\binaries\\win64\\%s.dll"
#define dlopen(path, flags) ((void *)LoadLibraryA(path))
#define dlsym(lib, name) ((void *)GetProcAddress((HMODULE)(lib), name))
#define dlerror() "LoadLibrary failed"
#define _exit(code) ExitProcess(code)
#else
#include <dlfcn.h>
#include <unistd.h>
#define LIBRARY "%s/binaries/linux64/%s.so"
#endif

#include "fmi2Functions.h"

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    char buffer[4096];
    va_list args;
    va_start(args, message);
    vsnprintf(buffer, sizeof buffer, message, args);
    va_end(args);
    fprintf(stderr, "[%d] %s\n", (int)status, buffer);
    (void)env; (void)name; (void)category;
}

#define LOAD(name) fmi2##name##TYPE *name = (fmi2##name##TYPE *)dlsym(lib, "fmi2" #name); \
    if (!name) { fprintf(stderr, "missing fmi2" #name "\n"); return 2; }
#define CHECK(call) do { fmi2Status s_ = (call); if (s_ > fmi2Warning) { \
    fprintf(stderr, "%s returned status %d\n", #call, (int)s_); return 10 + (int)s_; } } while (0)

/* the FMU's serialized state, written to PATH and SUFFIX; 1 on failure */
static int save_state(fmi2Component c, fmi2GetFMUstateTYPE *get, fmi2SerializedFMUstateSizeTYPE *size_of,
                      fmi2SerializeFMUstateTYPE *serialize, fmi2FreeFMUstateTYPE *release, const char *path,
                      const char *suffix) {
    fmi2FMUstate state = NULL;
    size_t size = 0;
    char name[4096], *bytes;
    FILE *f;
    if (get(c, &state) != fmi2OK || size_of(c, state, &size) != fmi2OK) return 1;
    bytes = malloc(size);
    if (!bytes || serialize(c, state, bytes, size) != fmi2OK) return 1;
    snprintf(name, sizeof name, "%s%s", path, suffix);
    f = fopen(name, "wb");
    if (!f || fwrite(bytes, 1, size, f) != size) return 1;
    fclose(f);
    free(bytes);
    release(c, &state);
    return 0;
}

int main(int argc, char **argv) {
    if (argc < 7) { fprintf(stderr, "usage: see the source\n"); return 2; }
    const char *dir = argv[1], *model = argv[2], *guid = argv[3];
    int steps = atoi(argv[4]);
    double h = atof(argv[5]);
    char path[4096], uri[4096];
    snprintf(path, sizeof path, LIBRARY, dir, model);
    snprintf(uri, sizeof uri, "file://%s/resources", dir);
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "dlopen: %s\n", dlerror()); return 2; }
    LOAD(Instantiate) LOAD(SetupExperiment) LOAD(EnterInitializationMode) LOAD(ExitInitializationMode)
    LOAD(SetReal) LOAD(SetBoolean) LOAD(SetInteger) LOAD(GetReal) LOAD(DoStep) LOAD(Terminate)
    LOAD(FreeInstance) LOAD(GetFMUstate) LOAD(SerializedFMUstateSize) LOAD(SerializeFMUstate) LOAD(FreeFMUstate)
    const char *state_path = NULL;

    fmi2ValueReference out[256];
    int n_out = 0;
    for (char *tok = strtok(argv[6], ","); tok && n_out < 256; tok = strtok(NULL, ",")) out[n_out++] = atoi(tok);

    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    fmi2Component c = Instantiate("host", fmi2CoSimulation, guid, uri, &callbacks, fmi2False, fmi2True);
    if (!c) { fprintf(stderr, "instantiate failed\n"); return 3; }
    CHECK(SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
    CHECK(EnterInitializationMode(c));
    for (int i = 7; i < argc; i++) {
        char kind = argv[i][0];
        fmi2ValueReference vr = (fmi2ValueReference)atoi(argv[i] + 2);
        const char *value = strchr(argv[i], '=') ? strchr(argv[i], '=') + 1 : "";
        if (kind == 's') { state_path = argv[i] + 2; continue; }
        if (kind == 'r') { fmi2Real v = atof(value); CHECK(SetReal(c, &vr, 1, &v)); }
        else if (kind == 'b') { fmi2Boolean v = atoi(value); CHECK(SetBoolean(c, &vr, 1, &v)); }
        else { fmi2Integer v = atoi(value); CHECK(SetInteger(c, &vr, 1, &v)); }
    }
    CHECK(ExitInitializationMode(c));
    if (state_path && save_state(c, GetFMUstate, SerializedFMUstateSize, SerializeFMUstate, FreeFMUstate, state_path, ""))
        return 4;
    double values[256];
    for (int k = 0; k <= steps; k++) {
        if (k > 0) CHECK(DoStep(c, (k - 1) * h, h, fmi2True));
        CHECK(GetReal(c, out, n_out, values));
        printf("%.17g", k * h);
        for (int j = 0; j < n_out; j++) printf(",%.17g", values[j]);
        printf("\n");
    }
    if (state_path && save_state(c, GetFMUstate, SerializedFMUstateSize, SerializeFMUstate, FreeFMUstate, state_path,
                                 ".end"))
        return 4;
    CHECK(Terminate(c));
    FreeInstance(c);
    /* pythonfmu 0.7's library destructor reads memory that the exit handlers
     * have already freed (valgrind: finalizePythonInterpreter), which can abort
     * the process at exit; leave without running them. */
    fflush(stdout);
    fflush(stderr);
    _exit(0);
}
