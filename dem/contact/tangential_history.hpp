// Incremental tangential spring with Coulomb cap (paper Eq. 17, read as a
// magnitude cap that keeps the direction, see design.md):
//   f_t <- R f_t + k_t Δδ_t,   |f_t| <= μ |f_n|.
#pragma once

#include <cmath>

#include "dem/contact/dashpot.hpp"

namespace talus::dem::contact {

// R f: the old spring force rotated onto the tangent plane of the current
// normal n (unit), keeping its magnitude. Component by component (dot3): in
// the force loop it stays in registers.
inline Vec3 rotate_onto_plane(const Vec3& f, const Vec3& n) {
  const double fn = dot3(f, n);
  const Vec3 t(f[0] - fn * n[0], f[1] - fn * n[1], f[2] - fn * n[2]);
  const double tt = dot3(t, t);
  if (tt == 0.0) return Vec3::Zero();
  const double scale = std::sqrt(dot3(f, f) / tt);
  return Vec3(t[0] * scale, t[1] * scale, t[2] * scale);
}

// f scaled down to magnitude `limit` if it is longer (direction kept).
inline Vec3 coulomb_cap(const Vec3& f, double limit) {
  const double ff = f.squaredNorm();
  if (ff <= limit * limit) return f;
  return f * (limit / std::sqrt(ff));
}

struct HistoryTangential {
  static constexpr bool has_history = true;
  double kt;        // N/m
  double friction;  // μ
  double gamma_t;   // N s/m, tangential dashpot (0 = off)

  // Tangential force on i (N). `spring` is the pair's history (force on i from
  // j), updated in place when `dt` > 0; vt the tangential velocity of j's
  // contact point relative to i's (m/s); fn >= 0 the normal force magnitude.
  // While sliding the spring holds the capped force.
  Vec3 force(Vec3& spring, const Vec3& n, const Vec3& vt, double fn, double dt) const {
    const Vec3 r = rotate_onto_plane(spring, n);
    const double k = kt * dt;
    const Vec3 trial(r[0] + k * vt[0], r[1] + k * vt[1], r[2] + k * vt[2]);
    const Vec3 d = tangential_dashpot(gamma_t, vt);
    const Vec3 total(trial[0] + d[0], trial[1] + d[1], trial[2] + d[2]);
    // coulomb_cap(total, μ f_n) with its test shared: a sticking contact keeps the trial spring.
    const double ff = dot3(total, total), limit = friction * fn;
    if (ff <= limit * limit) {
      if (dt > 0.0) spring = trial;
      return total;
    }
    const double scale = limit / std::sqrt(ff);
    const Vec3 capped(total[0] * scale, total[1] * scale, total[2] * scale);
    if (dt > 0.0) spring = dot3(capped, capped) < ff ? capped : trial;
    return capped;
  }
  double energy(const Vec3& spring) const { return kt > 0 ? spring.squaredNorm() / (2.0 * kt) : 0.0; }  // J
};

}  // namespace talus::dem::contact
