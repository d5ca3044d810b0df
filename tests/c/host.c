/* A C co-simulation host built against the official FMI 2.0 headers: it loads an FMU binary through
 * the standard function-pointer types and drives it, checking the answers a real client relies on.
 *
 * usage: c_host <binary.so or .dll> <guid> <resource-uri> <vr road.z> <vr hub.z> <vr body.z>
 * Prints "hub.z <value>" and "body.z <value>" at t = 1 s of a 10 mm road step, then one line per
 * failed check, and exits 0 only if every check passed. */
#include "host.h"
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fmi2Functions.h"

static int passed = 0, failed = 0;
static int errors_logged = 0;
static char last_message[4096];

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    (void)env;
    (void)instance;
    (void)category;
    if (status == fmi2Error || status == fmi2Fatal) errors_logged++;
    /* The FMU passes "%s" and the text; a robust host formats with vsnprintf. */
    va_list args;
    va_start(args, message);
    vsnprintf(last_message, sizeof last_message, message, args);
    va_end(args);
}

#define LOAD(name)                                                               \
    name##TYPE *name = (name##TYPE *)symbol(lib, #name);                          \
    if (!name) {                                                                 \
        printf("FAILED: symbol %s missing\n", #name);                            \
        failed++;                                                                \
    }

int main(int argc, char **argv) {
    if (argc != 7) {
        fprintf(stderr, "usage: %s <binary> <guid> <resource-uri> <vr road.z> <vr hub.z> <vr body.z>\n", argv[0]);
        return 2;
    }
    const char *guid = argv[2], *resources = argv[3];
    fmi2ValueReference road = (fmi2ValueReference)atoi(argv[4]);
    fmi2ValueReference out[2] = {(fmi2ValueReference)atoi(argv[5]), (fmi2ValueReference)atoi(argv[6])};

    Library lib = open_library(argv[1]);
    if (!lib) {
        printf("FAILED: loading %s: %s\n", argv[1], library_error());
        return 1;
    }
    LOAD(fmi2GetTypesPlatform) LOAD(fmi2GetVersion) LOAD(fmi2SetDebugLogging) LOAD(fmi2Instantiate)
    LOAD(fmi2FreeInstance) LOAD(fmi2SetupExperiment) LOAD(fmi2EnterInitializationMode)
    LOAD(fmi2ExitInitializationMode) LOAD(fmi2Terminate) LOAD(fmi2Reset) LOAD(fmi2GetReal)
    LOAD(fmi2GetInteger) LOAD(fmi2GetBoolean) LOAD(fmi2GetString) LOAD(fmi2SetReal) LOAD(fmi2SetInteger)
    LOAD(fmi2SetBoolean) LOAD(fmi2SetString) LOAD(fmi2GetFMUstate) LOAD(fmi2SetFMUstate)
    LOAD(fmi2FreeFMUstate) LOAD(fmi2SerializedFMUstateSize) LOAD(fmi2SerializeFMUstate)
    LOAD(fmi2DeSerializeFMUstate) LOAD(fmi2GetDirectionalDerivative) LOAD(fmi2SetRealInputDerivatives)
    LOAD(fmi2GetRealOutputDerivatives) LOAD(fmi2DoStep) LOAD(fmi2CancelStep) LOAD(fmi2GetStatus)
    LOAD(fmi2GetRealStatus) LOAD(fmi2GetIntegerStatus) LOAD(fmi2GetBooleanStatus)
    LOAD(fmi2GetStringStatus) LOAD(fmi2EnterEventMode) LOAD(fmi2NewDiscreteStates)
    LOAD(fmi2EnterContinuousTimeMode) LOAD(fmi2CompletedIntegratorStep) LOAD(fmi2SetTime)
    LOAD(fmi2SetContinuousStates) LOAD(fmi2GetDerivatives) LOAD(fmi2GetEventIndicators)
    LOAD(fmi2GetContinuousStates) LOAD(fmi2GetNominalsOfContinuousStates)
    if (failed) return 1;

    CHECK(strcmp(fmi2GetVersion(), fmi2Version) == 0, "fmi2GetVersion is 2.0");
    CHECK(strcmp(fmi2GetTypesPlatform(), fmi2TypesPlatform) == 0, "fmi2GetTypesPlatform is default");

    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    CHECK(fmi2Instantiate("c", fmi2CoSimulation, "{not-the-guid}", resources, &callbacks, fmi2False, fmi2False) == NULL,
          "a wrong GUID is refused");
    CHECK(strstr(last_message, "does not match") != NULL, "the GUID refusal says why");
    CHECK(fmi2Instantiate("c", (fmi2Type)7, guid, resources, &callbacks, fmi2False, fmi2False) == NULL,
          "an unknown fmuType is refused");

    /* Model Exchange: one evaluation of the derivatives at a set state. */
    fmi2Component me = fmi2Instantiate("me", fmi2ModelExchange, guid, resources, &callbacks, fmi2False, fmi2False);
    CHECK(me != NULL, "Model Exchange instantiation succeeds");
    if (!me) return 1;
    CHECK(fmi2SetupExperiment(me, fmi2False, 0.0, 0.0, fmi2False, 0.0) == fmi2OK, "ME setup");
    CHECK(fmi2EnterInitializationMode(me) == fmi2OK && fmi2ExitInitializationMode(me) == fmi2OK, "ME initialization");
    fmi2EventInfo info;
    CHECK(fmi2NewDiscreteStates(me, &info) == fmi2OK && info.newDiscreteStatesNeeded == fmi2False,
          "one fmi2NewDiscreteStates settles the event");
    CHECK(fmi2DoStep(me, 0.0, 1e-3, fmi2True) == fmi2Error && strstr(last_message, "Co-Simulation function") != NULL,
          "fmi2DoStep is refused on a Model Exchange instance, saying why");
    CHECK(fmi2EnterContinuousTimeMode(me) == fmi2OK, "enter continuous-time mode");
    fmi2Real x[5] = {0.01, 0.0, 0.0, 0.0, 0.0}, dx[5], z[6], nominal[5];
    CHECK(fmi2SetTime(me, 0.0) == fmi2OK && fmi2SetContinuousStates(me, x, 5) == fmi2OK, "set the states");
    CHECK(fmi2GetDerivatives(me, dx, 5) == fmi2OK, "get the derivatives");
    /* Table 1 (m_u 37 kg, k_s 30 kN/m, c_s 3 kN.s/m, k_t 425 kN/m), hub displaced 1 cm, all else at
       rest: the unloaded top mount carries no force, so the shock absorber takes the spring's
       k_s x1 at once (node velocity k_s x1 / c_s) and only the tyre accelerates the hub. */
    CHECK(dx[0] == 0.0 && fabs(dx[1] + 425e3 * 0.01 / 37.0) < 1e-9 && fabs(dx[2] - 30e3 * 0.01 / 3000.0) < 1e-12,
          "der(hub.v) = -k_t x1 / m_u and der(mount.z) = k_s x1 / c_s");
    CHECK(fmi2SetContinuousStates(me, x, 4) == fmi2Error && strstr(last_message, "this FMU has 5") != NULL,
          "a wrong state count is refused");
    CHECK(fmi2GetEventIndicators(me, z, 6) == fmi2OK && z[3] == 1.0 && z[4] == 1.0 && z[5] == 1.0,
          "get the event indicators (a tyre that cannot lift and no stops: constant 1s)");
    CHECK(fmi2GetNominalsOfContinuousStates(me, nominal, 5) == fmi2OK && nominal[0] == 0.01, "nominals");
    CHECK(fmi2SetInteger(me, NULL, 0, NULL) == fmi2OK,
          "in continuous-time mode an Integer set that changes nothing is accepted");
    CHECK(fmi2EnterEventMode(me) == fmi2OK && fmi2Terminate(me) == fmi2OK, "event mode and terminate");
    fmi2FreeInstance(me);
    CHECK(fmi2Instantiate("c", fmi2CoSimulation, guid, resources, NULL, fmi2False, fmi2False) == NULL,
          "NULL callbacks are refused");

    fmi2Component c = fmi2Instantiate("c", fmi2CoSimulation, guid, resources, &callbacks, fmi2False, fmi2False);
    CHECK(c != NULL, "instantiation succeeds");
    if (!c) return 1;

    int before = errors_logged;
    CHECK(fmi2DoStep(c, 0.0, 1e-3, fmi2True) == fmi2Error, "fmi2DoStep before initialization is an error");
    CHECK(errors_logged == before + 1 && strstr(last_message, "fmi2DoStep") != NULL, "and is logged by name");
    CHECK(fmi2DoStep(NULL, 0.0, 1e-3, fmi2True) == fmi2Error, "a NULL component is an error");
    fmi2Real values[2];
    CHECK(fmi2GetReal(c, NULL, 2, values) == fmi2Error, "fmi2GetReal in Instantiated is an error");

    CHECK(fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) == fmi2OK, "setup");
    CHECK(fmi2EnterInitializationMode(c) == fmi2OK, "enter initialization");
    fmi2Real step = 0.01;
    CHECK(fmi2SetReal(c, &road, 1, &step) == fmi2OK, "set road.z");
    CHECK(fmi2GetReal(c, NULL, 2, values) == fmi2Error, "NULL value references with n > 0 are refused");
    CHECK(fmi2GetReal(c, NULL, 0, NULL) == fmi2OK, "n = 0 with NULL arrays is fine");
    CHECK(fmi2ExitInitializationMode(c) == fmi2OK, "exit initialization");

    fmi2Real t = 0.0, h = 1e-3;
    for (int i = 0; i < 1000; i++, t += h) {
        if (fmi2DoStep(c, t, h, fmi2True) != fmi2OK) {
            CHECK(0, "1000 steps");
            break;
        }
    }
    CHECK(fmi2GetReal(c, out, 2, values) == fmi2OK, "read the outputs");
    printf("hub.z %.17g\nbody.z %.17g\n", values[0], values[1]);
    fmi2Real last = -1.0;
    CHECK(fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &last) == fmi2OK && last > 0.999999 && last < 1.000001,
          "fmi2LastSuccessfulTime is 1 s");

    /* Save, serialize, run on, restore from the bytes, run again: the same values to the bit. */
    fmi2FMUstate state = NULL;
    size_t size = 0;
    CHECK(fmi2GetFMUstate(c, &state) == fmi2OK && state != NULL, "get FMU state");
    CHECK(fmi2SerializedFMUstateSize(c, state, &size) == fmi2OK && size > 0, "serialized size");
    fmi2Byte *bytes = malloc(size);
    CHECK(fmi2SerializeFMUstate(c, state, bytes, size) == fmi2OK, "serialize");
    CHECK(fmi2SerializeFMUstate(c, state, bytes, size - 1) == fmi2Error, "a too small buffer is refused");
    fmi2Real first[2], second[2];
    for (int i = 0; i < 10; i++) fmi2DoStep(c, 1.0 + i * h, h, fmi2True);
    fmi2GetReal(c, out, 2, first);
    fmi2FMUstate restored = NULL;
    CHECK(fmi2DeSerializeFMUstate(c, bytes, size, &restored) == fmi2OK && restored != NULL, "deserialize");
    bytes[size / 2] ^= 0x40;
    fmi2FMUstate corrupted = NULL;
    CHECK(fmi2DeSerializeFMUstate(c, bytes, size, &corrupted) == fmi2Error && corrupted == NULL,
          "corrupted bytes are refused");
    CHECK(fmi2SetFMUstate(c, restored) == fmi2OK, "set FMU state");
    for (int i = 0; i < 10; i++) fmi2DoStep(c, 1.0 + i * h, h, fmi2True);
    fmi2GetReal(c, out, 2, second);
    CHECK(memcmp(first, second, sizeof first) == 0, "the continuation is bit-identical");
    CHECK(fmi2FreeFMUstate(c, &state) == fmi2OK && state == NULL, "free FMU state");
    CHECK(fmi2FreeFMUstate(c, &restored) == fmi2OK, "free the restored state");
    free(bytes);

    CHECK(fmi2Terminate(c) == fmi2OK, "terminate");
    CHECK(fmi2DoStep(c, 1.01, h, fmi2True) == fmi2Error, "no step after terminate");
    CHECK(fmi2Reset(c) == fmi2OK, "reset");
    fmi2FreeInstance(c);
    close_library(lib);

    printf("c_host: %d passed, %d failed\n", passed, failed);
    return failed ? 1 : 0;
}
