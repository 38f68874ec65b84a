#include "dem/integrator.hpp"

#include <algorithm>
#include <cmath>

namespace talus::dem {

bool Drift::intact() const { return !lost && std::isfinite(check); }

Mat3 VelocityMoments::matrix() const {
  Mat3 m;
  m << s00, s01, s02, s01, s11, s12, s02, s12, s22;
  return m;
}

namespace {

// One particle's share of the moments (Eigen's (m c_a) c_b order for the sums).
template <bool Reynolds>
inline void add_moments(VelocityMoments& s, double m, double c0, double c1, double c2) {
  if constexpr (Reynolds) {
    const double m0 = m * c0, m1 = m * c1, m2 = m * c2;
    s.s00 += m0 * c0, s.s01 += m0 * c1, s.s02 += m0 * c2, s.s11 += m1 * c1, s.s12 += m1 * c2, s.s22 += m2 * c2;
  }
  s.kinetic += 0.5 * m * (c0 * c0 + c1 * c1 + c2 * c2);
}

template <bool Reynolds>
VelocityMoments moments_pass(const Particles& p) {
  VelocityMoments s;
  for (std::size_t i = 0; i < p.size(); ++i) add_moments<Reynolds>(s, p.mass[i], p.v[i][0], p.v[i][1], p.v[i][2]);
  return s;
}

}  // namespace

VelocityMoments velocity_moments(const Particles& p, bool with_reynolds) {
  return with_reynolds ? moments_pass<true>(p) : moments_pass<false>(p);
}

namespace {

// What a particle loop does, fixed per call: a turning frame (W' != 0: Rᵀ, w'
// and a full C), drag from rest, rotation, the ledger's sums, a deferred half
// kick first and its moments' six sums (the Reynolds stress).
template <bool Turning, bool FromRest, bool Rotation, bool Ledger, bool Kick2, bool Reynolds>
struct Pass {
  static constexpr bool turning = Turning, from_rest = FromRest, rotation = Rotation, ledger = Ledger;
  static constexpr bool kick2 = Kick2, reynolds = Reynolds;
};

// f(Pass<...>{}) for the pass the flags name: one std::visit-like choice per call.
// ForDrift: kick_drift_wrap's passes (`reynolds` only with a deferred kick), else half_kick's (never `kick2`).
template <bool ForDrift, class F>
auto dispatch(bool turning, bool from_rest, bool rotation, bool ledger, bool kick2, bool reynolds, F&& f) {
  auto with_kick2 = [&]<bool T, bool D, bool R, bool E>() {
    if constexpr (ForDrift) {
      if (!kick2) return f(Pass<T, D, R, E, false, false>{});
      return reynolds ? f(Pass<T, D, R, E, true, true>{}) : f(Pass<T, D, R, E, true, false>{});
    } else {
      return reynolds ? f(Pass<T, D, R, E, false, true>{}) : f(Pass<T, D, R, E, false, false>{});
    }
  };
  auto with_ledger = [&]<bool T, bool D, bool R>() {
    return ledger ? with_kick2.template operator()<T, D, R, true>() : with_kick2.template operator()<T, D, R, false>();
  };
  auto with_rotation = [&]<bool T, bool D>() {
    return rotation ? with_ledger.template operator()<T, D, true>() : with_ledger.template operator()<T, D, false>();
  };
  auto with_drag = [&]<bool T>() {
    return from_rest ? with_rotation.template operator()<T, true>() : with_rotation.template operator()<T, false>();
  };
  return turning ? with_drag.template operator()<true>() : with_drag.template operator()<false>();
}

// The frame's maps without a turn: Rᵀ = I, w'_0 = w'_1 = 0 and C upper
// triangular (e^{−U' dt}), so they reduce to identities and an upper-triangular
// product (the same sums less exact zeros: every seed case, every upper G).
bool turning(const FrameStep& f) {
  const Mat3& C = f.C;
  return !(f.Rt == Mat3::Identity() && f.w0.isZero(0.0) && f.w1.isZero(0.0) && C(1, 0) == 0.0 && C(2, 0) == 0.0 &&
           C(2, 1) == 0.0);
}

// r = M a in Eigen's order of operations for a 3x3 times a Vec3 (rows 0 and 1
// left to right, its 2-wide packet; row 2 as a0 + (a1 + a2), its scalar redux):
// bitwise Eigen's M * a, checked on 2e6 random cases.
inline void eigen_times(const Mat3& M, double a0, double a1, double a2, double& r0, double& r1, double& r2) {
  r0 = M(0, 0) * a0 + M(0, 1) * a1 + M(0, 2) * a2;
  r1 = M(1, 0) * a0 + M(1, 1) * a1 + M(1, 2) * a2;
  r2 = M(2, 0) * a0 + (M(2, 1) * a1 + M(2, 2) * a2);
}

// Component by component (GCC keeps them in registers, where Eigen's 2+1 packet
// splitting of a Vec3 shuffles them), in Eigen's order of operations.
struct Vec3s {
  double a0, a1, a2;
};

// Global damping force (N): c_d c', or c_d (c' + U' x') from rest (U' of the step's start frame).
template <bool FromRest>
inline Vec3s drag(double cd, const Mat3& U, const Vec3s& c, const Vec3s& x) {
  if constexpr (FromRest) {
    double u0, u1, u2;
    eigen_times(U, x.a0, x.a1, x.a2, u0, u1, u2);
    return {cd * (c.a0 + u0), cd * (c.a1 + u1), cd * (c.a2 + u2)};
  } else {
    return {cd * c.a0, cd * c.a1, cd * c.a2};
  }
}

// One half kick of c' by s = h/m: c' += s (f − drag); the drag's work (with the ledger) into `damping`.
template <class P>
inline void kick(const Vec3& fi, double s, double h, double cd, const Mat3& U_flow, const Vec3s& x, Vec3s& c,
                 double& damping) {
  const Vec3s d = drag<P::from_rest>(cd, U_flow, c, x), b = c;
  c = {b.a0 + s * (fi[0] - d.a0), b.a1 + s * (fi[1] - d.a1), b.a2 + s * (fi[2] - d.a2)};
  if constexpr (P::ledger)  // the kick's exact share of Δ ½ m |c|²
    damping += h * (d.a0 * (0.5 * (b.a0 + c.a0)) + d.a1 * (0.5 * (b.a1 + c.a1)) + d.a2 * (0.5 * (b.a2 + c.a2)));
}

// ω' += r T (r = h/I).
inline void spin_kick(const Vec3& t, double r, Vec3s& o) { o = {o.a0 + r * t[0], o.a1 + r * t[1], o.a2 + r * t[2]}; }

// I |ω' + w'|²: the ledger's share of a particle in the spins' energy (×2; spin_energy's order).
inline double spin_moment(double inertia, const Vec3s& o, const Vec3& w) {
  const double s0 = o.a0 + w[0], s1 = o.a1 + w[1], s2 = o.a2 + w[2];
  return inertia * (s0 * s0 + s1 * s1 + s2 * s2);
}

// The one kick-drift-wrap pass: the deferred half kick (P::kick2, its moments into
// `kicked`), the first half kick, the drift of `f` (x' += dt (U x' + Rᵀ c'), c' ← C c',
// ω' ← Rᵀ (ω' + w'_0) − w'_1; without a turn Rᵀ = I, w' = 0, C upper), the wrap, the
// Verlet displacement, the high-rate check and the ledger's works, in one walk over
// the particles: each is loaded and stored once.
template <class P>
Drift kick_drift_wrap_pass(P, Particles& p, std::vector<Image>& wraps, const std::vector<Vec3>& x_build,
                           const FrameStep& f, const Mat3& U_flow_in, double dt, double cd, VelocityMoments& kicked) {
  const Mat3 Rt = f.Rt, C = f.C, U_flow = U_flow_in;  // locals: the particle stores may alias f
  const Vec3 w0 = f.w0, w1 = f.w1;
  const double h = 0.5 * dt;
  Drift d;
  VelocityMoments moments;  // a local: the particle stores may alias `kicked`
  double largest2 = 0.0, fastest2 = 0.0, damping = 0.0, imposed = 0.0, check = 0.0;
  const double u00 = f.U(0, 0), u01 = f.U(0, 1), u02 = f.U(0, 2), u11 = f.U(1, 1), u12 = f.U(1, 2), u22 = f.U(2, 2);
  const double c00 = f.C(0, 0), c01 = f.C(0, 1), c02 = f.C(0, 2), c11 = f.C(1, 1), c12 = f.C(1, 2), c22 = f.C(2, 2);
  const double l00 = f.Lr(0, 0), l01 = f.Lr(0, 1), l02 = f.Lr(0, 2), l11 = f.Lr(1, 1), l12 = f.Lr(1, 2),
               l22 = f.Lr(2, 2);
  const double half[3] = {0.5 * l00, 0.5 * l11, 0.5 * l22};
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& xi = p.x[i];
    const Vec3& vi = p.v[i];
    const Vec3& fi = p.force[i];
    Vec3s x{xi[0], xi[1], xi[2]}, c{vi[0], vi[1], vi[2]};
    const double s = h / p.mass[i];
    if constexpr (P::kick2) {
      kick<P>(fi, s, h, cd, U_flow, x, c, damping);
      add_moments<P::reynolds>(moments, p.mass[i], c.a0, c.a1, c.a2);
    }
    kick<P>(fi, s, h, cd, U_flow, x, c, damping);
    const double u2 = c.a0 * c.a0 + c.a1 * c.a1 + c.a2 * c.a2;  // this drift moves i by dt c relative to the flow
    if (u2 > fastest2) fastest2 = u2, d.fastest = i;
    Vec3s r = c;  // Rᵀ c' (c' without a turn)
    if constexpr (P::turning) eigen_times(Rt, c.a0, c.a1, c.a2, r.a0, r.a1, r.a2);
    const double f0 = u00 * x.a0 + u01 * x.a1 + u02 * x.a2 + r.a0, f1 = u11 * x.a1 + u12 * x.a2 + r.a1,
                 f2 = u22 * x.a2 + r.a2;
    double x0 = x.a0 + dt * f0, x1 = x.a1 + dt * f1, x2 = x.a2 + dt * f2;
    double n0, n1, n2;
    if constexpr (P::turning) eigen_times(C, c.a0, c.a1, c.a2, n0, n1, n2);
    else n0 = c00 * c.a0 + c01 * c.a1 + c02 * c.a2, n1 = c11 * c.a1 + c12 * c.a2, n2 = c22 * c.a2;
    if constexpr (P::ledger) imposed += 0.5 * p.mass[i] * ((n0 * n0 + n1 * n1 + n2 * n2) - u2);
    // Wrap z, y, x (Lr upper triangular: column a moves components 0..a).
    Image w = wraps[i];
    int w0i = w[0], w1i = w[1], w2i = w[2];
    for (int guard = 0; x2 >= half[2]; ++guard) {
      if (guard == 4) { d.lost = true; break; }
      x0 -= l02, x1 -= l12, x2 -= l22, --w2i;
    }
    for (int guard = 0; x2 < -half[2]; ++guard) {
      if (guard == 4) { d.lost = true; break; }
      x0 += l02, x1 += l12, x2 += l22, ++w2i;
    }
    for (int guard = 0; x1 >= half[1]; ++guard) {
      if (guard == 4) { d.lost = true; break; }
      x0 -= l01, x1 -= l11, --w1i;
    }
    for (int guard = 0; x1 < -half[1]; ++guard) {
      if (guard == 4) { d.lost = true; break; }
      x0 += l01, x1 += l11, ++w1i;
    }
    for (int guard = 0; x0 >= half[0]; ++guard) {
      if (guard == 4) { d.lost = true; break; }
      x0 -= l00, --w0i;
    }
    for (int guard = 0; x0 < -half[0]; ++guard) {
      if (guard == 4) { d.lost = true; break; }
      x0 += l00, ++w0i;
    }
    w = Image(w0i, w1i, w2i);
    const Vec3& xb = x_build[i];
    const double m0 = x0 - (l00 * w[0] + l01 * w[1] + l02 * w[2]) - xb[0],
                 m1 = x1 - (l11 * w[1] + l12 * w[2]) - xb[1], m2 = x2 - l22 * w[2] - xb[2];
    largest2 = std::max(largest2, m0 * m0 + m1 * m1 + m2 * m2);
    check += (x0 + x1 + x2) + (n0 + n1 + n2);
    p.x[i] = Vec3(x0, x1, x2), p.v[i] = Vec3(n0, n1, n2), wraps[i] = w;
    if constexpr (P::rotation || P::turning) {  // last: its stores may alias anything read above
      Vec3& oi = p.omega[i];
      Vec3s o{oi[0], oi[1], oi[2]};
      if constexpr (P::rotation) {
        const Vec3& t = p.torque[i];
        const double ri = h / p.inertia[i];
        if constexpr (P::kick2) spin_kick(t, ri, o);
        if constexpr (P::kick2 && P::ledger) moments.spin += spin_moment(p.inertia[i], o, w0);
        spin_kick(t, ri, o);
      } else if constexpr (P::kick2 && P::ledger) {
        moments.spin += spin_moment(p.inertia[i], o, w0);
      }
      if constexpr (P::turning) {  // relative to the frame: the lab spin is kept through the drift
        double q0, q1, q2;
        eigen_times(Rt, o.a0 + w0[0], o.a1 + w0[1], o.a2 + w0[2], q0, q1, q2);
        o = {q0 - w1[0], q1 - w1[1], q2 - w1[2]};
      }
      oi = Vec3(o.a0, o.a1, o.a2);
    } else if constexpr (P::kick2 && P::ledger) {  // spins fixed: their energy still counts
      const Vec3& oi = p.omega[i];
      moments.spin += spin_moment(p.inertia[i], Vec3s{oi[0], oi[1], oi[2]}, w0);
    }
  }
  kicked = moments;
  d.check = check;
  d.damping = damping;
  d.imposed = imposed;
  d.largest_move = std::sqrt(largest2);
  d.speed = std::sqrt(fastest2);
  d.flow_step = d.speed * dt;
  return d;
}

// The second half kick by h with the new forces, and the kicked velocities' moments
// in the same pass (U' of the new frame for the drag from rest, w' for the ledger's spins).
template <class P>
HalfKick half_kick_pass(P, Particles& p, const Mat3& U_in, const Vec3& w_in, double h, double cd) {
  HalfKick k;
  double damping = 0.0;
  VelocityMoments moments;
  const Mat3 U = U_in;  // locals, as in kick_drift_wrap_pass
  const Vec3 w = w_in;
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& xi = p.x[i];
    Vec3& vi = p.v[i];
    Vec3s c{vi[0], vi[1], vi[2]};
    kick<P>(p.force[i], h / p.mass[i], h, cd, U, Vec3s{xi[0], xi[1], xi[2]}, c, damping);
    add_moments<P::reynolds>(moments, p.mass[i], c.a0, c.a1, c.a2);
    vi = Vec3(c.a0, c.a1, c.a2);
    if constexpr (P::rotation || P::ledger) {
      Vec3& oi = p.omega[i];
      Vec3s o{oi[0], oi[1], oi[2]};
      if constexpr (P::rotation) spin_kick(p.torque[i], h / p.inertia[i], o), oi = Vec3(o.a0, o.a1, o.a2);
      if constexpr (P::ledger) moments.spin += spin_moment(p.inertia[i], o, w);
    }
  }
  k.damping = damping;
  k.moments = moments;
  return k;
}

}  // namespace

Drift kick_drift_wrap(Particles& p, std::vector<Image>& wraps, const std::vector<Vec3>& x_build, const FrameStep& f,
                      const Mat3& U_flow, double dt, const KickOptions& o, DeferredKick& k) {
  const bool kick2 = k.due;
  k.due = false;
  k.moments = VelocityMoments();
  VelocityMoments& m = k.moments;
  return dispatch<true>(turning(f), o.from_rest, o.rotation, o.ledger, kick2, kick2 && k.with_reynolds, [&](auto pass) {
    return kick_drift_wrap_pass(pass, p, wraps, x_build, f, U_flow, dt, o.damping, m);
  });
}

HalfKick half_kick(Particles& p, const Mat3& U, const Vec3& w, double h, const KickOptions& o, bool with_reynolds) {
  // The turn does not enter the kick (turning = false), nor a deferred kick.
  return dispatch<false>(false, o.from_rest, o.rotation, o.ledger, false, with_reynolds,
                  [&](auto pass) { return half_kick_pass(pass, p, U, w, h, o.damping); });
}

double remove_drift(Particles& p) {
  Vec3 momentum = Vec3::Zero();
  double mass = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    momentum += p.mass[i] * p.v[i];
    mass += p.mass[i];
  }
  const Vec3 drift = momentum / mass;
  for (auto& v : p.v) v -= drift;
  return 0.5 * mass * drift.squaredNorm();  // Σ ½m|c|² drops by exactly ½ M |drift|²
}

}  // namespace talus::dem
