/* An FMI 3.0 Scheduled Execution FMU in C, for the host's Scheduled Execution
 * (tests/python/test_simulate.py, tests/tests/clocks.rs), after the Reference FMUs' Clocks:
 * - `fast`, a constant periodic input clock (the description's interval 0.1 s and shift 0.05 s,
 *   priority 0): its partition counts `fast_ticks`, adds the input u to `sum`, and at every
 *   fourth tick sets the countdown clock `later` to tick 0.02 s on and calls the clock update
 *   callback;
 * - `slow`, a fixed periodic input clock whose interval (0.25 s) and shift (0) the FMU gives
 *   (priority 1): its partition counts `slow_ticks` and notes how many fast ticks it has seen
 *   (`fast_seen`: at 0.25 s, where both tick, fast's partition runs first);
 * - `later`, the countdown clock (priority 2): its partition counts `later_ticks` and ticks the
 *   output clock `done`, calling the callback;
 * - `never`, a triggered input clock that nothing in a run triggers.
 * `at` is the activation time of the last partition. The functions it does not define are
 * tests/c/stubs3.c's, which answer fmi3Error. */
#include <stdbool.h>
#include <stdlib.h>

#include "fmi3Functions.h"

enum { VR_TIME, VR_FAST, VR_SLOW, VR_LATER, VR_DONE, VR_NEVER };
enum { VR_FAST_TICKS = 10, VR_SLOW_TICKS, VR_LATER_TICKS, VR_FAST_SEEN, VR_U, VR_SUM, VR_AT };

typedef struct {
    fmi3Int32 fast_ticks, slow_ticks, later_ticks, fast_seen;
    double u, sum, at;
    /* The countdown: 2 (fmi3IntervalChanged) once set, until the host asks it. */
    int later_qualifier;
    bool done;
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
    fmi3ClockUpdateCallback update;
} Partitions;

static fmi3Status refuse(Partitions *p, const char *why) {
    if (p->log) p->log(p->env, fmi3Error, "logStatusError", why);
    return fmi3Error;
}

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean on, size_t n, const fmi3String categories[]) {
    (void)instance, (void)on, (void)n, (void)categories;
    return fmi3OK;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String name, fmi3String token, fmi3String resources,
                                               fmi3Boolean visible, fmi3Boolean logging,
                                               fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                                               fmi3ClockUpdateCallback update,
                                               fmi3LockPreemptionCallback lock,
                                               fmi3UnlockPreemptionCallback unlock) {
    (void)name, (void)token, (void)resources, (void)visible, (void)logging, (void)lock, (void)unlock;
    if (update == NULL) return NULL;
    Partitions *p = calloc(1, sizeof *p);
    if (p == NULL) return NULL;
    p->env = env;
    p->log = log;
    p->update = update;
    return p;
}

void fmi3FreeInstance(fmi3Instance instance) { free(instance); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                       fmi3Float64 tolerance, fmi3Float64 start,
                                       fmi3Boolean stopDefined, fmi3Float64 stop) {
    (void)instance, (void)toleranceDefined, (void)tolerance, (void)start, (void)stopDefined, (void)stop;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) { (void)instance; return fmi3OK; }
fmi3Status fmi3Terminate(fmi3Instance instance) { (void)instance; return fmi3OK; }

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clock, fmi3Float64 t) {
    Partitions *p = instance;
    p->at = t;
    switch (clock) {
    case VR_FAST:
        p->fast_ticks++;
        p->sum += p->u;
        if (p->fast_ticks % 4 == 0) {
            p->later_qualifier = 2;
            p->update(p->env);
        }
        return fmi3OK;
    case VR_SLOW:
        p->slow_ticks++;
        p->fast_seen = p->fast_ticks;
        return fmi3OK;
    case VR_LATER:
        p->later_ticks++;
        p->done = true;
        p->update(p->env);
        return fmi3OK;
    default:
        return refuse(p, "fmi3ActivateModelPartition: not an input clock with a partition");
    }
}

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                                  fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[]) {
    Partitions *p = instance;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == VR_SLOW) {
            intervals[i] = 0.25;
            qualifiers[i] = fmi3IntervalUnchanged;
        } else if (vr[i] == VR_LATER) {
            intervals[i] = 0.02;
            qualifiers[i] = p->later_qualifier == 2 ? fmi3IntervalChanged : fmi3IntervalNotYetKnown;
            p->later_qualifier = 0;
        } else {
            return refuse(p, "fmi3GetIntervalDecimal: the FMU gives the intervals of slow and later only");
        }
    }
    return fmi3OK;
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                               fmi3Float64 shifts[]) {
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != VR_SLOW) return refuse(instance, "fmi3GetShiftDecimal: the FMU gives slow's shift only");
        shifts[i] = 0.0;
    }
    return fmi3OK;
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t n, fmi3Clock values[]) {
    Partitions *p = instance;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != VR_DONE) return refuse(p, "fmi3GetClock: done is the only output clock");
        values[i] = p->done;
        p->done = false;
    }
    return fmi3OK;
}

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        fmi3Int32 values[], size_t n) {
    Partitions *p = instance;
    if (n != nvr) return refuse(p, "fmi3GetInt32: one value per reference");
    for (size_t i = 0; i < nvr; i++) {
        switch (vr[i]) {
        case VR_FAST_TICKS: values[i] = p->fast_ticks; break;
        case VR_SLOW_TICKS: values[i] = p->slow_ticks; break;
        case VR_LATER_TICKS: values[i] = p->later_ticks; break;
        case VR_FAST_SEEN: values[i] = p->fast_seen; break;
        default: return refuse(p, "fmi3GetInt32: not an Int32 reference");
        }
    }
    return fmi3OK;
}

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          fmi3Float64 values[], size_t n) {
    Partitions *p = instance;
    if (n != nvr) return refuse(p, "fmi3GetFloat64: one value per reference");
    for (size_t i = 0; i < nvr; i++) {
        switch (vr[i]) {
        case VR_U: values[i] = p->u; break;
        case VR_SUM: values[i] = p->sum; break;
        case VR_AT: values[i] = p->at; break;
        default: return refuse(p, "fmi3GetFloat64: not a Float64 reference");
        }
    }
    return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Float64 values[], size_t n) {
    Partitions *p = instance;
    if (n != 1 || nvr != 1 || vr[0] != VR_U) return refuse(p, "fmi3SetFloat64: u is the only input");
    p->u = values[0];
    return fmi3OK;
}
