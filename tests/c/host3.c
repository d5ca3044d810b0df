/* A C host built against the official FMI 3.0 headers (fmpy ships them): it loads an FMU binary
 * through the standard function-pointer types and drives it as a careless host would, checking
 * that every mistake is answered with fmi3Error and a log line, and that the FMI 3.0 call matrix
 * holds cell by cell.
 *
 * usage: c_host3 <binary> <token> <resource-dir> <vr road.z> <vr hub.z> <vr body.z> <vr hub.a>
 *                <vr c_s> <vr body_fixed> <call-matrix-fmi3.md>
 * Prints "hub.z <value>" and "body.z <value>" at t = 1 s of a 10 mm road step, then one line per
 * failed check and a summary, and exits 0 only if every check passed. */
#include "host.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fmi3FunctionTypes.h" /* the types only: this host names its own function pointers */

static int passed = 0, failed = 0;
static char last_message[4096];

static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message) {
    (void)env;
    (void)status;
    (void)category;
    snprintf(last_message, sizeof last_message, "%s", message);
}

#define FUNCTIONS(X)                                                                                      \
    X(fmi3GetVersion) X(fmi3SetDebugLogging) X(fmi3InstantiateModelExchange) X(fmi3InstantiateCoSimulation) \
    X(fmi3InstantiateScheduledExecution) X(fmi3FreeInstance) X(fmi3EnterInitializationMode)                \
    X(fmi3ExitInitializationMode) X(fmi3EnterEventMode) X(fmi3Terminate) X(fmi3Reset) X(fmi3GetFloat32)    \
    X(fmi3GetFloat64) X(fmi3GetInt8) X(fmi3GetUInt8) X(fmi3GetInt16) X(fmi3GetUInt16) X(fmi3GetInt32)      \
    X(fmi3GetUInt32) X(fmi3GetInt64) X(fmi3GetUInt64) X(fmi3GetBoolean) X(fmi3GetString) X(fmi3GetBinary)  \
    X(fmi3GetClock) X(fmi3SetFloat32) X(fmi3SetFloat64) X(fmi3SetInt8) X(fmi3SetUInt8) X(fmi3SetInt16)     \
    X(fmi3SetUInt16) X(fmi3SetInt32) X(fmi3SetUInt32) X(fmi3SetInt64) X(fmi3SetUInt64) X(fmi3SetBoolean)   \
    X(fmi3SetString) X(fmi3SetBinary) X(fmi3SetClock) X(fmi3GetNumberOfVariableDependencies)               \
    X(fmi3GetVariableDependencies) X(fmi3GetFMUState) X(fmi3SetFMUState) X(fmi3FreeFMUState)               \
    X(fmi3SerializedFMUStateSize) X(fmi3SerializeFMUState) X(fmi3DeserializeFMUState)                      \
    X(fmi3GetDirectionalDerivative) X(fmi3GetAdjointDerivative) X(fmi3EnterConfigurationMode)              \
    X(fmi3ExitConfigurationMode) X(fmi3GetIntervalDecimal) X(fmi3GetIntervalFraction)                      \
    X(fmi3GetShiftDecimal) X(fmi3GetShiftFraction) X(fmi3SetIntervalDecimal) X(fmi3SetIntervalFraction)    \
    X(fmi3SetShiftDecimal) X(fmi3SetShiftFraction) X(fmi3EvaluateDiscreteStates)                           \
    X(fmi3UpdateDiscreteStates) X(fmi3EnterContinuousTimeMode) X(fmi3CompletedIntegratorStep)              \
    X(fmi3SetTime) X(fmi3SetContinuousStates) X(fmi3GetContinuousStateDerivatives)                         \
    X(fmi3GetEventIndicators) X(fmi3GetContinuousStates) X(fmi3GetNominalsOfContinuousStates)              \
    X(fmi3GetNumberOfEventIndicators) X(fmi3GetNumberOfContinuousStates) X(fmi3EnterStepMode)              \
    X(fmi3GetOutputDerivatives) X(fmi3DoStep) X(fmi3ActivateModelPartition)

#define DECLARE(name) static name##TYPE *name;
FUNCTIONS(DECLARE)

static const char *token, *resources;
static fmi3ValueReference road, hub, body, hub_a, c_s, body_fixed;

static fmi3Instance co_simulation(const char *name) {
    return fmi3InstantiateCoSimulation(name, token, resources, fmi3False, fmi3False, fmi3False, fmi3False, NULL, 0,
                                       NULL, logger, NULL);
}

static fmi3Instance model_exchange(const char *name) {
    return fmi3InstantiateModelExchange(name, token, resources, fmi3False, fmi3False, NULL, logger);
}

/* A new instance of the interface ("CS" or "ME") in the state of the matrix column ("I", "IM",
 * "SM", "EM", "CT", "T", "E"). */
static fmi3Instance in_state(const char *iface, const char *state) {
    int me = strcmp(iface, "ME") == 0;
    fmi3Instance c = me ? model_exchange("matrix") : co_simulation("matrix");
    if (!c) return NULL;
    fmi3Boolean b[5];
    fmi3Float64 t;
    int ok = 1;
    if (strcmp(state, "E") == 0) {
        /* No damping at the node: the model cannot start, and the instance is in Error. */
        fmi3Float64 zero = 0.0;
        ok &= fmi3SetFloat64(c, &c_s, 1, &zero, 1) == fmi3OK;
        ok &= fmi3EnterInitializationMode(c, fmi3False, 0.0, 0.0, fmi3False, 0.0) == fmi3OK;
        ok &= fmi3ExitInitializationMode(c) == fmi3Error;
    } else if (strcmp(state, "I") != 0) {
        ok &= fmi3EnterInitializationMode(c, fmi3False, 0.0, 0.0, fmi3False, 0.0) == fmi3OK;
        if (strcmp(state, "IM") != 0) ok &= fmi3ExitInitializationMode(c) == fmi3OK;
        if (strcmp(state, "CT") == 0) {
            ok &= fmi3UpdateDiscreteStates(c, &b[0], &b[1], &b[2], &b[3], &b[4], &t) == fmi3OK;
            ok &= fmi3EnterContinuousTimeMode(c) == fmi3OK;
        }
        if (strcmp(state, "T") == 0) ok &= fmi3Terminate(c) == fmi3OK;
    }
    if (!ok) {
        printf("FAILED: reaching %s %s: %s\n", iface, state, last_message);
        failed++;
    }
    last_message[0] = 0;
    return c;
}

/* One call of `function` with valid arguments; -1 if the function is unknown. */
static int call(fmi3Instance c, int me, const char *f) {
    fmi3Float64 real = 0.0, one = 1.0, five[5] = {0}, six[6] = {0};
    fmi3Boolean b[5];
    fmi3Int32 order = 1;
    size_t n = 0;
    fmi3FMUState s = NULL;
#define IS(name) (strcmp(f, #name) == 0)
    if (IS(fmi3SetDebugLogging)) return fmi3SetDebugLogging(c, fmi3False, 0, NULL);
    if (IS(fmi3EnterInitializationMode)) return fmi3EnterInitializationMode(c, fmi3False, 0.0, 0.0, fmi3False, 0.0);
    if (IS(fmi3ExitInitializationMode)) return fmi3ExitInitializationMode(c);
    if (IS(fmi3EnterEventMode)) return fmi3EnterEventMode(c);
    if (IS(fmi3Terminate)) return fmi3Terminate(c);
    if (IS(fmi3Reset)) return fmi3Reset(c);
    if (IS(fmi3GetFloat32)) return fmi3GetFloat32(c, NULL, 0, NULL, 0);
    if (IS(fmi3GetFloat64)) return fmi3GetFloat64(c, NULL, 0, NULL, 0);
    if (IS(fmi3GetInt8)) return fmi3GetInt8(c, NULL, 0, NULL, 0);
    if (IS(fmi3GetUInt8)) return fmi3GetUInt8(c, NULL, 0, NULL, 0);
    if (IS(fmi3GetInt16)) return fmi3GetInt16(c, NULL, 0, NULL, 0);
    if (IS(fmi3GetUInt16)) return fmi3GetUInt16(c, NULL, 0, NULL, 0);
    if (IS(fmi3GetInt32)) return fmi3GetInt32(c, NULL, 0, NULL, 0);
    if (IS(fmi3GetUInt32)) return fmi3GetUInt32(c, NULL, 0, NULL, 0);
    if (IS(fmi3GetInt64)) return fmi3GetInt64(c, NULL, 0, NULL, 0);
    if (IS(fmi3GetUInt64)) return fmi3GetUInt64(c, NULL, 0, NULL, 0);
    if (IS(fmi3GetBoolean)) return fmi3GetBoolean(c, NULL, 0, NULL, 0);
    if (IS(fmi3GetString)) return fmi3GetString(c, NULL, 0, NULL, 0);
    if (IS(fmi3GetBinary)) return fmi3GetBinary(c, NULL, 0, NULL, NULL, 0);
    if (IS(fmi3GetClock)) return fmi3GetClock(c, NULL, 0, NULL);
    if (IS(fmi3SetFloat32)) return fmi3SetFloat32(c, NULL, 0, NULL, 0);
    if (IS(fmi3SetFloat64)) return fmi3SetFloat64(c, NULL, 0, NULL, 0);
    if (IS(fmi3SetInt8)) return fmi3SetInt8(c, NULL, 0, NULL, 0);
    if (IS(fmi3SetUInt8)) return fmi3SetUInt8(c, NULL, 0, NULL, 0);
    if (IS(fmi3SetInt16)) return fmi3SetInt16(c, NULL, 0, NULL, 0);
    if (IS(fmi3SetUInt16)) return fmi3SetUInt16(c, NULL, 0, NULL, 0);
    if (IS(fmi3SetInt32)) return fmi3SetInt32(c, NULL, 0, NULL, 0);
    if (IS(fmi3SetUInt32)) return fmi3SetUInt32(c, NULL, 0, NULL, 0);
    if (IS(fmi3SetInt64)) return fmi3SetInt64(c, NULL, 0, NULL, 0);
    if (IS(fmi3SetUInt64)) return fmi3SetUInt64(c, NULL, 0, NULL, 0);
    if (IS(fmi3SetBoolean)) return fmi3SetBoolean(c, NULL, 0, NULL, 0);
    if (IS(fmi3SetString)) return fmi3SetString(c, NULL, 0, NULL, 0);
    if (IS(fmi3SetBinary)) return fmi3SetBinary(c, NULL, 0, NULL, NULL, 0);
    if (IS(fmi3SetClock)) return fmi3SetClock(c, NULL, 0, NULL);
    if (IS(fmi3GetNumberOfVariableDependencies)) return fmi3GetNumberOfVariableDependencies(c, hub, &n);
    if (IS(fmi3GetVariableDependencies)) return fmi3GetVariableDependencies(c, hub, NULL, NULL, NULL, NULL, 0);
    if (IS(fmi3GetFMUState)) {
        int status = fmi3GetFMUState(c, &s);
        if (s) fmi3FreeFMUState(c, &s);
        return status;
    }
    if (IS(fmi3SetFMUState) || IS(fmi3FreeFMUState) || IS(fmi3SerializedFMUStateSize) ||
        IS(fmi3SerializeFMUState) || IS(fmi3DeserializeFMUState)) {
        /* These act on a state: take one from a healthy instance of the same iface first (the
           state of an instance in Error is refused on reading, as it should be). */
        if (fmi3GetFMUState(c, &s) != fmi3OK) return -2;
        size_t size = 0;
        if (fmi3SerializedFMUStateSize(c, s, &size) != fmi3OK) return -2;
        fmi3Byte *bytes = malloc(size);
        if (fmi3SerializeFMUState(c, s, bytes, size) != fmi3OK) return -2;
        last_message[0] = 0;
        int status;
        if (IS(fmi3SetFMUState)) status = fmi3SetFMUState(c, s);
        else if (IS(fmi3FreeFMUState)) status = fmi3FreeFMUState(c, &s);
        else if (IS(fmi3SerializedFMUStateSize)) status = fmi3SerializedFMUStateSize(c, s, &size);
        else if (IS(fmi3SerializeFMUState)) status = fmi3SerializeFMUState(c, s, bytes, size);
        else {
            fmi3Instance healthy = me ? model_exchange("healthy") : co_simulation("healthy");
            fmi3FMUState hs = NULL, t = NULL;
            size_t hsize = 0;
            fmi3EnterInitializationMode(healthy, fmi3False, 0.0, 0.0, fmi3False, 0.0);
            fmi3ExitInitializationMode(healthy);
            fmi3GetFMUState(healthy, &hs);
            fmi3SerializedFMUStateSize(healthy, hs, &hsize);
            fmi3Byte *hbytes = malloc(hsize);
            fmi3SerializeFMUState(healthy, hs, hbytes, hsize);
            fmi3FreeFMUState(healthy, &hs);
            fmi3FreeInstance(healthy);
            last_message[0] = 0;
            status = fmi3DeserializeFMUState(c, hbytes, hsize, &t);
            if (t) fmi3FreeFMUState(c, &t);
            free(hbytes);
        }
        if (s) fmi3FreeFMUState(c, &s);
        free(bytes);
        return status;
    }
    if (IS(fmi3GetDirectionalDerivative)) return fmi3GetDirectionalDerivative(c, &hub_a, 1, &road, 1, &one, 1, &real, 1);
    if (IS(fmi3GetAdjointDerivative)) return fmi3GetAdjointDerivative(c, &hub_a, 1, &road, 1, &one, 1, &real, 1);
    if (IS(fmi3EnterConfigurationMode)) return fmi3EnterConfigurationMode(c);
    if (IS(fmi3ExitConfigurationMode)) return fmi3ExitConfigurationMode(c);
    if (IS(fmi3GetIntervalDecimal)) return fmi3GetIntervalDecimal(c, NULL, 0, NULL, NULL);
    if (IS(fmi3GetIntervalFraction)) return fmi3GetIntervalFraction(c, NULL, 0, NULL, NULL, NULL);
    if (IS(fmi3GetShiftDecimal)) return fmi3GetShiftDecimal(c, NULL, 0, NULL);
    if (IS(fmi3GetShiftFraction)) return fmi3GetShiftFraction(c, NULL, 0, NULL, NULL);
    if (IS(fmi3SetIntervalDecimal)) return fmi3SetIntervalDecimal(c, NULL, 0, NULL);
    if (IS(fmi3SetIntervalFraction)) return fmi3SetIntervalFraction(c, NULL, 0, NULL, NULL);
    if (IS(fmi3SetShiftDecimal)) return fmi3SetShiftDecimal(c, NULL, 0, NULL);
    if (IS(fmi3SetShiftFraction)) return fmi3SetShiftFraction(c, NULL, 0, NULL, NULL);
    if (IS(fmi3EvaluateDiscreteStates)) return fmi3EvaluateDiscreteStates(c);
    if (IS(fmi3UpdateDiscreteStates)) return fmi3UpdateDiscreteStates(c, &b[0], &b[1], &b[2], &b[3], &b[4], &real);
    if (IS(fmi3EnterContinuousTimeMode)) return fmi3EnterContinuousTimeMode(c);
    if (IS(fmi3CompletedIntegratorStep)) return fmi3CompletedIntegratorStep(c, fmi3True, &b[0], &b[1]);
    if (IS(fmi3SetTime)) return fmi3SetTime(c, 0.0);
    if (IS(fmi3SetContinuousStates)) return fmi3SetContinuousStates(c, five, 5);
    if (IS(fmi3GetContinuousStateDerivatives)) return fmi3GetContinuousStateDerivatives(c, five, 5);
    if (IS(fmi3GetEventIndicators)) return fmi3GetEventIndicators(c, six, 6);
    if (IS(fmi3GetContinuousStates)) return fmi3GetContinuousStates(c, five, 5);
    if (IS(fmi3GetNominalsOfContinuousStates)) return fmi3GetNominalsOfContinuousStates(c, five, 5);
    if (IS(fmi3GetNumberOfEventIndicators)) return fmi3GetNumberOfEventIndicators(c, &n);
    if (IS(fmi3GetNumberOfContinuousStates)) return fmi3GetNumberOfContinuousStates(c, &n);
    if (IS(fmi3EnterStepMode)) return fmi3EnterStepMode(c);
    if (IS(fmi3GetOutputDerivatives)) return fmi3GetOutputDerivatives(c, &hub, 1, &order, &real, 1);
    if (IS(fmi3DoStep)) return fmi3DoStep(c, 0.0, 1e-3, fmi3False, &b[0], &b[1], &b[2], &real);
    if (IS(fmi3ActivateModelPartition)) return fmi3ActivateModelPartition(c, 0, 0.0);
#undef IS
    return -1;
}

static const char *state_name(const char *s) {
    if (!strcmp(s, "I")) return "Instantiated";
    if (!strcmp(s, "IM")) return "InitializationMode";
    if (!strcmp(s, "SM")) return "StepMode";
    if (!strcmp(s, "EM")) return "EventMode";
    if (!strcmp(s, "CT")) return "ContinuousTimeMode";
    if (!strcmp(s, "T")) return "Terminated";
    if (!strcmp(s, "E")) return "Error";
    return "?";
}

/* Splits a Markdown table row "| a | b |" into at most `max` trimmed cells. */
static int cells_of(char *line, char cells[][48], int max) {
    int n = 0;
    char *p = strchr(line, '|');
    while (p && n < max) {
        char *q = strchr(p + 1, '|');
        if (!q) break;
        char *a = p + 1, *z = q;
        while (a < z && *a == ' ') a++;
        while (z > a && z[-1] == ' ') z--;
        size_t len = (size_t)(z - a) < 47 ? (size_t)(z - a) : 47;
        memcpy(cells[n], a, len);
        cells[n][len] = 0;
        n++;
        p = q;
    }
    return n;
}

/* Every cell of the FMI 3.0 call matrix, and every function with a NULL instance. */
static void call_matrix(const char *path) {
    FILE *file = fopen(path, "r");
    CHECK(file != NULL, "the call matrix file opens");
    if (!file) return;
    char line[8192], header[32][48], row[32][48];
    int columns = 0, cells = 0, functions = 0;
    while (fgets(line, sizeof line, file)) {
        if (strncmp(line, "| function", 10) == 0) {
            columns = cells_of(line, header, 32);
            continue;
        }
        if (strncmp(line, "| fmi3", 6) != 0) continue;
        int n = cells_of(line, row, 32);
        if (n != columns) {
            printf("FAILED: row %s has %d cells, the header %d\n", row[0], n, columns);
            failed++;
            continue;
        }
        functions++;
        CHECK(call(NULL, 0, row[0]) == fmi3Error || !strcmp(row[0], "fmi3SetFMUState") ||
                  !strcmp(row[0], "fmi3FreeFMUState") || !strcmp(row[0], "fmi3SerializedFMUStateSize") ||
                  !strcmp(row[0], "fmi3SerializeFMUState") || !strcmp(row[0], "fmi3DeserializeFMUState"),
              "every function refuses a NULL instance");
        for (int k = 1; k < n; k++) {
            char iface[8], state[8];
            if (sscanf(header[k], "%7s %7s", iface, state) != 2) continue;
            fmi3Instance c = in_state(iface, state);
            if (!c) {
                printf("FAILED: instantiating for %s %s: %s\n", iface, state, last_message);
                failed++;
                continue;
            }
            int status = call(c, strcmp(iface, "ME") == 0, row[0]);
            char where[256];
            snprintf(where, sizeof where, "%s in %s %s", row[0], iface, state);
            if (status == -1) {
                printf("FAILED: no canonical call for %s\n", row[0]);
                failed++;
            } else if (!strcmp(row[k], "OK")) {
                if (status != fmi3OK) {
                    printf("FAILED: %s returned %d, the matrix says OK: %s\n", where, status, last_message);
                    failed++;
                } else {
                    passed++;
                }
            } else {
                const char *fragment = !strcmp(row[k], "refused")           ? state_name(state)
                                       : !strcmp(row[k], "other iface") ? "function, and this instance"
                                                                            : "";
                int named = strncmp(last_message, row[0], strlen(row[0])) == 0;
                if (status != fmi3Error || !named || !strstr(last_message, fragment)) {
                    printf("FAILED: %s returned %d with '%s', the matrix says %s\n", where, status, last_message,
                           row[k]);
                    failed++;
                } else {
                    passed++;
                }
            }
            /* Whatever happened, the instance can start again and be freed. */
            CHECK(fmi3Reset(c) == fmi3OK, "reset after a matrix cell");
            fmi3FreeInstance(c);
            cells++;
        }
    }
    fclose(file);
    printf("call matrix: %d functions, %d cells\n", functions, cells);
    CHECK(functions == 70 && cells == functions * 11, "every function in every state of both interfaces");
}

int main(int argc, char **argv) {
    if (argc != 11) {
        fprintf(stderr, "usage: %s <binary> <token> <resource-dir> <vr road.z> <vr hub.z> <vr body.z> "
                        "<vr hub.a> <vr c_s> <vr body_fixed> <call-matrix-fmi3.md>\n", argv[0]);
        return 2;
    }
    token = argv[2];
    resources = argv[3];
    road = (fmi3ValueReference)atoi(argv[4]);
    hub = (fmi3ValueReference)atoi(argv[5]);
    body = (fmi3ValueReference)atoi(argv[6]);
    hub_a = (fmi3ValueReference)atoi(argv[7]);
    c_s = (fmi3ValueReference)atoi(argv[8]);
    body_fixed = (fmi3ValueReference)atoi(argv[9]);

    Library lib = open_library(argv[1]);
    if (!lib) {
        printf("FAILED: loading %s: %s\n", argv[1], library_error());
        return 1;
    }
#define LOAD(name)                                               \
    name = (name##TYPE *)symbol(lib, #name);                     \
    if (!name) {                                                 \
        printf("FAILED: symbol %s missing\n", #name);            \
        failed++;                                                \
    }
    FUNCTIONS(LOAD)
    if (failed) return 1;

    CHECK(strcmp(fmi3GetVersion(), "3.0") == 0, "fmi3GetVersion is 3.0");

    /* Instantiation mistakes: each gives NULL and says why. */
    CHECK(fmi3InstantiateCoSimulation("c", "{not-the-token}", resources, fmi3False, fmi3False, fmi3False, fmi3False,
                                      NULL, 0, NULL, logger, NULL) == NULL &&
              strstr(last_message, "does not match") != NULL,
          "a wrong instantiation token is refused, saying why");
    CHECK(fmi3InstantiateCoSimulation("c", token, resources, fmi3False, fmi3False, fmi3True, fmi3False, NULL, 0,
                                      NULL, logger, NULL) == NULL &&
              strstr(last_message, "eventModeUsed") != NULL,
          "eventModeUsed is refused: no event mode in Co-Simulation");
    fmi3ValueReference wanted = hub;
    CHECK(fmi3InstantiateCoSimulation("c", token, resources, fmi3False, fmi3False, fmi3False, fmi3False, &wanted, 1,
                                      NULL, logger, NULL) == NULL &&
              strstr(last_message, "intermediate") != NULL,
          "required intermediate variables are refused");
    CHECK(fmi3InstantiateCoSimulation("", token, resources, fmi3False, fmi3False, fmi3False, fmi3False, NULL, 0,
                                      NULL, logger, NULL) == NULL &&
              strstr(last_message, "instanceName") != NULL,
          "an empty instance name is refused");
    CHECK(fmi3InstantiateScheduledExecution("s", token, resources, fmi3False, fmi3False, NULL, logger, NULL, NULL,
                                            NULL) == NULL &&
              strstr(last_message, "Scheduled") != NULL,
          "Scheduled Execution is not provided, and says so");
    fmi3Instance quiet = fmi3InstantiateCoSimulation("quiet", token, resources, fmi3False, fmi3False, fmi3False,
                                                     fmi3False, NULL, 0, NULL, NULL, NULL);
    CHECK(quiet != NULL && fmi3DoStep(quiet, 0.0, 1e-3, fmi3False, NULL, NULL, NULL, NULL) == fmi3Error,
          "without a logger the FMU still refuses, silently");
    fmi3FreeInstance(quiet);
    fmi3FreeInstance(NULL);

    /* The 10 mm road step, one second of 1 ms steps. */
    fmi3Instance c = co_simulation("step");
    CHECK(c != NULL, "Co-Simulation instantiation succeeds");
    if (!c) return 1;
    fmi3Float64 y = 0.01, v[2], t = 0.0, h = 1e-3, last = -1.0;
    fmi3Boolean event = fmi3True, terminate = fmi3True, early = fmi3True;
    CHECK(fmi3EnterInitializationMode(c, fmi3False, 0.0, 0.0, fmi3True, 1.0) == fmi3OK, "initialization");
    CHECK(fmi3SetFloat64(c, &road, 1, &y, 1) == fmi3OK, "set road.z");
    CHECK(fmi3ExitInitializationMode(c) == fmi3OK, "exit initialization");
    fmi3FMUState half = NULL;
    fmi3Byte *bytes = NULL;
    size_t size = 0;
    int steps_ok = 1;
    for (int k = 0; k < 1000; k++) {
        if (k == 500) {
            CHECK(fmi3GetFMUState(c, &half) == fmi3OK, "get the state at 0.5 s");
            CHECK(fmi3SerializedFMUStateSize(c, half, &size) == fmi3OK && size > 0, "its serialized size");
            bytes = malloc(size);
            CHECK(fmi3SerializeFMUState(c, half, bytes, size) == fmi3OK, "serialize it");
        }
        steps_ok &= fmi3DoStep(c, t, h, fmi3False, &event, &terminate, &early, &last) == fmi3OK;
        steps_ok &= !event && !terminate && !early && last == t + h;
        t += h;
    }
    CHECK(steps_ok, "every step succeeds whole, with no event, no early return and lastSuccessfulTime at its end");
    fmi3ValueReference out[2] = {hub, body}, time_vr = 0;
    CHECK(fmi3GetFloat64(c, out, 2, v, 2) == fmi3OK, "get hub.z and body.z");
    printf("hub.z %.17g\nbody.z %.17g\n", v[0], v[1]);
    fmi3Float64 now = -1.0;
    CHECK(fmi3GetFloat64(c, &time_vr, 1, &now, 1) == fmi3OK && now == t, "time is value reference 0");

    /* Stepping mistakes. */
    CHECK(fmi3DoStep(c, t, h, fmi3False, &event, &terminate, &early, &last) == fmi3Error &&
              strstr(last_message, "stopTime") != NULL,
          "a step past the stop time is refused");
    CHECK(fmi3DoStep(c, 0.25, h, fmi3False, &event, &terminate, &early, &last) == fmi3Error &&
              strstr(last_message, "does not match the FMU's time") != NULL && last == t,
          "a step from the wrong time is refused, and lastSuccessfulTime stays");
    CHECK(fmi3DoStep(c, t, NAN, fmi3False, &event, &terminate, &early, &last) == fmi3Error, "a NaN step is refused");
    CHECK(fmi3DoStep(c, t, h, fmi3False, NULL, &terminate, &early, &last) == fmi3Error &&
              strstr(last_message, "eventHandlingNeeded is NULL") != NULL,
          "a NULL out pointer is refused, naming it");

    /* Value mistakes. */
    fmi3Float64 pair[2] = {0.0, 0.0};
    CHECK(fmi3GetFloat64(c, out, 2, pair, 1) == fmi3Error && strstr(last_message, "nValues") != NULL,
          "nValues other than nValueReferences is refused");
    CHECK(fmi3SetFloat64(c, &time_vr, 1, &y, 1) == fmi3Error && strstr(last_message, "independent variable") != NULL,
          "time cannot be set");
    fmi3ValueReference unknown = 99999;
    CHECK(fmi3GetFloat64(c, &unknown, 1, pair, 1) == fmi3Error && strstr(last_message, "99999") != NULL,
          "an unknown value reference is refused, naming it");
    CHECK(fmi3GetInt32(c, &hub, 1, (fmi3Int32 *)pair, 1) == fmi3Error && strstr(last_message, "Float64") != NULL,
          "a Float64 read as Int32 is refused, naming its type");
    fmi3Boolean two;
    unsigned char raw = 2;
    memcpy(&two, &raw, 1);
    CHECK(fmi3SetBoolean(c, &body_fixed, 1, &two, 1) == fmi3Error && strstr(last_message, "neither true") != NULL,
          "a Boolean byte other than 0 or 1 is refused");
    CHECK(fmi3GetFloat64(c, NULL, 1, pair, 1) == fmi3Error && strstr(last_message, "NULL") != NULL,
          "a NULL array with a length is refused");
    CHECK(fmi3GetFloat32(c, &hub, 1, (fmi3Float32 *)pair, 1) == fmi3Error &&
              strstr(last_message, "no variable of this type") != NULL,
          "a type with no variables is refused");
    CHECK(fmi3GetClock(c, &hub, 1, &two) == fmi3Error && strstr(last_message, "no clocks") != NULL,
          "clocks are not provided");
    CHECK(fmi3SetFMUState(c, (fmi3FMUState)&raw) == fmi3Error, "a state this instance did not hand out is refused");

    /* The state at 0.5 s, restored from memory and from bytes, gives the same second half. */
    fmi3FMUState from_bytes = NULL;
    CHECK(fmi3DeserializeFMUState(c, bytes, size, &from_bytes) == fmi3OK, "deserialize");
    bytes[size / 2] ^= 0x40;
    fmi3FMUState corrupt = NULL;
    CHECK(fmi3DeserializeFMUState(c, bytes, size, &corrupt) == fmi3Error && corrupt == NULL,
          "a corrupted serialized state is refused");
    fmi3FMUState states[2] = {half, from_bytes};
    for (int i = 0; i < 2; i++) {
        CHECK(fmi3SetFMUState(c, states[i]) == fmi3OK, "set the saved state");
        fmi3Float64 tt = 0.5, again[2];
        int ok = 1;
        for (int k = 500; k < 1000; k++) {
            ok &= fmi3DoStep(c, tt, h, fmi3True, &event, &terminate, &early, &last) == fmi3OK;
            tt += h;
        }
        ok &= fmi3GetFloat64(c, out, 2, again, 2) == fmi3OK;
        CHECK(ok && again[0] == v[0] && again[1] == v[1], "the second half repeats bit for bit");
    }
    CHECK(fmi3FreeFMUState(c, &half) == fmi3OK && half == NULL, "free a state");
    CHECK(fmi3FreeFMUState(c, &from_bytes) == fmi3OK, "free the deserialized state");
    free(bytes);
    CHECK(fmi3Terminate(c) == fmi3OK, "terminate");
    CHECK(fmi3DoStep(c, t, h, fmi3False, &event, &terminate, &early, &last) == fmi3Error &&
              strstr(last_message, "Terminated") != NULL,
          "no step after terminate");
    fmi3FreeInstance(c);

    /* Model Exchange: the numbers of states and indicators, and the derivatives at rest. */
    fmi3Instance me = model_exchange("me");
    size_t nx = 0, nz = 0;
    CHECK(me != NULL && fmi3GetNumberOfContinuousStates(me, &nx) == fmi3OK && nx == 5, "five states");
    CHECK(fmi3GetNumberOfEventIndicators(me, &nz) == fmi3OK && nz == 6, "six event indicators");
    CHECK(fmi3DoStep(me, 0.0, h, fmi3False, &event, &terminate, &early, &last) == fmi3Error &&
              strstr(last_message, "Co-Simulation function") != NULL,
          "fmi3DoStep is refused on a Model Exchange instance, saying why");
    fmi3FreeInstance(me);

    call_matrix(argv[10]);

    close_library(lib);
    printf("%d passed, %d failed\n", passed, failed);
    return failed == 0 ? 0 : 1;
}
