// Contact parameters of a material as the scene names them (fixed after set-up),
// kept apart from the contact history. contact_model() turns them into types.
#pragma once

#include <string>

namespace talus::dem {

struct ContactParams {
  std::string normal = "hertz";         // registered normal law: "hertz" | "linear"
  double kn = 2.0e7;                    // N/m^1.5 for hertz (f = kn δ^1.5), N/m for linear
  std::string tangential = "history";   // registered tangential law: "history" | "none"
  double kt = 2.0e6;                    // N/m, incremental tangential spring
  double friction = 0.3;                // Coulomb μ: |f_t| ≤ μ |f_n|
  double normal_damping = 0.0;          // N s/m, normal dashpot (0 = none)
  double tangential_damping = 0.0;      // N s/m, tangential dashpot (0 = none)
  std::string rolling = "none";         // rolling resistance: "none" | "elastic_plastic" (rolling_resistance.hpp)
  double rolling_friction = 0.0;        // μ_r: |M_r| ≤ μ_r R_r f_n
  double rolling_damping = 0.0;         // η_r, rolling dashpot as a fraction of critical (0 = none)
};

}  // namespace talus::dem
