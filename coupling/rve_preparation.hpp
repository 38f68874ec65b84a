// RVE preparation: the packing a dem_rve material's points start from. A loose
// random packing is compacted isotropically to p0 by a servo on a diagonal ∇v
// (low friction → dense), relaxed with the run's friction until it is static
// at p0, and probed for its constrained modulus. Conventions: ../shared/design.md.
#pragma once

#include <functional>
#include <stdexcept>
#include <string>

#include "coupling/prepared_packing.hpp"
#include "dem/packing.hpp"
#include "dem/rve.hpp"

namespace talus::coupling {

struct PreparationSettings {
  double pressure = 1.0e3;          // p0, Pa (p = −tr(σ_c + σ_R)/3)
  double friction = 0.1;            // Coulomb μ while compacting
  double inertial_number = 1e-2;    // cap on the compaction rate: ε̇ d̄ √(ρ_s/p0) ≤ this
  double unbalanced_ratio = 1e-3;   // relaxed below this: mean |net force| / mean contact normal force
  double pressure_tolerance = 0.02; // and |p − p0| ≤ this × p0
  double dt = 0.0;                  // DEM step, s; 0 = dt_fraction × critical step
  double dt_fraction = 0.2;
  double max_time = 1.0;            // DEM seconds of compaction + relaxation before giving up
  double probe_strain = 1e-4;       // uniaxial strain of the modulus probe
};

// Where a preparation stands (progress lines, and what a failed one reached).
struct PreparationStatus {
  std::string phase;                 // "compaction" (friction of the settings) or "relaxation" (the run's)
  double time = 0.0;                 // DEM time so far, s
  double pressure = 0.0;             // Pa, averaged over the last window
  double unbalanced_ratio = 0.0;     // at the last step
  double porosity = 0.0;
  double coordination = 0.0;
  double strain_rate = 0.0;          // servo ε̇ of the last window, 1/s
  std::string text(double p0) const; // one line: phase, t, p/p0, ratio, porosity, Z, ε̇
};

// A preparation that could not run (key "preparation.dt", "damping.coefficient")
// or did not converge ("preparation.max_time"); `key` is relative to the rve table.
class PreparationError : public std::runtime_error {
 public:
  PreparationError(std::string key, const std::string& message, PreparationStatus reached)
      : std::runtime_error(message), key(std::move(key)), reached(std::move(reached)) {}
  std::string key;
  PreparationStatus reached;
};

// Compacts `loose` (box centred on the origin, particles at rest) with the
// run's parameters but the settings' friction, relaxes it with `run_params`,
// and measures it. Fills every field of PreparedPacking but `keys` (the scene's
// record: packing_keys()). The state starts the run's clock: time, steps, L0 =
// L, no re-bases. `progress` gets a line about every wall second and at the end of each stage. Throws
// PreparationError, or dem::RveError if the DEM stops (unstable step...).
PreparedPacking prepare_packing(dem::Packing loose, const dem::RveParams& run_params,
                                const PreparationSettings& settings,
                                const std::function<void(const std::string&)>& progress);

// The DEM step of a preparation (s), after the checks prepare_packing makes
// before any work, so a command can validate every material first. Throws
// PreparationError naming preparation.dt (above the critical step) or
// damping.coefficient (a drag c dt/m > 1 on the lightest sphere overshoots in
// one step), std::invalid_argument (contact parameters) or dem::RveError (a box
// thinner than 2 r_c).
double preparation_time_step(const dem::Packing& loose, const dem::RveParams& run_params,
                             const PreparationSettings& settings);

// Mean |net force| over the particles / mean contact normal force, the latter
// from the contact stress: Σ_c |l| f_n = −V tr σ_c, with |l| the surface-weighted
// mean diameter 2 Σr³/Σr² (a sphere's contacts go as its surface). `contact_stress`
// of the same configuration as rve.particles().force. Infinite without contacts
// (no contact network, nothing balanced).
double unbalanced_ratio(const dem::Rve& rve, const dem::Mat3& contact_stress);

// The constrained modulus M (Pa) prepare_packing measures on its relaxed state
// (PreparedPacking::constrained_modulus): a uniaxial probe of `probe_strain` on a
// copy of `relaxed` with DEM step `dt`. Deterministic: a stored M can be recomputed.
double measure_constrained_modulus(const dem::Rve& relaxed, double dt, double probe_strain);

}  // namespace talus::coupling
