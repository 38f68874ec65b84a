// How a step meets a time the run must land on: the end of the run exactly, an output
// time where that costs little. One rule for both, so a run stopped at an output time
// and resumed takes the same steps as the run that did not stop (bitwise restarts).
#pragma once

#include "mpm/time_reached.hpp"

namespace talus::mpm {

// An output time is landed on only by steps of at least this fraction of the stable step;
// a closer one is written at the step after (a tiny output.every must not make a run crawl).
inline constexpr double kMinLandingFraction = 0.5;

// The step to take from `t` instead of the stable `dt` toward `target`: the rest of the way
// when it is within one step (down to kMinLandingFraction of dt; below that only with
// `must_land`), half of it when it is within 1 + kMinLandingFraction steps (so the next step
// lands instead of being a sliver), `dt` otherwise.
inline double landing_step(double t, double dt, double target, bool must_land) {
  if (time_reached(t, target)) return dt;
  const double rest = target - t;
  // Within round-off of one step (a schedule of whole steps, e.g. a prescribed motion's):
  // that one step, stretched by at most 1e-9, not two half steps.
  if (rest <= dt * (1 + 1e-9)) return rest >= kMinLandingFraction * dt || must_land ? rest : dt;
  if (rest < (1 + kMinLandingFraction) * dt) return 0.5 * rest;
  return dt;
}

}  // namespace talus::mpm
