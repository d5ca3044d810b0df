/* The yardstick of the exact step's cost (tests/benches/do_step.rs): a Co-Simulation FMU binary of
 * the kind the Modelica Reference FMUs are, written here for the comparison. The van der Pol
 * oscillator (der(x0) = x1, der(x1) = mu (1 - x0^2) x1 - x0) integrated by forward Euler at a fixed
 * 10 ms solver step, as their VanDerPol is, so that a 1 ms communication step takes one Euler step
 * in ten and the rest of the calls are the FMI layer alone. Every entry point checks the instance
 * and its state against the states it is allowed in, and logs why it refuses; fmi2DoStep checks the
 * communication point, the step size and the stop time before it integrates.
 *
 * Only the functions the benchmark calls are defined: this is not an FMU archive, only its binary. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fmi2Functions.h"

/* The life of an instance, one bit per state, so that each function's allowed states are a mask. */
enum {
    INSTANTIATED = 1 << 0,
    INITIALIZATION = 1 << 1,
    STEP_COMPLETE = 1 << 2,
    TERMINATED = 1 << 3,
    FAILED = 1 << 4,
};

enum { VR_TIME, VR_X0, VR_DER_X0, VR_X1, VR_DER_X1, VR_MU, VR_COUNT };

#define SOLVER_STEP 1e-2

typedef struct {
    fmi2CallbackFunctions callbacks;
    char name[64];
    int state;
    double start_time, stop_time, next_point, time;
    long steps;
    double x0, x1, mu;
} Instance;

static void refuse(Instance *in, const char *format, ...) {
    char text[256];
    va_list args;
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    in->callbacks.logger(in->callbacks.componentEnvironment, in->name, fmi2Error, "logStatusError",
                         "%s", text);
}

/* Whether `function` may be called in the instance's state; if not, says so. */
static int allowed(Instance *in, int states, const char *function) {
    if (in->state & states) return 1;
    refuse(in, "%s is not allowed in this state (%d)", function, in->state);
    return 0;
}

/* Whether two times are the same communication point, to a relative 1e-12. */
static int same_time(double a, double b) {
    return fabs(a - b) <= 1e-12 * fmax(1.0, fmax(fabs(a), fabs(b)));
}

static void derivatives(const Instance *in, double *der_x0, double *der_x1) {
    *der_x0 = in->x1;
    *der_x1 = in->mu * (1.0 - in->x0 * in->x0) * in->x1 - in->x0;
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                              const fmi2CallbackFunctions *callbacks, fmi2Boolean visible,
                              fmi2Boolean logging) {
    (void)guid;
    (void)resources;
    (void)visible;
    (void)logging;
    if (!callbacks || !callbacks->logger || !name || type != fmi2CoSimulation) return NULL;
    Instance *in = calloc(1, sizeof *in);
    if (!in) return NULL;
    in->callbacks = *callbacks;
    snprintf(in->name, sizeof in->name, "%s", name);
    in->state = INSTANTIATED;
    in->stop_time = INFINITY;
    in->x0 = 2.0;
    in->x1 = 0.0;
    in->mu = 1.0;
    return in;
}

void fmi2FreeInstance(fmi2Component c) { free(c); }

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolerance_defined, fmi2Real tolerance,
                               fmi2Real start, fmi2Boolean stop_defined, fmi2Real stop) {
    (void)tolerance_defined;
    (void)tolerance;
    Instance *in = c;
    if (!in || !allowed(in, INSTANTIATED, "fmi2SetupExperiment")) return fmi2Error;
    in->start_time = in->time = in->next_point = start;
    in->stop_time = stop_defined ? stop : INFINITY;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    Instance *in = c;
    if (!in || !allowed(in, INSTANTIATED, "fmi2EnterInitializationMode")) return fmi2Error;
    in->state = INITIALIZATION;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Instance *in = c;
    if (!in || !allowed(in, INITIALIZATION, "fmi2ExitInitializationMode")) return fmi2Error;
    in->state = STEP_COMPLETE;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    Instance *in = c;
    if (!in || !allowed(in, STEP_COMPLETE | FAILED, "fmi2Terminate")) return fmi2Error;
    in->state = TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    Instance *in = c;
    if (!in || !allowed(in, INITIALIZATION | STEP_COMPLETE | TERMINATED | FAILED, "fmi2GetReal"))
        return fmi2Error;
    if (nvr > 0 && (!vr || !value)) {
        refuse(in, "fmi2GetReal: NULL array for %zu values", nvr);
        return fmi2Error;
    }
    double der_x0, der_x1;
    derivatives(in, &der_x0, &der_x1);
    for (size_t i = 0; i < nvr; i++) {
        switch (vr[i]) {
        case VR_TIME: value[i] = in->time; break;
        case VR_X0: value[i] = in->x0; break;
        case VR_DER_X0: value[i] = der_x0; break;
        case VR_X1: value[i] = in->x1; break;
        case VR_DER_X1: value[i] = der_x1; break;
        case VR_MU: value[i] = in->mu; break;
        default: refuse(in, "fmi2GetReal: no variable has value reference %u", vr[i]); return fmi2Error;
        }
    }
    return fmi2OK;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real point, fmi2Real h, fmi2Boolean no_prior_state) {
    (void)no_prior_state;
    Instance *in = c;
    if (!in || !allowed(in, STEP_COMPLETE, "fmi2DoStep")) return fmi2Error;
    if (!same_time(point, in->next_point)) {
        refuse(in, "fmi2DoStep: the communication point %.16g is not the instance's time %.16g", point,
               in->next_point);
        in->state = FAILED;
        return fmi2Error;
    }
    if (!(h > 0)) {
        refuse(in, "fmi2DoStep: the step size %g is not positive", h);
        return fmi2Error;
    }
    const double next = point + h;
    if (next > in->stop_time && !same_time(next, in->stop_time)) {
        refuse(in, "fmi2DoStep: a step to %.16g passes the stop time %.16g", next, in->stop_time);
        return fmi2Error;
    }
    for (;;) {
        const double solver_next = in->time + SOLVER_STEP;
        if (solver_next > next && !same_time(solver_next, next)) break;
        double der_x0, der_x1;
        derivatives(in, &der_x0, &der_x1);
        in->x0 += SOLVER_STEP * der_x0;
        in->x1 += SOLVER_STEP * der_x1;
        in->steps++;
        /* From the start and the count, so that the time does not drift by rounding. */
        in->time = in->start_time + (double)in->steps * SOLVER_STEP;
    }
    in->next_point = next;
    return fmi2OK;
}
