/* An FMI 3.0 Model Exchange FMU that misbehaves on request, for the tests of what a host must
 * survive (test_simulate.py): der(x) = -x from x(0) = `scale` (value references 1, 2 and 5; the
 * state's nominal is `scale` too, default 1) until the time `at` (4, default 0.5); from then on,
 * by the parameter `fault` (3): 1 its derivative is NaN, 2 the derivatives call returns
 * fmi3Fatal, 3 it returns fmi3Error, 4 a time event at `at` asks to terminate. After fmi3Fatal it aborts the process on any further call, fmi3FreeInstance
 * included: the standard allows none, and a test sees a host that makes one. Written against the
 * standard's header (fmi3Functions.h, from fmpy); its description is tests/c/unruly3.xml. */
#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"

typedef struct {
    double time, x, at, scale;
    fmi3Int32 fault;
    bool fatal;
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
} Instance;

/* Every function starts here: after a Fatal, no call is allowed. */
static Instance *live(fmi3Instance instance) {
    Instance *s = instance;
    if (s->fatal) abort();
    return s;
}

static fmi3Status say(Instance *s, fmi3Status status, const char *what) {
    if (s->log) s->log(s->env, status, status == fmi3OK ? "logEvents" : "logStatusError", what);
    return status;
}

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean on, size_t n,
                               const fmi3String categories[]) {
    (void)live(instance); (void)on; (void)n; (void)categories;
    return fmi3OK;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String name, fmi3String token, fmi3String resources,
                                          fmi3Boolean visible, fmi3Boolean logging,
                                          fmi3InstanceEnvironment env, fmi3LogMessageCallback log) {
    (void)name; (void)resources; (void)visible; (void)logging;
    if (!token || strcmp(token, "{unruly-3}") != 0) return NULL;
    Instance *s = calloc(1, sizeof(Instance));
    if (!s) return NULL;
    s->env = env;
    s->log = log;
    s->scale = 1.0;
    s->at = 0.5;
    return s;
}

void fmi3FreeInstance(fmi3Instance instance) { free(live(instance)); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                       fmi3Float64 tolerance, fmi3Float64 startTime,
                                       fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    (void)toleranceDefined; (void)tolerance; (void)stopTimeDefined; (void)stopTime;
    live(instance)->time = startTime;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    Instance *s = live(instance);
    s->x = s->scale;
    return fmi3OK;
}
fmi3Status fmi3EnterEventMode(fmi3Instance instance) { (void)live(instance); return fmi3OK; }
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) { (void)live(instance); return fmi3OK; }
fmi3Status fmi3Terminate(fmi3Instance instance) { (void)live(instance); return fmi3OK; }
fmi3Status fmi3Reset(fmi3Instance instance) { (void)live(instance); return fmi3OK; }

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *needed,
                                    fmi3Boolean *terminate, fmi3Boolean *performed,
                                    fmi3Boolean *changed, fmi3Boolean *nextDefined,
                                    fmi3Float64 *next) {
    Instance *s = live(instance);
    bool ending = s->fault == 4 && s->time >= s->at;
    *needed = false; *performed = false; *changed = false;
    *terminate = ending;
    if (ending) say(s, fmi3OK, "the time to end has come");
    *nextDefined = s->fault == 4 && s->time < s->at;
    *next = s->at;
    return fmi3OK;
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time) {
    live(instance)->time = time;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *n) {
    (void)live(instance); *n = 1;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *n) {
    (void)live(instance); *n = 0;
    return fmi3OK;
}

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 x[], size_t n) {
    Instance *s = live(instance);
    if (n != 1) return say(s, fmi3Error, "one state");
    s->x = x[0];
    return fmi3OK;
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 x[], size_t n) {
    Instance *s = live(instance);
    if (n != 1) return say(s, fmi3Error, "one state");
    x[0] = s->x;
    return fmi3OK;
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 x[], size_t n) {
    Instance *s = live(instance);
    if (n != 1) return say(s, fmi3Error, "one state");
    x[0] = s->scale;
    return fmi3OK;
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 dx[], size_t n) {
    Instance *s = live(instance);
    if (n != 1) return say(s, fmi3Error, "one state");
    dx[0] = -s->x;
    if (s->time < s->at) return fmi3OK;
    switch (s->fault) {
    case 1: dx[0] = NAN; return fmi3OK;
    case 2: s->fatal = true; return say(s, fmi3Fatal, "the model is beyond repair");
    case 3: return say(s, fmi3Error, "the derivative cannot be computed here");
    default: return fmi3OK;
    }
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 z[], size_t n) {
    (void)z;
    return n == 0 ? fmi3OK : say(live(instance), fmi3Error, "no event indicators");
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePrior,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminate) {
    (void)live(instance); (void)noSetFMUStatePrior;
    *enterEventMode = false; *terminate = false;
    return fmi3OK;
}

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          fmi3Float64 values[], size_t n) {
    Instance *s = live(instance);
    if (n != nvr) return say(s, fmi3Error, "one value per reference");
    for (size_t i = 0; i < nvr; i++) {
        switch (vr[i]) {
        case 0: values[i] = s->time; break;
        case 1: values[i] = s->x; break;
        case 2: values[i] = -s->x; break;
        case 4: values[i] = s->at; break;
        case 5: values[i] = s->scale; break;
        default: return say(s, fmi3Error, "not a Float64 reference");
        }
    }
    return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Float64 values[], size_t n) {
    Instance *s = live(instance);
    if (n != nvr) return say(s, fmi3Error, "one value per reference");
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] == 4) s->at = values[i];
        else if (vr[i] == 5) s->scale = values[i];
        else return say(s, fmi3Error, "at and scale are the Float64 parameters");
    }
    return fmi3OK;
}

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        fmi3Int32 values[], size_t n) {
    Instance *s = live(instance);
    if (n != nvr || nvr != 1 || vr[0] != 3) return say(s, fmi3Error, "fault is the only Int32");
    values[0] = s->fault;
    return fmi3OK;
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        const fmi3Int32 values[], size_t n) {
    Instance *s = live(instance);
    if (n != nvr || nvr != 1 || vr[0] != 3) return say(s, fmi3Error, "fault is the only Int32");
    s->fault = values[0];
    return fmi3OK;
}

#define NONE(Name, T)                                                                          \
    fmi3Status fmi3Get##Name(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, \
                             T values[], size_t n) {                                          \
        (void)vr; (void)nvr; (void)values; (void)n;                                           \
        return say(live(instance), fmi3Error, "no " #Name " variables");                      \
    }                                                                                         \
    fmi3Status fmi3Set##Name(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, \
                             const T values[], size_t n) {                                    \
        (void)vr; (void)nvr; (void)values; (void)n;                                           \
        return say(live(instance), fmi3Error, "no " #Name " variables");                      \
    }
NONE(Int64, fmi3Int64)
NONE(Boolean, fmi3Boolean)
NONE(String, fmi3String)
