// Linked into every executable of a TALUS_SANITIZE build: the sanitizers' own
// hooks for default options, so `ctest` and `mpiexec` need no environment.
// ASAN_OPTIONS / UBSAN_OPTIONS given at run time still win.

extern "C" {

// abort_on_error: a finding ends the process with SIGABRT, which CTest (and the
// fuzz tests, which judge signals) report as a failure.
// detect_leaks=0: Open MPI leaks by design at MPI_Finalize from components it has
// dlclose'd by then, so LeakSanitizer sees frames of no module and no suppression
// by library name can match them; every talus process initialises MPI.
const char* __asan_default_options() { return "abort_on_error=1:detect_leaks=0"; }

const char* __ubsan_default_options() { return "print_stacktrace=1:halt_on_error=1"; }

}  // extern "C"
