// When a clock counts as having reached a time. The MPM clock sums steps of dt, so
// it lands on a duration, an output time or a stage end only to round-off: a time
// within kTimeReachedTolerance (relative) below the target has reached it, so no
// extra step of ~1e-16 s is taken and no output is written twice.
#pragma once

#include <cmath>
#include <cstdint>

namespace talus::mpm {

inline constexpr double kTimeReachedTolerance = 1e-12;

// t >= target up to the round-off of a summed clock (times are >= 0).
inline bool time_reached(double t, double target) { return t >= target * (1 - kTimeReachedTolerance); }

// Index of the first output time k*every (k integer) strictly after `time`.
inline std::uint64_t next_index_after(double time, double every) {
  // The small relative slack keeps an output exactly at k*every from being repeated.
  return static_cast<std::uint64_t>(std::floor(time / every * (1 + kTimeReachedTolerance) + kTimeReachedTolerance)) + 1;
}

}  // namespace talus::mpm
