/* A minimal FMI 2.0 Co-Simulation importer in C, built for each platform of the FMU archives: it loads the
 * caster wheel's binary from an unpacked archive by the path the standard gives (binaries/<platform>/), runs the
 * default experiment (40 s in 1 ms steps from psi = 0.01 rad) and writes
 *   <out>.csv     time, psi, Omega, qL at every communication point, each number to 17 significant digits;
 *   <out>.events  the FMU's logEvents lines, one a line.
 * Usage: importer UNPACKED_DIR PLATFORM_FOLDER GUID OUT */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#ifdef _WIN32
#include <windows.h>
#define LIBRARY_EXTENSION ".dll"
#define load_library(path) ((void *)LoadLibraryA(path))
#define symbol(lib, name) ((void *)GetProcAddress((HMODULE)(lib), name))
#else
#include <dlfcn.h>
#define LIBRARY_EXTENSION ".so"
#define load_library(path) dlopen(path, RTLD_NOW | RTLD_LOCAL)
#define symbol(lib, name) dlsym(lib, name)
#endif

static FILE *events;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    (void)env;
    (void)name;
    (void)status;
    va_list args;
    va_start(args, message);
    if (strcmp(category, "logEvents") == 0) {
        vfprintf(events, message, args);
        fputc('\n', events);
    } else {
        fprintf(stderr, "[%s] ", category);
        vfprintf(stderr, message, args);
        fputc('\n', stderr);
    }
    va_end(args);
}

#define LOAD(type, name)                                                                                     \
    type name = (type)symbol(lib, #name);                                                                    \
    if (!name) {                                                                                             \
        fprintf(stderr, "the library does not export %s\n", #name);                                         \
        return 2;                                                                                            \
    }

#define CHECK(call)                                                                                          \
    if ((call) != fmi2OK) {                                                                                  \
        fprintf(stderr, "%s failed\n", #call);                                                               \
        return 3;                                                                                            \
    }

int main(int argc, char **argv) {
    if (argc != 5) {
        fprintf(stderr, "usage: importer UNPACKED_DIR PLATFORM_FOLDER GUID OUT\n");
        return 1;
    }
    const char *dir = argv[1], *platform = argv[2], *guid = argv[3], *out = argv[4];
    char path[4096];
    snprintf(path, sizeof path, "%s/binaries/%s/CasterWheel" LIBRARY_EXTENSION, dir, platform);
    void *lib = load_library(path);
    if (!lib) {
        fprintf(stderr, "cannot load %s\n", path);
        return 2;
    }
    LOAD(fmi2InstantiateTYPE *, fmi2Instantiate)
    LOAD(fmi2SetDebugLoggingTYPE *, fmi2SetDebugLogging)
    LOAD(fmi2SetupExperimentTYPE *, fmi2SetupExperiment)
    LOAD(fmi2EnterInitializationModeTYPE *, fmi2EnterInitializationMode)
    LOAD(fmi2ExitInitializationModeTYPE *, fmi2ExitInitializationMode)
    LOAD(fmi2DoStepTYPE *, fmi2DoStep)
    LOAD(fmi2GetRealTYPE *, fmi2GetReal)
    LOAD(fmi2TerminateTYPE *, fmi2Terminate)
    LOAD(fmi2FreeInstanceTYPE *, fmi2FreeInstance)

    char name[4096];
    snprintf(name, sizeof name, "%s.events", out);
    events = fopen(name, "w");
    snprintf(name, sizeof name, "%s.csv", out);
    FILE *csv = fopen(name, "w");
    if (!events || !csv) {
        fprintf(stderr, "cannot write %s\n", name);
        return 1;
    }
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    fmi2Component c = fmi2Instantiate("importer", fmi2CoSimulation, guid, NULL, &callbacks, fmi2False, fmi2False);
    if (!c) {
        fprintf(stderr, "fmi2Instantiate failed\n");
        return 3;
    }
    const fmi2String categories[] = {"logEvents"};
    CHECK(fmi2SetDebugLogging(c, fmi2True, 1, categories))
    CHECK(fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2True, 40.0))
    CHECK(fmi2EnterInitializationMode(c))
    CHECK(fmi2ExitInitializationMode(c))
    /* psi, Omega, qL (modelDescription.xml). */
    const fmi2ValueReference states[3] = {16, 17, 18};
    fmi2Real x[3];
    fprintf(csv, "time,psi,Omega,qL\n");
    const int steps = 40000;
    for (int k = 0; k <= steps; k++) {
        double t = k * 1e-3;
        CHECK(fmi2GetReal(c, states, 3, x))
        fprintf(csv, "%.17g,%.17g,%.17g,%.17g\n", t, x[0], x[1], x[2]);
        if (k < steps) {
            CHECK(fmi2DoStep(c, t, (k + 1) * 1e-3 - t, fmi2True))
        }
    }
    CHECK(fmi2Terminate(c))
    fmi2FreeInstance(c);
    fclose(csv);
    fclose(events);
    return 0;
}
