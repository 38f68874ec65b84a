// Quiescent RVEs (materials[].rve.sleep; design.md "Effects a scene declares"): a
// point whose loading is negligible and whose RVE is in equilibrium keeps the
// stress of its last stepped update and does not step DEM. Its RVE is frozen,
// not approximated: on waking it continues from the state it fell asleep in.
//
// Loading: the strain increment ‖∇v‖ Δt of the point's whole ∇v (spin included:
// a sleeping point does not turn its held stress, so a spin must wake it). A point
// falls asleep only after a stepped update with ‖∇v‖ Δt <= strain_increment, and
// wakes as soon as the sum of ‖∇v‖ Δt over its sleeping steps would pass `strain`:
// a sleep skips at most `strain`. The two differ on purpose: under a steady creep
// of e per step a point that fell asleep at e <= strain would sleep strain/e steps,
// step one, and sleep again, skipping nearly all of the creep; with e <= strain_increment
// it skips at most strain_increment per step of the run.
// Equilibrium, at the end of that stepped update: the unbalanced-force ratio
// mean_i |f_i| / mean contact normal force (Yade's unbalancedForce; the preparation's
// unbalanced_ratio, coupling/rve_preparation.hpp) and the kinetic ratio K / (p V)
// (K = ½ Σ m |c|² of the fluctuations; 2K/3V is the size of the Reynolds stress,
// so this is that stress against the pressure). An RVE without contacts or
// without pressure never sleeps.
#pragma once

#include <cstdint>

#include "dem/rve.hpp"

namespace talus::coupling {

struct SleepTolerances {
  double strain_increment = 1e-7;  // the largest ‖∇v‖ Δt of the step a point falls asleep in
  double strain = 1e-6;            // the most Σ ‖∇v‖ Δt a sleep skips
  double unbalanced_force = 1e-3;  // mean |f_i| / mean contact normal force
  double kinetic_energy = 1e-6;    // K / (p V)
};

// A point's sleep: part of its record (packed, checkpointed, rolled back with it).
struct SleepState {
  bool asleep = false;
  double strain = 0.0;        // Σ ‖∇v‖ Δt over the steps of the current sleep
  double skipped_time = 0.0;  // RVE time not stepped over all sleeps, s: rve.time() + skipped_time = t / time_scale
  bool operator==(const SleepState&) const = default;
};

// ‖∇v‖ Δt (Frobenius norm): the strain and rotation increment of one MPM step.
double strain_increment(const dem::Mat3& grad_v, double dt);

// K / (p V); NaN without pressure.
double kinetic_energy_ratio(double kinetic_energy, double pressure, double volume);

// The measures of a stepped update against the tolerances (a NaN or inf measure: awake).
bool may_fall_asleep(const SleepTolerances& tol, double strain_increment, double unbalanced_force_ratio,
                     double kinetic_energy_ratio);

}  // namespace talus::coupling
