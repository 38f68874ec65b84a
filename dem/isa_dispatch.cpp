#include "dem/isa_dispatch.hpp"

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace talus::dem::isa {
namespace {

constexpr Level kLevels[] = {Level::baseline, Level::avx2, Level::avx512};

Level highest_supported() {
  Level best = Level::baseline;
  for (const Level l : kLevels)
    if (supported(l)) best = l;
  return best;
}

// The highest supported level, capped by TALUS_ISA.
Level initial_level() {
  const Level best = highest_supported();
  const char* env = std::getenv("TALUS_ISA");
  if (env == nullptr || *env == '\0') return best;
  for (const Level l : kLevels)
    if (std::string(env) == name(l)) return l < best ? l : best;
  // Thrown from inside a force call it would be reported as that call's failure: say so here.
  std::fprintf(stderr, "talus: TALUS_ISA=%s is not a vector level (baseline, avx2 or avx512): using %s\n", env,
               name(best));
  return best;
}

Level& level() {
  static Level l = initial_level();
  return l;
}

}  // namespace

const char* name(Level l) {
  switch (l) {
    case Level::avx2: return "avx2";
    case Level::avx512: return "avx512";
    case Level::baseline: break;
  }
  return "baseline";
}

bool supported(Level l) {
#if defined(__x86_64__) && defined(__GNUC__) && !defined(TALUS_ISA_BASELINE_ONLY)
  __builtin_cpu_init();  // idempotent; needed if a static initialiser asks first
  switch (l) {
    case Level::baseline: return true;
    case Level::avx2: return __builtin_cpu_supports("avx2");
    case Level::avx512:
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512cd") &&
             __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq") &&
             __builtin_cpu_supports("avx512vl");
  }
  return false;
#else
  return l == Level::baseline;
#endif
}

Level active() { return level(); }

Level set_active(Level l) {
  if (!supported(l)) throw std::invalid_argument(std::string("this CPU does not run the vector level ") + name(l));
  const Level before = level();
  level() = l;
  return before;
}

}  // namespace talus::dem::isa
