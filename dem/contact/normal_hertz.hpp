// Hertz normal spring of the paper: f_n = k_n δ^{3/2} (paper Eq. 16; k_n in N/m^1.5).
#pragma once

#include <cmath>

namespace talus::dem::contact {

// Elastic normal force, N, for an overlap delta >= 0 (m).
inline double hertz_force(double kn, double delta) { return kn * delta * std::sqrt(delta); }
// Tangent stiffness df/dδ = 1.5 k_n δ^{1/2}, N/m.
inline double hertz_stiffness(double kn, double delta) { return 1.5 * kn * std::sqrt(delta); }

struct HertzNormal {
  double kn;  // N/m^1.5
  double force(double delta) const { return hertz_force(kn, delta); }
  double stiffness(double delta) const { return hertz_stiffness(kn, delta); }
  double energy(double delta) const { return 0.4 * kn * delta * delta * std::sqrt(delta); }  // J, ∫ f dδ
};

}  // namespace talus::dem::contact
