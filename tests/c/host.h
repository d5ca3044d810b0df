/* What the FMI 2.0 and FMI 3.0 C hosts share: loading a shared library on Linux (dlopen) and
 * Windows (LoadLibrary; the hosts are built with mingw and run under Wine by the tests), and the
 * CHECK macro that counts into the host's `passed` and `failed`. */
#ifndef FMU_TEST_HOST_H
#define FMU_TEST_HOST_H
#include <stdio.h>
#ifdef _WIN32
#include <windows.h>
typedef HMODULE Library;
static Library open_library(const char *path) { return LoadLibraryA(path); }
static void *symbol(Library lib, const char *name) { return (void *)GetProcAddress(lib, name); }
static void close_library(Library lib) { FreeLibrary(lib); }
static const char *library_error(void) { return "LoadLibrary failed"; }
#else
#include <dlfcn.h>
typedef void *Library;
static Library open_library(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *symbol(Library lib, const char *name) { return dlsym(lib, name); }
static void close_library(Library lib) { dlclose(lib); }
static const char *library_error(void) { return dlerror(); }
#endif

#define CHECK(cond, what)                                             \
    do {                                                              \
        if (cond) {                                                   \
            passed++;                                                 \
        } else {                                                      \
            failed++;                                                 \
            printf("FAILED: %s (line %d)\n", what, __LINE__);         \
        }                                                             \
    } while (0)
#endif
