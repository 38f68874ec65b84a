// Incremental tangential spring with Coulomb cap (paper Eq. 17, read as a
// magnitude cap that keeps the direction, see design.md):
//   f_t <- R f_t + k_t Δδ_t,   |f_t| <= μ |f_n|.
// Written branch-free, component by component (selects for the new contact and the
// cap): the pair loop vectorises it across contacts (contact_forces.cpp).
#pragma once

#include <cmath>

#include "dem/contact/dashpot.hpp"

namespace talus::dem::contact {

// R f: the old spring force rotated onto the tangent plane of the current
// normal n (unit), keeping its magnitude; 0 for a spring along n (or none).
inline Vec3 rotate_onto_plane(const Vec3& f, const Vec3& n) {
  const double fn = dot3(f, n);
  const Vec3 t(f[0] - fn * n[0], f[1] - fn * n[1], f[2] - fn * n[2]);
  const double tt = dot3(t, t);
  const bool none = tt == 0.0;
  const double root = std::sqrt(dot3(f, f) / (none ? 1.0 : tt));  // computed either way: a select, no branch
  const double scale = none ? 0.0 : root;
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

  // Tangential force on i (N) and the spring's next value `next` (force on i
  // from j: the trial spring while sticking, the capped force while sliding),
  // from the pair's spring, the unit normal n, the tangential velocity vt of
  // j's contact point relative to i's (m/s) and fn >= 0 the normal force magnitude.
  Vec3 force(const Vec3& spring, Vec3& next, const Vec3& n, const Vec3& vt, double fn, double dt) const {
    return capped_force(rotate_onto_plane(spring, n), next, vt, fn, dt);
  }
  // The same from the spring already rotated onto the tangent plane (`rotated`).
  Vec3 capped_force(const Vec3& rotated, Vec3& next, const Vec3& vt, double fn, double dt) const {
    const Vec3& r = rotated;
    const double k = kt * dt;
    const Vec3 trial(r[0] + k * vt[0], r[1] + k * vt[1], r[2] + k * vt[2]);
    const Vec3 d = tangential_dashpot(gamma_t, vt);
    const Vec3 total(trial[0] + d[0], trial[1] + d[1], trial[2] + d[2]);
    // coulomb_cap(total, μ f_n) with its test shared: a sticking contact keeps the trial spring.
    const double ff = dot3(total, total), limit = friction * fn;
    const bool stick = ff <= limit * limit;
    const double scale = limit / std::sqrt(stick ? 1.0 : ff);  // used only when sliding
    const Vec3 capped(total[0] * scale, total[1] * scale, total[2] * scale);
    // A cap that rounds up to the trial's length keeps the trial.
    const bool keep_trial = stick | !(dot3(capped, capped) < ff);
    for (int a = 0; a < 3; ++a) next[a] = keep_trial ? trial[a] : capped[a];
    Vec3 f;
    for (int a = 0; a < 3; ++a) f[a] = stick ? total[a] : capped[a];
    return f;
  }
  // The same, the spring updated in place when dt > 0 (dt = 0: a measurement).
  Vec3 force(Vec3& spring, const Vec3& n, const Vec3& vt, double fn, double dt) const {
    Vec3 next;
    const Vec3 f = force(spring, next, n, vt, fn, dt);
    if (dt > 0.0) spring = next;
    return f;
  }
  double energy(const Vec3& spring) const { return kt > 0 ? dot3(spring, spring) / (2.0 * kt) : 0.0; }  // J
};

}  // namespace talus::dem::contact
