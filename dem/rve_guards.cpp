#include "dem/rve_guards.hpp"

#include "text/number_text.hpp"

namespace talus::dem {
namespace {

// 4 digits: enough to read a message by; a limit rounded down passes the check.
std::string number(double v) { return text::number_text(v, 4); }
std::string limit_number(double v) { return text::upper_limit_text(v, 4); }

}  // namespace

std::string flow_step_failure(const Drift& d, double dt, double limit, double limit_fraction, std::uint64_t step) {
  if (!(d.flow_step > limit && d.intact())) return {};
  return "particle " + std::to_string(d.fastest) + " moved " + number(d.flow_step) +
         " m relative to the imposed flow in one step of " + number(dt) + " s at step " + std::to_string(step) +
         " (peculiar speed |c| = " + number(d.speed) + " m/s), more than " + number(limit_fraction) +
         " r_min = " + number(limit) +
         " m: contacts are not resolved (spheres can pass through each other). Use a time step of at most " +
         number(0.5 * limit / d.speed) + " s or a lower loading rate";
}

std::string state_failure(const Drift& d, const Mat3& branch_force_sum, std::uint64_t step) {
  if (d.intact() && branch_force_sum.allFinite()) return {};
  return "RVE state turned non-finite or a particle escaped the box at step " + std::to_string(step) +
         " (time step too large?)";
}

std::string overlap_failure(const DeepestOverlap& o, double limit, std::uint64_t step) {
  return "overlap of particles " + std::to_string(o.i) + " and " + std::to_string(o.j) + " reached " +
         number(o.ratio) + " of the smaller radius at step " + std::to_string(step) + ", more than " + number(limit) +
         " (spheres passing through each other: reduce the loading rate or the time step)";
}

std::string porosity_failure(double volume, double solid_volume, std::uint64_t step) {
  if (volume > solid_volume) return {};
  return "porosity " + number(1.0 - solid_volume / volume) + " left (0, 1) at step " + std::to_string(step) +
         ": the box volume " + number(volume) + " m^3 is below the solid volume " + number(solid_volume) + " m^3";
}

std::string hertz_step_failure(double dt, double deepest, double critical, std::uint64_t step) {
  if (!(dt > critical)) return {};
  return "DEM time step " + number(dt) + " s became unstable at step " + std::to_string(step) + ": an overlap of " +
         number(deepest) + " m stiffens the Hertz contact to a critical step of " + limit_number(critical) +
         " s (reduce the time step or the loading rate)";
}

}  // namespace talus::dem
