// Linear normal spring: f_n = k_n δ (k_n in N/m), the usual alternative to Hertz.
#pragma once

namespace talus::dem::contact {

// Elastic normal force, N, for an overlap delta >= 0 (m).
inline double linear_force(double kn, double delta) { return kn * delta; }

struct LinearNormal {
  double kn;  // N/m
  double force(double delta) const { return linear_force(kn, delta); }
  double stiffness(double /*delta*/) const { return kn; }
  double energy(double delta) const { return 0.5 * kn * delta * delta; }  // J, ∫ f dδ
};

}  // namespace talus::dem::contact
