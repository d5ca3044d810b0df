/* Linked into a test FMU with -z nodelete, this makes its library behave as pythonfmu3's do at
 * process exit: the dynamic loader keeps the library mapped when the host closes it, and at exit
 * its ELF destructor runs and brings the process down (pythonfmu3's reads memory its own C++
 * static destructors freed, which glibc catches only now and then; this one aborts every time).
 * A host program that ends its process without running the finalizers exits with its own code
 * (tests/python/test_simulate.py, test_fmu_host.py). */
#include <stdlib.h>

__attribute__((destructor)) static void abort_at_exit(void) { abort(); }
