// The guards of a DEM step: each tests what the step left and, when it is
// unsound, returns the message that names the trouble (empty when sound). The
// Rve resets to its rollback and throws with it (Rve::fail); the tests are a
// few compares per step, the messages are built only on failure.
#pragma once

#include <cstdint>
#include <string>

#include "dem/contact_forces.hpp"
#include "dem/integrator.hpp"

namespace talus::dem {

// High-rate guard: a particle moved more than `limit` (m; flow_step_limit r_min)
// relative to the imposed flow in the step `step` of `dt` (s), so spheres can
// pass through each other within a step.
std::string flow_step_failure(const Drift& d, double dt, double limit, double limit_fraction, std::uint64_t step);

// The state after the forces: non-finite, a particle lost, or a branch-force
// sum that is not finite (NaN or inf from a contact).
std::string state_failure(const Drift& d, const Mat3& branch_force_sum, std::uint64_t step);

// Overlap guard: the deepest pair `o` past `limit` of its smaller radius.
std::string overlap_failure(const DeepestOverlap& o, double limit, std::uint64_t step);

// The box volume `volume` (m³) at or below the solid volume: porosity left (0, 1).
std::string porosity_failure(double volume, double solid_volume, std::uint64_t step);

// A Hertz overlap `deepest` (m) whose critical step `critical` (s) fell below dt.
std::string hertz_step_failure(double dt, double deepest, double critical, std::uint64_t step);

}  // namespace talus::dem
