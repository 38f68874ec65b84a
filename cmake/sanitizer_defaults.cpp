// Linked into every executable of a TALUS_SANITIZE build: the sanitizers' own
// hooks for default options, so `ctest` and `mpiexec` need no environment.
// ASAN_OPTIONS / LSAN_OPTIONS / UBSAN_OPTIONS given at run time still win.

extern "C" {

// abort_on_error: a finding ends the process with SIGABRT, which CTest reports as
// a failure even where a subprocess's exit code is not checked.
const char* __asan_default_options() { return "abort_on_error=1:detect_stack_use_after_return=1"; }

const char* __ubsan_default_options() { return "print_stacktrace=1:halt_on_error=1"; }

// Open MPI and its runtime (PMIx, hwloc, libevent) keep allocations alive past
// MPI_Finalize by design; our own leaks still fail the test.
const char* __lsan_default_suppressions() {
  return "leak:libmpi.so\n"
         "leak:libopen-pal.so\n"
         "leak:libopen-rte.so\n"
         "leak:libpmix.so\n"
         "leak:libhwloc.so\n"
         "leak:libevent\n"
         "leak:mca_\n";
}

}  // extern "C"
