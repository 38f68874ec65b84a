// Rolling resistance of a contact: the elastic-plastic spring-dashpot of Ai et al.
// (2011, model "C"; the idea from Iwashita & Oda 1998), as design.md specifies:
//   R_r = r_i r_j / (r_i + r_j),   Δθ_r = (ω'_i − ω'_j) Δt on the tangent plane,
//   M_r ← R M_r − k_r Δθ_r,   |M_r| ≤ μ_r R_r f_n (direction kept, as Eq. 17),
//   k_r = 2.25 k_n μ_r² R_r² (k_n the normal tangent stiffness df_n/dδ).
// Stateless: the spring M_r is the pair's history (rotated onto the current tangent
// plane like the tangential spring). The torque M_r acts on i and −M_r on j: it
// resists their relative rolling and exerts no force, so it does no work on translation.
#pragma once

#include <cmath>

#include "dem/contact/tangential_history.hpp"

namespace talus::dem::contact {

// Rolling radius R_r of a pair, m.
inline double rolling_radius(double ri, double rj) { return ri * rj / (ri + rj); }

// Rolling stiffness k_r, N m/rad, from the normal tangent stiffness (N/m: k_n linear, 1.5 k_n √δ Hertz).
inline double rolling_stiffness(double mu_r, double normal_stiffness, double Rr) {
  return 2.25 * normal_stiffness * mu_r * mu_r * Rr * Rr;
}

// Ai et al.'s rolling dashpot C_r = η_r · 2 √(I_r k_r), N m s/rad, with I_r the pair's
// rolling inertia 1/I_r = 1/(I_i + m_i r_i²) + 1/(I_j + m_j r_j²) and η_r the damping ratio.
inline double rolling_dashpot(double eta_r, double I_r, double kr) { return eta_r * 2.0 * std::sqrt(I_r * kr); }

// No rolling resistance (the default): the pair loop computes nothing for it.
struct NoRolling {
  static constexpr bool has_history = false;
  static constexpr bool active = false;  // the pair loop's name for "computes a torque"
};

struct RollingSpring {
  static constexpr bool has_history = true;
  static constexpr bool active = true;
  double mu_r;       // rolling friction coefficient μ_r: |M_r| ≤ μ_r R_r f_n
  double eta_r = 0;  // rolling dashpot ratio η_r (rolling_dashpot(); 0 = none), used by the pair loop

  // Rolling torque on i (N m); −(it) acts on j. `spring` the pair's M_r, updated in place
  // when dt > 0; n the unit normal; spin_rel = ω'_i − ω'_j (rad/s; frame spins cancel);
  // kr, Rr, fn ≥ 0 as above; cr the dashpot (N m s/rad, 0 = none), which acts only while
  // the spring is below its cap (Ai et al.'s model C with f = 0: a fully mobilised
  // contact rolls at the constant torque μ_r R_r f_n). The twist about n is not resisted.
  Vec3 torque(Vec3& spring, const Vec3& n, const Vec3& spin_rel, double kr, double Rr, double fn, double cr,
              double dt) const {
    const Vec3 roll = spin_rel - spin_rel.dot(n) * n;  // rolling part of the relative spin
    const Vec3 trial = rotate_onto_plane(spring, n) - (kr * dt) * roll;
    const double limit = mu_r * Rr * fn, mm = trial.squaredNorm();
    if (mm > limit * limit) {  // plastic: the spring slips back onto its cap, direction kept
      const Vec3 capped = trial * (limit / std::sqrt(mm));
      if (dt > 0.0) spring = capped;
      return capped;
    }
    if (dt > 0.0) spring = trial;
    return trial - cr * roll;
  }
  // Elastic energy of the rolling spring, J.
  static double energy(const Vec3& spring, double kr) { return kr > 0 ? spring.squaredNorm() / (2.0 * kr) : 0.0; }
};

}  // namespace talus::dem::contact
