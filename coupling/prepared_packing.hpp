// A packing prepared for the material points of a dem_rve material: the RVE
// state every point starts from (a copy each), the micro parameters it was made
// with, and what was measured on it. Made by prepare_packing()
// (rve_preparation.hpp), stored by prepared_packing_hdf5.hpp.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "dem/rve.hpp"

namespace talus::coupling {

struct PreparedPacking {
  dem::RveParams params;          // the run's micro parameters (the run's friction, not the compaction's)
  dem::Rve::State state;          // relaxed state, box centred on the origin
  double solid_density = 0.0;     // kg/m^3, of the spheres
  double pressure = 0.0;          // Pa, measured at the end (contact + Reynolds)
  double porosity = 0.0;          // -
  double coordination = 0.0;      // 2 contacts / particles
  double unbalanced_ratio = 0.0;  // mean |f_i| / mean contact force, at the end
  double constrained_modulus = 0.0;  // M = dσ_zz/dε_zz of a small uniaxial strain probe, Pa
  double dt = 0.0;                // DEM step it was relaxed with, s
  // The scene keys (relative to the material's rve table, e.g. "contact.kn") and
  // their values as TOML text, as prepared: a run must match every one of them.
  std::vector<std::pair<std::string, std::string>> keys;

  double mean_diameter() const {  // m
    double sum = 0.0;
    for (double r : state.particles.radius) sum += 2.0 * r;
    return state.particles.radius.empty() ? 0.0 : sum / static_cast<double>(state.particles.radius.size());
  }
  double bulk_density() const { return solid_density * (1.0 - porosity); }  // ρ_s (1 − n0), kg/m^3
};

}  // namespace talus::coupling
