/* The logger callback the Rust test host hands to FMUs. fmi2CallbackLogger is variadic
 * (printf-style), which stable Rust cannot define: this formats the message and passes the finished
 * text to a plain Rust function. */
#include <stdarg.h>
#include <stdio.h>
#include "fmi2FunctionTypes.h"

/* Defined in Rust (tests/src/lib.rs). */
void fmu_test_log_sink(fmi2ComponentEnvironment env, fmi2String instance, int status,
                       fmi2String category, const char *message);

void fmu_test_logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                     fmi2String category, fmi2String format, ...) {
    char buffer[4096];
    va_list args;
    va_start(args, format);
    vsnprintf(buffer, sizeof buffer, format ? format : "(null format)", args);
    va_end(args);
    fmu_test_log_sink(env, instance, (int)status, category, buffer);
}
