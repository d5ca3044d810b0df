/* An FMI 3.0 Co-Simulation FMU of every numeric type, Boolean and Binary, for the tests of fmu-host on
 * what this project's exporter does not write (tests/tests/every_type.rs, test_every_type.py):
 * after the Reference FMUs' Feedthrough, each type has an input (value reference 2k + 1) and an
 * output (2k + 2) that equals it after each step; value reference 0 is time. Written against the
 * standard's header (fmi3Functions.h, from fmpy), so that every signature is checked by the
 * compiler. Its modelDescription.xml is the tests'. */
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"

enum { TYPES = 11 };

typedef struct {
    double time;
    fmi3Float32 f32[2];
    fmi3Float64 f64[2];
    fmi3Int8 i8[2];
    fmi3UInt8 u8[2];
    fmi3Int16 i16[2];
    fmi3UInt16 u16[2];
    fmi3Int32 i32[2];
    fmi3UInt32 u32[2];
    fmi3Int64 i64[2];
    fmi3UInt64 u64[2];
    fmi3Boolean b[2];
    /* The Binary input (value reference 23) and output (24), at most 16 bytes each. */
    fmi3Byte bin[2][16];
    size_t bin_size[2];
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
} Instance;

/* The type of a value reference (its position in the list above), or -1; `slot` 0 the input, 1
 * the output. */
static int kind(fmi3ValueReference vr, int *slot) {
    if (vr == 0 || vr > 2 * TYPES) return -1;
    *slot = (int)((vr - 1) % 2);
    return (int)((vr - 1) / 2);
}

static fmi3Status refuse(Instance *s, const char *why) {
    if (s->log) s->log(s->env, fmi3Error, "logStatusError", why);
    return fmi3Error;
}

#define ACCESS(Name, T, field, K)                                                                \
    fmi3Status fmi3Get##Name(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,     \
                             T values[], size_t n) {                                             \
        Instance *s = instance;                                                                  \
        int slot;                                                                                \
        if (n != nvr) return refuse(s, "one value per reference");                              \
        for (size_t i = 0; i < nvr; i++) {                                                       \
            if (K == 1 && vr[i] == 0) { values[i] = (T)s->time; continue; }                      \
            if (kind(vr[i], &slot) != K) return refuse(s, "not a " #Name " reference");          \
            values[i] = s->field[slot];                                                          \
        }                                                                                        \
        return fmi3OK;                                                                           \
    }                                                                                            \
    fmi3Status fmi3Set##Name(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,     \
                             const T values[], size_t n) {                                       \
        Instance *s = instance;                                                                  \
        int slot;                                                                                \
        if (n != nvr) return refuse(s, "one value per reference");                              \
        for (size_t i = 0; i < nvr; i++) {                                                       \
            if (kind(vr[i], &slot) != K || slot != 0) return refuse(s, "not a " #Name " input"); \
            s->field[0] = values[i];                                                             \
        }                                                                                        \
        return fmi3OK;                                                                           \
    }

ACCESS(Float32, fmi3Float32, f32, 0)
ACCESS(Float64, fmi3Float64, f64, 1)
ACCESS(Int8, fmi3Int8, i8, 2)
ACCESS(UInt8, fmi3UInt8, u8, 3)
ACCESS(Int16, fmi3Int16, i16, 4)
ACCESS(UInt16, fmi3UInt16, u16, 5)
ACCESS(Int32, fmi3Int32, i32, 6)
ACCESS(UInt32, fmi3UInt32, u32, 7)
ACCESS(Int64, fmi3Int64, i64, 8)
ACCESS(UInt64, fmi3UInt64, u64, 9)
ACCESS(Boolean, fmi3Boolean, b, 10)

static void feed_through(Instance *s) {
    s->f32[1] = s->f32[0];
    s->f64[1] = s->f64[0];
    s->i8[1] = s->i8[0];
    s->u8[1] = s->u8[0];
    s->i16[1] = s->i16[0];
    s->u16[1] = s->u16[0];
    s->i32[1] = s->i32[0];
    s->u32[1] = s->u32[0];
    s->i64[1] = s->i64[0];
    s->u64[1] = s->u64[0];
    s->b[1] = s->b[0];
    memcpy(s->bin[1], s->bin[0], s->bin_size[0]);
    s->bin_size[1] = s->bin_size[0];
}

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                         size_t sizes[], fmi3Binary values[], size_t n) {
    Instance *s = instance;
    if (n != nvr) return refuse(s, "one value per reference");
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] != 23 && vr[i] != 24) return refuse(s, "not a Binary reference");
        sizes[i] = s->bin_size[vr[i] - 23];
        values[i] = s->bin[vr[i] - 23];
    }
    return fmi3OK;
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                         const size_t sizes[], const fmi3Binary values[], size_t n) {
    Instance *s = instance;
    if (n != nvr) return refuse(s, "one value per reference");
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] != 23) return refuse(s, "not the Binary input");
        if (sizes[i] > sizeof s->bin[0]) return refuse(s, "a Binary of more than 16 bytes");
        memcpy(s->bin[0], values[i], sizes[i]);
        s->bin_size[0] = sizes[i];
    }
    return fmi3OK;
}

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean on, size_t n,
                               const fmi3String categories[]) {
    (void)instance; (void)on; (void)n; (void)categories;
    return fmi3OK;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String resources,
                                         fmi3Boolean visible, fmi3Boolean logging,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference required[], size_t nRequired,
                                         fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                                         fmi3IntermediateUpdateCallback update) {
    (void)name; (void)resources; (void)visible; (void)logging; (void)eventModeUsed;
    (void)earlyReturnAllowed; (void)required; (void)nRequired; (void)update;
    if (!token || strcmp(token, "{every-type-3}") != 0) {
        if (log) log(env, fmi3Error, "logStatusError", "wrong instantiation token");
        return NULL;
    }
    Instance *s = calloc(1, sizeof(Instance));
    if (!s) return NULL;
    s->env = env;
    s->log = log;
    /* The description's start values. */
    s->f32[0] = 1.5f;
    s->f64[0] = 2.5;
    s->b[0] = true;
    memcpy(s->bin[0], "\x0b\xad\xca\xfe", 4);
    s->bin_size[0] = 4;
    feed_through(s);
    return s;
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
    feed_through(instance);
    return fmi3OK;
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance) { (void)instance; return fmi3OK; }
fmi3Status fmi3EnterStepMode(fmi3Instance instance) { (void)instance; return fmi3OK; }
fmi3Status fmi3Terminate(fmi3Instance instance) { (void)instance; return fmi3OK; }
fmi3Status fmi3Reset(fmi3Instance instance) { (void)instance; return fmi3OK; }

fmi3Status fmi3GetString(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                         fmi3String values[], size_t n) {
    (void)vr; (void)nvr; (void)values; (void)n;
    return refuse(instance, "no String variables");
}

fmi3Status fmi3SetString(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                         const fmi3String values[], size_t n) {
    (void)vr; (void)nvr; (void)values; (void)n;
    return refuse(instance, "no String variables");
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *needed,
                                    fmi3Boolean *terminate, fmi3Boolean *performed,
                                    fmi3Boolean *changed, fmi3Boolean *nextDefined,
                                    fmi3Float64 *next) {
    feed_through(instance);
    *needed = false; *terminate = false; *performed = false; *changed = false;
    *nextDefined = false; *next = 0.0;
    return fmi3OK;
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 t, fmi3Float64 h, fmi3Boolean noSet,
                      fmi3Boolean *eventNeeded, fmi3Boolean *terminate, fmi3Boolean *early,
                      fmi3Float64 *lastTime) {
    Instance *s = instance;
    (void)noSet;
    feed_through(s);
    s->time = t + h;
    *eventNeeded = false; *terminate = false; *early = false; *lastTime = s->time;
    return fmi3OK;
}
