#include "dem/contact_forces.hpp"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "dem/lattice.hpp"

namespace talus::dem {
namespace {

// What one force evaluation sums over its contacts. Held in locals: the loop
// stores forces and torques through double pointers, which may alias any
// double, so sums kept in members or behind a reference would be reloaded and
// stored again at every pair.
struct Sums {
  Mat3 lf = Mat3::Zero();  // Σ l f_iᵀ, N m
  double stored = 0.0, power = 0.0, dashpot = 0.0, friction = 0.0, rolling = 0.0;  // J, W, J, J, J
  double deepest = 0.0, excess = -1.0;
  std::size_t contacts = 0;
};

// The frame and the coefficients every pair reads, copied out for the same reason.
struct PairFrame {
  Mat3 U;   // U', upper triangular
  Vec3 w;   // w'
  double dt, limit;
};

// Particle i's side of its pairs, loaded once for all of them; force and
// torque are running sums, stored back after i's pairs (j > i never touches them).
struct PairSide {
  Vec3 x, v, spin;  // spin: r_i ω'_i
  Vec3 force, torque;
  double r;
  std::uint32_t i;
};

// The laws of one instantiation and the diagnostics it books.
template <class N, class T, class D, class R, bool Ledger>
struct Laws {
  using Normal = N;
  using Tangential = T;
  using Dashpot = D;
  using Rolling = R;
  const N& normal;
  const T& tangential;
  const D& dashpot;
  const R& rolling;
  // Spins matter only through a tangential force or a rolling torque: without
  // both, ω' × n (normal to n) would change nothing but round-off of v_n.
  static constexpr bool rotation = Tangential::has_history || Rolling::active;
  static constexpr bool ledger = Ledger;
};

// Rolling resistance of the pair (rolling_resistance.hpp) into i's running torque and j's:
// M_r on i, −M_r on j, no force; with the ledger its work on the relative spin.
template <class L>
inline void rolling_pair(const L& laws, PairSide& a, Particles& p, std::uint32_t j, const Vec3& nrm, double delta,
                         double fn, double dt, Vec3& spring, Sums& s) {
  const double ri = a.r, rj = p.radius[j];
  const Vec3 spin_rel = p.omega[a.i] - p.omega[j];  // ω'_i − ω'_j: the frame's spin cancels
  const double Rr = contact::rolling_radius(ri, rj);
  const double kr = contact::rolling_stiffness(laws.rolling.mu_r, laws.normal.stiffness(delta), Rr);
  const double Ir =
      1.0 / (1.0 / (p.inertia[a.i] + p.mass[a.i] * ri * ri) + 1.0 / (p.inertia[j] + p.mass[j] * rj * rj));
  const Vec3 old = spring;
  const Vec3 m =
      laws.rolling.torque(spring, nrm, spin_rel, kr, Rr, fn, contact::rolling_dashpot(laws.rolling.eta_r, Ir, kr), dt);
  if constexpr (L::ledger) s.rolling -= 0.5 * dt * dot3(Vec3(old[0] + m[0], old[1] + m[1], old[2] + m[2]), spin_rel);
  a.torque += m;
  p.torque[j] -= m;
}

// The force of one touching pair (l the branch vector from i to j through its
// image, 0 < |l|² = d2 < (r_i + r_j)²) on both particles, into the sums.
template <class L>
inline void contact_pair(const L& laws, const PairFrame& f, PairSide& a, Particles& p, std::uint32_t j,
                         const Vec3& l, double d2, Vec3& spring, Vec3* rolling_spring, Sums& s) {
  const double ri = a.r, rj = p.radius[j], reach = ri + rj, dt = f.dt;
  const double dist = std::sqrt(d2);
  const Vec3 nrm(l[0] / dist, l[1] / dist, l[2] / dist);  // from i to j
  const double delta = reach - dist;
  s.deepest = std::max(s.deepest, delta);
  s.excess = std::max(s.excess, delta - f.limit * std::min(ri, rj));
  // Velocity of j's contact point relative to i's in the frame: the image
  // carries c_j, the mean flow adds U' l, the spins are relative to the frame
  // (the state ω' = Qᵀω − w'), so a pair turning rigidly with the frame does not slip.
  const Vec3 Ul = upper_times(f.U, l);
  const Vec3& vj = p.v[j];
  Vec3 roll = Vec3::Zero();  // x - 0.0 is x: without rotation the compiler drops the term
  if constexpr (L::rotation) {
    const Vec3& oj = p.omega[j];
    roll = cross3(Vec3(a.spin[0] + rj * oj[0], a.spin[1] + rj * oj[1], a.spin[2] + rj * oj[2]), nrm);
  }
  const Vec3 vrel(vj[0] - a.v[0] + Ul[0] - roll[0], vj[1] - a.v[1] + Ul[1] - roll[1],
                  vj[2] - a.v[2] + Ul[2] - roll[2]);
  const double vn = dot3(vrel, nrm);
  const double fel = laws.normal.force(delta);
  double fn = fel;
  if constexpr (L::Dashpot::active) fn = std::max(0.0, fel + laws.dashpot.force(vn));  // no attraction
  Vec3 fi(-fn * nrm[0], -fn * nrm[1], -fn * nrm[2]);  // force on i from j
  if constexpr (L::Tangential::has_history) {
    const Vec3 vt(vrel[0] - vn * nrm[0], vrel[1] - vn * nrm[1], vrel[2] - vn * nrm[2]);
    const Vec3 spring_old = spring;
    const Vec3 ft = laws.tangential.force(spring, nrm, vt, fn, dt);
    fi = Vec3(ft[0] - fn * nrm[0], ft[1] - fn * nrm[1], ft[2] - fn * nrm[2]);
    const Vec3 tq = cross3(nrm, ft);
    Vec3& torque_j = p.torque[j];
    for (int k = 0; k < 3; ++k) {
      a.torque[k] += ri * tq[k];
      torque_j[k] += rj * tq[k];
    }
    if constexpr (L::ledger) {
      const double spring_before = laws.tangential.energy(spring_old);
      const double spring_after = laws.tangential.energy(spring);
      s.stored += laws.normal.energy(delta) + spring_after;
      // Work of the tangential force on the slip over the step (trapezoid, as the
      // Verlet kicks: exactly the spring's gain while sticking); what the spring
      // did not store went to the dashpot (γ_t |v_t|² dt, at most the work) and to friction.
      const double work_t =
          0.5 * dt * dot3(Vec3(spring_old[0] + ft[0], spring_old[1] + ft[1], spring_old[2] + ft[2]), vt);
      const double into_dashpot_t = std::min(dt * laws.tangential.gamma_t * dot3(vt, vt), std::max(0.0, work_t));
      s.dashpot += into_dashpot_t;
      s.friction += work_t - (spring_after - spring_before) - into_dashpot_t;
      s.power += reach * dot3(f.w, tq);
    }
  } else if constexpr (L::ledger) {
    s.stored += laws.normal.energy(delta);
  }
  if constexpr (L::ledger) {
    if constexpr (L::Dashpot::active) s.dashpot += dt * (fn - fel) * -vn;
    s.power += dot3(fi, Ul);
  }
  if constexpr (L::Rolling::active) rolling_pair(laws, a, p, j, nrm, delta, fn, dt, *rolling_spring, s);
  Vec3& force_j = p.force[j];
  for (int k = 0; k < 3; ++k) {
    a.force[k] += fi[k];
    force_j[k] -= fi[k];
  }
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) s.lf(r, c) += l[r] * fi[c];
  ++s.contacts;
}

template <class L>
[[gnu::flatten]] ContactResult pair_loop(const L& laws, const ContactInputs& in, Particles& p, PairList& pairs,
                                         const std::vector<Image>& wraps) {
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    p.force[i].setZero();
    p.torque[i].setZero();
  }
  const PairFrame f{in.U, in.w, in.dt, in.overlap_limit};
  const Mat3 Lr = in.Lr;
  Sums s;
  for (std::uint32_t i = 0; i < n; ++i) {
    PairSide a{p.x[i], p.v[i], p.radius[i] * p.omega[i], p.force[i], p.torque[i], p.radius[i], i};
    const Image wrap_i = wraps[i];
    for (std::uint32_t q = pairs.first[i]; q < pairs.first[i + 1]; ++q) {
      const std::uint32_t j = pairs.j[q];
      const Image e = to_image(pairs.image[q]) + wrap_i - wraps[j];  // image of j as the particles stand now
      const Vec3 l = p.x[j] + image_shift(Lr, e) - a.x;              // branch vector through the image
      const double reach = a.r + p.radius[j];
      const double d2 = l.squaredNorm();
      if (d2 >= reach * reach || d2 == 0.0) {  // (a NaN goes on, into lf, for the guards)
        if constexpr (L::Rolling::active) pairs.rolling[q].setZero();  // its work is booked as it was done
        if constexpr (L::Tangential::has_history) {
          // Released as the contact opens; an unloaded spring (most open pairs) has nothing to release.
          Vec3& spring = pairs.spring[q];
          if (spring[0] == 0.0 && spring[1] == 0.0 && spring[2] == 0.0) continue;
          if constexpr (L::ledger)
            if (f.dt > 0.0) s.friction += laws.tangential.energy(spring);
          spring.setZero();
        }
        continue;
      }
      Vec3* rolling_spring = nullptr;
      if constexpr (L::Rolling::active) rolling_spring = &pairs.rolling[q];
      contact_pair(laws, f, a, p, j, l, d2, pairs.spring[q], rolling_spring, s);
    }
    p.force[i] = a.force;
    if constexpr (L::rotation) p.torque[i] = a.torque;
  }
  ContactResult r;
  r.lf = s.lf;
  r.contacts = s.contacts;
  r.deepest = s.deepest;
  r.overlap_excess = s.excess;
  if constexpr (L::ledger)
    r.stored = s.stored, r.power = s.power, r.dashpot = s.dashpot, r.friction = s.friction, r.rolling = s.rolling;
  return r;
}

}  // namespace

ContactResult contact_forces(const contact::ContactModel& model, const ContactInputs& in, Particles& p,
                             PairList& pairs, const std::vector<Image>& wraps) {
  return std::visit(
      [&](const auto& normal, const auto& tangential, const auto& dashpot, const auto& rolling) {
        using N = std::decay_t<decltype(normal)>;
        using T = std::decay_t<decltype(tangential)>;
        using D = std::decay_t<decltype(dashpot)>;
        using R = std::decay_t<decltype(rolling)>;
        if (in.ledger) return pair_loop(Laws<N, T, D, R, true>{normal, tangential, dashpot, rolling}, in, p, pairs, wraps);
        return pair_loop(Laws<N, T, D, R, false>{normal, tangential, dashpot, rolling}, in, p, pairs, wraps);
      },
      model.normal, model.tangential, model.dashpot, model.rolling);
}

DeepestOverlap deepest_overlap(const Particles& p, const PairList& pairs, const std::vector<Image>& wraps,
                               const Mat3& Lr) {
  DeepestOverlap d;
  for (std::uint32_t i = 0; i + 1 < pairs.first.size(); ++i)
    for (std::uint32_t q = pairs.first[i]; q < pairs.first[i + 1]; ++q) {
      const std::uint32_t j = pairs.j[q];
      const Vec3 l = p.x[j] + image_shift(Lr, to_image(pairs.image[q]) + wraps[i] - wraps[j]) - p.x[i];
      const double delta = p.radius[i] + p.radius[j] - l.norm();
      const double ratio = delta / std::min(p.radius[i], p.radius[j]);
      if (delta > 0 && ratio > d.ratio) d = {ratio, i, j};
    }
  return d;
}

}  // namespace talus::dem
