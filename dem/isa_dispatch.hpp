// One source compiled per x86-64 vector level and chosen once at run time, so the
// portable binary uses the wide vectors the machine has (issue 11 §2). A loop is
// dispatched by wrapping it in a lambda: isa::dispatch([&] { kernel(...); }). The
// lambda and everything it calls are inlined (gnu::flatten) into one copy per level
// compiled with that level's target attribute; what cannot be inlined is called as
// the baseline build of it, so no wide instruction leaks into code the baseline runs.
// Results are bitwise the same on every level only if the kernels' TU is compiled
// with -ffp-contract=off (no FMA: AVX-512 implies it) and without reassociation:
// vector lanes then do the IEEE operations the scalar code does, in the same order.
#pragma once

namespace talus::dem::isa {

enum class Level { baseline, avx2, avx512 };  // x86-64 (SSE2); + AVX2; + AVX-512 F/CD/BW/DQ/VL (x86-64-v4)

const char* name(Level level);  // "baseline" | "avx2" | "avx512"
// This build has the level (TALUS_ISA_BASELINE_ONLY, the sanitized build, has only the
// baseline) and this CPU and its OS run it.
bool supported(Level level);
// The level dispatch() runs: chosen once, the highest supported, capped by the
// environment variable TALUS_ISA (baseline | avx2 | avx512: a level above the CPU's
// is capped to it; another value is named in a warning on stderr and ignored).
Level active();
// Runs dispatch() at `level` from now on (tests; throws std::invalid_argument if the
// CPU lacks it). Returns the level that was active.
Level set_active(Level level);

#if defined(__x86_64__) && defined(__GNUC__) && !defined(TALUS_ISA_BASELINE_ONLY)
template <class F>
[[gnu::flatten]] inline decltype(auto) run_baseline(F& f) {
  return f();
}
template <class F>
[[gnu::flatten, gnu::target("avx2")]] inline decltype(auto) run_avx2(F& f) {
  return f();
}
template <class F>
[[gnu::flatten, gnu::target("avx512f,avx512cd,avx512bw,avx512dq,avx512vl")]] inline decltype(auto) run_avx512(F& f) {
  return f();
}
// f() compiled for the active level (one switch per call: dispatch whole loops, not elements).
template <class F>
decltype(auto) dispatch(F&& f) {
  switch (active()) {
    case Level::avx512: return run_avx512(f);
    case Level::avx2: return run_avx2(f);
    case Level::baseline: break;
  }
  return run_baseline(f);
}
#else
template <class F>
decltype(auto) dispatch(F&& f) {
  return f();
}
#endif

}  // namespace talus::dem::isa
