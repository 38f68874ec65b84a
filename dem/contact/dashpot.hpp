// Viscous dashpots of a contact (optional: coefficient 0 = off), N s/m.
#pragma once

#include "dem/particles.hpp"

namespace talus::dem::contact {

// Repulsive normal damping force, N: positive while the spheres approach
// (normal relative velocity vn = n·(v_j - v_i) < 0).
inline double normal_dashpot(double gamma_n, double vn) { return -gamma_n * vn; }

// Tangential damping force on i, N, from the tangential relative velocity of j's contact point.
// Component by component, so that in the force loop it stays in registers.
inline Vec3 tangential_dashpot(double gamma_t, const Vec3& vt) {
  return Vec3(gamma_t * vt[0], gamma_t * vt[1], gamma_t * vt[2]);
}

}  // namespace talus::dem::contact
