/* An FMI 3.0 Co-Simulation FMU in C with arrays whose size is a structural parameter, for the
 * tests of fmu-host's Configuration Mode (tests/tests/every_type.rs, test_simulate.py): the
 * output y has n elements, y[i] = i t (1-based i), the input u has n too and the output
 * dot = sum of i u[i]; n (UInt64, at most 8, start 3) can be set
 * only in Configuration Mode: the FMU refuses it anywhere else, so a host that sets it there
 * is seen to. The functions it does not define are tests/c/stubs3.c's, which answer fmi3Error. */
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>

#include "fmi3Functions.h"

enum { VR_TIME, VR_N, VR_Y, VR_U, VR_DOT };
enum { MAX_N = 8 };

typedef struct {
    double time;
    fmi3UInt64 n;
    double u[MAX_N];
    bool configuring;
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
} Sized;

static fmi3Status refuse(Sized *s, const char *why) {
    if (s->log) s->log(s->env, fmi3Error, "logStatusError", why);
    return fmi3Error;
}

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean on, size_t n, const fmi3String categories[]) {
    (void)instance, (void)on, (void)n, (void)categories;
    return fmi3OK;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String resources,
                                         fmi3Boolean visible, fmi3Boolean logging, fmi3Boolean eventMode,
                                         fmi3Boolean earlyReturn, const fmi3ValueReference required[],
                                         size_t nRequired, fmi3InstanceEnvironment env,
                                         fmi3LogMessageCallback log, fmi3IntermediateUpdateCallback update) {
    (void)name, (void)token, (void)resources, (void)visible, (void)logging, (void)eventMode;
    (void)earlyReturn, (void)required, (void)nRequired, (void)update;
    Sized *s = calloc(1, sizeof *s);
    if (s == NULL) return NULL;
    s->n = 3;
    s->env = env;
    s->log = log;
    return s;
}

void fmi3FreeInstance(fmi3Instance instance) { free(instance); }

fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) {
    ((Sized *)instance)->configuring = true;
    return fmi3OK;
}

fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) {
    ((Sized *)instance)->configuring = false;
    return fmi3OK;
}

fmi3Status fmi3GetUInt64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                         fmi3UInt64 values[], size_t n) {
    Sized *s = instance;
    if (nvr != 1 || n != 1 || vr[0] != VR_N) return refuse(s, "fmi3GetUInt64: only n is a UInt64");
    values[0] = s->n;
    return fmi3OK;
}

fmi3Status fmi3SetUInt64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                         const fmi3UInt64 values[], size_t n) {
    Sized *s = instance;
    char why[128];
    if (nvr != 1 || n != 1 || vr[0] != VR_N) return refuse(s, "fmi3SetUInt64: only n is a UInt64");
    if (!s->configuring) return refuse(s, "fmi3SetUInt64: n is a structural parameter, set only in Configuration Mode");
    if (values[0] < 1 || values[0] > MAX_N) {
        snprintf(why, sizeof why, "fmi3SetUInt64: n = %llu is not 1 to %d", (unsigned long long)values[0], MAX_N);
        return refuse(s, why);
    }
    s->n = values[0];
    return fmi3OK;
}

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          fmi3Float64 values[], size_t n) {
    Sized *s = instance;
    size_t k = 0;
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] == VR_TIME) {
            if (k == n) return refuse(s, "fmi3GetFloat64: too few values");
            values[k++] = s->time;
        } else if (vr[i] == VR_Y || vr[i] == VR_U) {
            if (n - k < s->n) return refuse(s, "fmi3GetFloat64: fewer values than the array has elements");
            for (fmi3UInt64 e = 1; e <= s->n; e++) values[k++] = vr[i] == VR_Y ? (double)e * s->time : s->u[e - 1];
        } else if (vr[i] == VR_DOT) {
            if (k == n) return refuse(s, "fmi3GetFloat64: too few values");
            double dot = 0;
            for (fmi3UInt64 e = 1; e <= s->n; e++) dot += (double)e * s->u[e - 1];
            values[k++] = dot;
        } else {
            return refuse(s, "fmi3GetFloat64: not a Float64 reference");
        }
    }
    return k == n ? fmi3OK : refuse(s, "fmi3GetFloat64: more values than the references have");
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                       fmi3Float64 tolerance, fmi3Float64 start,
                                       fmi3Boolean stopDefined, fmi3Float64 stop) {
    (void)toleranceDefined, (void)tolerance, (void)stopDefined, (void)stop;
    ((Sized *)instance)->time = start;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) { (void)instance; return fmi3OK; }
fmi3Status fmi3EnterEventMode(fmi3Instance instance) { (void)instance; return fmi3OK; }
fmi3Status fmi3EnterStepMode(fmi3Instance instance) { (void)instance; return fmi3OK; }
fmi3Status fmi3Terminate(fmi3Instance instance) { (void)instance; return fmi3OK; }

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 t, fmi3Float64 h, fmi3Boolean noSet,
                      fmi3Boolean *eventNeeded, fmi3Boolean *terminate, fmi3Boolean *early,
                      fmi3Float64 *lastTime) {
    Sized *s = instance;
    (void)noSet;
    s->time = t + h;
    *eventNeeded = false; *terminate = false; *early = false; *lastTime = s->time;
    return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Float64 values[], size_t n) {
    Sized *s = instance;
    if (nvr != 1 || vr[0] != VR_U) return refuse(s, "fmi3SetFloat64: u is the only Float64 input");
    if (n != s->n) return refuse(s, "fmi3SetFloat64: u takes n values");
    for (size_t e = 0; e < n; e++) s->u[e] = values[e];
    return fmi3OK;
}
