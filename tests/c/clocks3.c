/* An FMI 3.0 Model Exchange and Co-Simulation (with Event Mode) FMU with clocks, for the tests of fmu-host and `cargo fmu simulate` on
 * what this project's exporter does not write (tests/tests/clocks.rs, test_simulate.py). A
 * periodic input clock `tick` (value reference 1) whose interval is the tunable parameter `period`
 * (2) and whose first tick falls at `offset` (3) after the start, both told by the FMU
 * (fmi3GetIntervalDecimal and fmi3GetShiftDecimal, or as fractions of a millisecond); `count` (4)
 * counts its ticks; every `every`-th (5) tick the output clock `third` (6) ticks and `thirds` (7)
 * counts those. No continuous states, no event indicators. Written against the standard's header
 * (fmi3Functions.h, from fmpy), so that every signature is checked by the compiler; its
 * modelDescription.xml is tests/c/clocks3.xml. */
#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"

typedef struct {
    double time, period, offset;
    fmi3Int32 count, every, thirds;
    /* Activation of tick (set by the importer) and third (set in the event iteration); both end
     * with the Event Mode. */
    bool tick, third, updated;
    /* The period last told the importer (its qualifier is Changed when it differs). */
    double told;
    bool event_mode;
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
} Instance;

static fmi3Status refuse(Instance *s, const char *why) {
    if (s->log) s->log(s->env, fmi3Error, "logStatusError", why);
    return fmi3Error;
}

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean on, size_t n,
                               const fmi3String categories[]) {
    (void)instance; (void)on; (void)n; (void)categories;
    return fmi3OK;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String name, fmi3String token, fmi3String resources,
                                          fmi3Boolean visible, fmi3Boolean logging,
                                          fmi3InstanceEnvironment env, fmi3LogMessageCallback log) {
    (void)name; (void)resources; (void)visible; (void)logging;
    if (!token || strcmp(token, "{clocks-3}") != 0) {
        if (log) log(env, fmi3Error, "logStatusError", "wrong instantiation token");
        return NULL;
    }
    Instance *s = calloc(1, sizeof(Instance));
    if (!s) return NULL;
    s->env = env;
    s->log = log;
    s->period = 0.1;
    s->offset = 0.05;
    s->every = 3;
    s->told = NAN;
    return s;
}

/* Co-Simulation: only with Event Mode, where the importer activates the clock. */
fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String resources,
                                         fmi3Boolean visible, fmi3Boolean logging, fmi3Boolean eventMode,
                                         fmi3Boolean earlyReturn, const fmi3ValueReference required[],
                                         size_t nRequired, fmi3InstanceEnvironment env,
                                         fmi3LogMessageCallback log, fmi3IntermediateUpdateCallback update) {
    (void)earlyReturn; (void)required; (void)nRequired; (void)update;
    if (!eventMode) {
        if (log) log(env, fmi3Error, "logStatusError", "the clocks need Event Mode (eventModeUsed)");
        return NULL;
    }
    return fmi3InstantiateModelExchange(name, token, resources, visible, logging, env, log);
}

fmi3Status fmi3EnterStepMode(fmi3Instance instance) { return fmi3EnterContinuousTimeMode(instance); }

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 t, fmi3Float64 h, fmi3Boolean noSet,
                      fmi3Boolean *eventNeeded, fmi3Boolean *terminate, fmi3Boolean *early,
                      fmi3Float64 *lastTime) {
    Instance *s = instance;
    (void)noSet;
    if (s->event_mode) return refuse(s, "fmi3DoStep in Event Mode");
    s->time = t + h;
    *eventNeeded = false; *terminate = false; *early = false; *lastTime = s->time;
    return fmi3OK;
}

void fmi3FreeInstance(fmi3Instance instance) { free(instance); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                       fmi3Float64 tolerance, fmi3Float64 startTime,
                                       fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    (void)toleranceDefined; (void)tolerance; (void)stopTimeDefined; (void)stopTime;
    ((Instance *)instance)->time = startTime;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    Instance *s = instance;
    if (!(s->period > 0)) return refuse(s, "period must be positive");
    if (s->every < 1) return refuse(s, "every must be at least 1");
    s->event_mode = true;
    return fmi3OK;
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance) {
    Instance *s = instance;
    s->event_mode = true;
    s->updated = false;
    return fmi3OK;
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) {
    Instance *s = instance;
    s->event_mode = false;
    s->tick = s->third = false;
    return fmi3OK;
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *needed,
                                    fmi3Boolean *terminate, fmi3Boolean *performed,
                                    fmi3Boolean *changed, fmi3Boolean *nextDefined,
                                    fmi3Float64 *next) {
    Instance *s = instance;
    if (s->tick && !s->updated) {
        s->count++;
        if (s->count % s->every == 0) {
            s->third = true;
            s->thirds++;
        }
    }
    s->updated = true;
    *needed = false; *terminate = false; *performed = false; *changed = false;
    /* The importer schedules the input clock; the FMU has no time events of its own. */
    *nextDefined = false; *next = 0.0;
    return fmi3OK;
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        fmi3Clock values[]) {
    Instance *s = instance;
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] == 1) values[i] = s->tick;
        else if (vr[i] == 6) values[i] = s->third;
        else return refuse(s, "not a clock's reference");
    }
    return fmi3OK;
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        const fmi3Clock values[]) {
    Instance *s = instance;
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] != 1) return refuse(s, "tick is the only input clock");
        if (!s->event_mode) return refuse(s, "a clock is set in Event Mode");
        s->tick = values[i];
    }
    return fmi3OK;
}

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                  fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[]) {
    Instance *s = instance;
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] != 1) return refuse(s, "only tick has an interval");
        intervals[i] = s->period;
        qualifiers[i] = s->told == s->period ? fmi3IntervalUnchanged : fmi3IntervalChanged;
        s->told = s->period;
    }
    return fmi3OK;
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[],
                                   size_t nvr, fmi3UInt64 counters[], fmi3UInt64 resolutions[],
                                   fmi3IntervalQualifier qualifiers[]) {
    Instance *s = instance;
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] != 1) return refuse(s, "only tick has an interval");
        counters[i] = (fmi3UInt64)llround(s->period * 1000);
        resolutions[i] = 1000;
        qualifiers[i] = s->told == s->period ? fmi3IntervalUnchanged : fmi3IntervalChanged;
        s->told = s->period;
    }
    return fmi3OK;
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                               fmi3Float64 shifts[]) {
    Instance *s = instance;
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] != 1) return refuse(s, "only tick has a shift");
        shifts[i] = s->offset;
    }
    return fmi3OK;
}

fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                fmi3UInt64 counters[], fmi3UInt64 resolutions[]) {
    Instance *s = instance;
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] != 1) return refuse(s, "only tick has a shift");
        counters[i] = (fmi3UInt64)llround(s->offset * 1000);
        resolutions[i] = 1000;
    }
    return fmi3OK;
}

/* The interval and shift are the FMU's to tell (its parameters); an importer's are refused. */
fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                  const fmi3Float64 intervals[]) {
    (void)vr; (void)nvr; (void)intervals;
    return refuse(instance, "tick's interval is set by its parameter period");
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[],
                                   size_t nvr, const fmi3UInt64 counters[],
                                   const fmi3UInt64 resolutions[]) {
    (void)vr; (void)nvr; (void)counters; (void)resolutions;
    return refuse(instance, "tick's interval is set by its parameter period");
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                               const fmi3Float64 shifts[]) {
    (void)vr; (void)nvr; (void)shifts;
    return refuse(instance, "tick's shift is set by its parameter offset");
}

fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]) {
    (void)vr; (void)nvr; (void)counters; (void)resolutions;
    return refuse(instance, "tick's shift is set by its parameter offset");
}

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          fmi3Float64 values[], size_t n) {
    Instance *s = instance;
    if (n != nvr) return refuse(s, "one value per reference");
    for (size_t i = 0; i < nvr; i++) {
        switch (vr[i]) {
        case 0: values[i] = s->time; break;
        case 2: values[i] = s->period; break;
        case 3: values[i] = s->offset; break;
        default: return refuse(s, "not a Float64 reference");
        }
    }
    return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Float64 values[], size_t n) {
    Instance *s = instance;
    if (n != nvr) return refuse(s, "one value per reference");
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] == 2) s->period = values[i];
        else if (vr[i] == 3) s->offset = values[i];
        else return refuse(s, "not a Float64 parameter");
    }
    return fmi3OK;
}

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        fmi3Int32 values[], size_t n) {
    Instance *s = instance;
    if (n != nvr) return refuse(s, "one value per reference");
    for (size_t i = 0; i < nvr; i++) {
        switch (vr[i]) {
        case 4: values[i] = s->count; break;
        case 5: values[i] = s->every; break;
        case 7: values[i] = s->thirds; break;
        default: return refuse(s, "not an Int32 reference");
        }
    }
    return fmi3OK;
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        const fmi3Int32 values[], size_t n) {
    Instance *s = instance;
    if (n != nvr) return refuse(s, "one value per reference");
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] != 5) return refuse(s, "every is the only Int32 parameter");
        s->every = values[i];
    }
    return fmi3OK;
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time) {
    ((Instance *)instance)->time = time;
    return fmi3OK;
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePrior,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminate) {
    (void)instance; (void)noSetFMUStatePrior;
    *enterEventMode = false; *terminate = false;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *n) {
    (void)instance; *n = 0;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *n) {
    (void)instance; *n = 0;
    return fmi3OK;
}

/* No states and no event indicators: the array functions take and give nothing. */
#define EMPTY_ARRAY(name, T)                                                          \
    fmi3Status name(fmi3Instance instance, T values[], size_t n) {                    \
        (void)values;                                                                 \
        return n == 0 ? fmi3OK : refuse(instance, #name ": the FMU has none of them"); \
    }
EMPTY_ARRAY(fmi3GetContinuousStates, fmi3Float64)
EMPTY_ARRAY(fmi3GetContinuousStateDerivatives, fmi3Float64)
EMPTY_ARRAY(fmi3GetEventIndicators, fmi3Float64)
EMPTY_ARRAY(fmi3GetNominalsOfContinuousStates, fmi3Float64)

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 values[], size_t n) {
    (void)values;
    return n == 0 ? fmi3OK : refuse(instance, "fmi3SetContinuousStates: the FMU has no states");
}

fmi3Status fmi3Terminate(fmi3Instance instance) { (void)instance; return fmi3OK; }
fmi3Status fmi3Reset(fmi3Instance instance) { (void)instance; return fmi3OK; }

/* The types it has none of. */
#define NONE(Name, T)                                                                          \
    fmi3Status fmi3Get##Name(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, \
                             T values[], size_t n) {                                          \
        (void)vr; (void)nvr; (void)values; (void)n;                                           \
        return refuse(instance, "no " #Name " variables");                                    \
    }                                                                                         \
    fmi3Status fmi3Set##Name(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, \
                             const T values[], size_t n) {                                    \
        (void)vr; (void)nvr; (void)values; (void)n;                                           \
        return refuse(instance, "no " #Name " variables");                                    \
    }
NONE(Int64, fmi3Int64)
NONE(Boolean, fmi3Boolean)
NONE(String, fmi3String)
