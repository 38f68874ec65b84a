#include "dem/integrator.hpp"

#include "dem/isa_dispatch.hpp"
#include "dem/raw_arrays.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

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
template <class M3>
inline void eigen_times(const M3& M, double a0, double a1, double a2, double& r0, double& r1, double& r2) {
  r0 = M(0, 0) * a0 + M(0, 1) * a1 + M(0, 2) * a2;
  r1 = M(1, 0) * a0 + M(1, 1) * a1 + M(1, 2) * a2;
  r2 = M(2, 0) * a0 + (M(2, 1) * a1 + M(2, 2) * a2);
}

// A 3x3 as nine scalars (column-major, Mat3's order): a loop GCC vectorises reads its
// entries as loop-invariant scalars, where an Eigen matrix's are loads from memory.
struct Mat3s {
  double m[9];
  explicit Mat3s(const Mat3& a) {
    for (int k = 0; k < 9; ++k) m[k] = a.data()[k];
  }
  double operator()(int r, int c) const { return m[r + 3 * c]; }
};

// Component by component (GCC keeps them in registers, where Eigen's 2+1 packet
// splitting of a Vec3 shuffles them), in Eigen's order of operations.
struct Vec3s {
  double a0, a1, a2;
};

// Global damping force (N): c_d c', or c_d (c' + U' x') from rest (U' of the step's start frame).
template <bool FromRest, class M3>
inline Vec3s drag(double cd, const M3& U, const Vec3s& c, const Vec3s& x) {
  if constexpr (FromRest) {
    double u0, u1, u2;
    eigen_times(U, x.a0, x.a1, x.a2, u0, u1, u2);
    return {cd * (c.a0 + u0), cd * (c.a1 + u1), cd * (c.a2 + u2)};
  } else {
    return {cd * c.a0, cd * c.a1, cd * c.a2};
  }
}

// Per-particle terms of the kick-drift loop that the wrap loop sums in particle order, so
// that every sum keeps the order of one running loop (bitwise the fused form's).
struct PassScratch {
  std::vector<double> kicked;  // 3 a particle: c' after the deferred kick (its moments)
  std::vector<double> speed2;  // |c'|² after the first half kick
  std::vector<double> drag2, drag1, imposed, spin;  // the ledger's terms (P::ledger only)
};

PassScratch& pass_scratch() {  // of the calling thread; grows to the largest RVE, then no allocation
  thread_local PassScratch s;
  return s;
}

// One half kick of c' by s = h/m: c' += s (f − drag); returns the drag's work (P::ledger, else 0).
template <class P, class M3>
inline double kick(const double* fi, double s, double h, double cd, const M3& U_flow, const Vec3s& x, Vec3s& c) {
  const Vec3s d = drag<P::from_rest>(cd, U_flow, c, x), b = c;
  c = {b.a0 + s * (fi[0] - d.a0), b.a1 + s * (fi[1] - d.a1), b.a2 + s * (fi[2] - d.a2)};
  if constexpr (P::ledger)  // the kick's exact share of Δ ½ m |c|²
    return h * (d.a0 * (0.5 * (b.a0 + c.a0)) + d.a1 * (0.5 * (b.a1 + c.a1)) + d.a2 * (0.5 * (b.a2 + c.a2)));
  return 0.0;
}

// ω' += r T (r = h/I).
inline void spin_kick(const double* t, double r, Vec3s& o) { o = {o.a0 + r * t[0], o.a1 + r * t[1], o.a2 + r * t[2]}; }

// I |ω' + w'|²: the ledger's share of a particle in the spins' energy (×2; spin_energy's order).
inline double spin_moment(double inertia, const Vec3s& o, const Vec3& w) {
  const double s0 = o.a0 + w[0], s1 = o.a1 + w[1], s2 = o.a2 + w[2];
  return inertia * (s0 * s0 + s1 * s1 + s2 * s2);
}

// What the kick-drift loop reads besides the particles: loop invariants, as scalars.
struct DriftMaps {
  Mat3s Rt, C, U_flow;      // Rᵀ, C of the frame step; U' of its start (drag from rest)
  double w00, w01, w02, w10, w11, w12;  // w'_0, w'_1
  double u00, u01, u02, u11, u12, u22;  // the lattice rate U of the step
  double c00, c01, c02, c11, c12, c22;  // C's upper triangle (without a turn C is upper)
  Vec3 w0;                  // w'_0 (the ledger's spins)
  double dt, h, cd;         // s, dt/2, N s/m
};

// The kick-drift kernel over n particles. Its arrays are parameters: GCC honours
// __restrict only there, and without it would not vectorise for the many aliasing checks.
template <class P>
void kick_drift_kernel(std::size_t n, const DriftMaps& m, double* __restrict x, double* __restrict v,
                       double* __restrict omega, const double* __restrict force, const double* __restrict torque,
                       const double* __restrict mass, const double* __restrict inertia, double* __restrict kicked,
                       double* __restrict speed2, double* __restrict drag2, double* __restrict drag1,
                       double* __restrict imposed, double* __restrict spin) {
  const Mat3s Rt = m.Rt, C = m.C, U_flow = m.U_flow;
  const double w00 = m.w00, w01 = m.w01, w02 = m.w02, w10 = m.w10, w11 = m.w11, w12 = m.w12;
  const double u00 = m.u00, u01 = m.u01, u02 = m.u02, u11 = m.u11, u12 = m.u12, u22 = m.u22;
  const double c00 = m.c00, c01 = m.c01, c02 = m.c02, c11 = m.c11, c12 = m.c12, c22 = m.c22;
  const double dt = m.dt, h = m.h, cd = m.cd;
  for (std::size_t i = 0; i < n; ++i) {
    const double* fi = force + 3 * i;
    Vec3s xs{x[3 * i], x[3 * i + 1], x[3 * i + 2]}, c{v[3 * i], v[3 * i + 1], v[3 * i + 2]};
    const double si = h / mass[i];
    if constexpr (P::kick2) {
      const double d2 = kick<P>(fi, si, h, cd, U_flow, xs, c);
      if constexpr (P::ledger) drag2[i] = d2;
      kicked[3 * i] = c.a0, kicked[3 * i + 1] = c.a1, kicked[3 * i + 2] = c.a2;
    }
    const double d1 = kick<P>(fi, si, h, cd, U_flow, xs, c);
    if constexpr (P::ledger) drag1[i] = d1;
    const double u2 = c.a0 * c.a0 + c.a1 * c.a1 + c.a2 * c.a2;  // this drift moves i by dt c relative to the flow
    speed2[i] = u2;
    Vec3s r = c;  // Rᵀ c' (c' without a turn)
    if constexpr (P::turning) eigen_times(Rt, c.a0, c.a1, c.a2, r.a0, r.a1, r.a2);
    const double f0 = u00 * xs.a0 + u01 * xs.a1 + u02 * xs.a2 + r.a0, f1 = u11 * xs.a1 + u12 * xs.a2 + r.a1,
                 f2 = u22 * xs.a2 + r.a2;
    double x0 = xs.a0 + dt * f0, x1 = xs.a1 + dt * f1, x2 = xs.a2 + dt * f2;
    x[3 * i] = x0, x[3 * i + 1] = x1, x[3 * i + 2] = x2;  // unwrapped: the sum pass wraps
    double n0, n1, n2;
    if constexpr (P::turning) eigen_times(C, c.a0, c.a1, c.a2, n0, n1, n2);
    else n0 = c00 * c.a0 + c01 * c.a1 + c02 * c.a2, n1 = c11 * c.a1 + c12 * c.a2, n2 = c22 * c.a2;
    if constexpr (P::ledger) imposed[i] = 0.5 * mass[i] * ((n0 * n0 + n1 * n1 + n2 * n2) - u2);
    v[3 * i] = n0, v[3 * i + 1] = n1, v[3 * i + 2] = n2;
    if constexpr (P::rotation || P::turning || (P::kick2 && P::ledger)) {
      double* oi = omega + 3 * i;
      Vec3s o{oi[0], oi[1], oi[2]};
      if constexpr (P::rotation) {
        const double* t = torque + 3 * i;
        const double ri = h / inertia[i];
        if constexpr (P::kick2) spin_kick(t, ri, o);
        if constexpr (P::kick2 && P::ledger) spin[i] = spin_moment(inertia[i], o, m.w0);
        spin_kick(t, ri, o);
      } else if constexpr (P::kick2 && P::ledger) {  // spins fixed: their energy still counts
        spin[i] = spin_moment(inertia[i], o, m.w0);
      }
      if constexpr (P::turning) {  // relative to the frame: the lab spin is kept through the drift
        double q0, q1, q2;
        eigen_times(Rt, o.a0 + w00, o.a1 + w01, o.a2 + w02, q0, q1, q2);
        o = {q0 - w10, q1 - w11, q2 - w12};
      }
      if constexpr (P::rotation || P::turning) oi[0] = o.a0, oi[1] = o.a1, oi[2] = o.a2;
    }
  }
}

// The kick-drift loop: the deferred half kick (P::kick2), the first half kick, the drift of
// `f` (x' += dt (U x' + Rᵀ c'), c' ← C c', ω' ← Rᵀ (ω' + w'_0) − w'_1; without a turn Rᵀ = I,
// w' = 0, C upper), positions left unwrapped. Each particle on its own, every sum left to the
// wrap loop (per-particle terms in `s`), so GCC vectorises it across particles.
template <class P>
void kick_drift_loop(Particles& p, const FrameStep& f, const Mat3& U_flow, double dt, double cd, PassScratch& s) {
  const DriftMaps m{Mat3s(f.Rt), Mat3s(f.C), Mat3s(U_flow),
                    f.w0[0], f.w0[1], f.w0[2], f.w1[0], f.w1[1], f.w1[2],
                    f.U(0, 0), f.U(0, 1), f.U(0, 2), f.U(1, 1), f.U(1, 2), f.U(2, 2),
                    f.C(0, 0), f.C(0, 1), f.C(0, 2), f.C(1, 1), f.C(1, 2), f.C(2, 2),
                    f.w0, dt, 0.5 * dt, cd};
  const std::size_t n = p.size();
  double* const kicked = P::kick2 ? sized(s.kicked, 3 * n) : nullptr;  // grown outside the level copies
  double* const speed2 = sized(s.speed2, n);
  double* const drag2 = P::ledger ? sized(s.drag2, n) : nullptr;
  double* const drag1 = P::ledger ? sized(s.drag1, n) : nullptr;
  double* const imposed = P::ledger ? sized(s.imposed, n) : nullptr;
  double* const spin = P::ledger ? sized(s.spin, n) : nullptr;
  isa::dispatch([&] {  // at the CPU's vector width: bitwise the same on every level (-ffp-contract=off)
    kick_drift_kernel<P>(n, m, raw(p.x), raw(p.v), raw(p.omega), raw(p.force), raw(p.torque), p.mass.data(),
                         p.inertia.data(), kicked, speed2, drag2, drag1, imposed, spin);
  });
}

// The wrap loop, in particle order: the wrap z, y, x (Lr upper triangular: column a moves
// components 0..a; a wrap keeps c'), the Verlet displacement, and every sum of the step (the
// deferred kick's moments, the fastest particle, the NaN check, the ledger's works), each in
// the order one fused loop summed it: bitwise the fused pass's results.
template <class P>
Drift wrap_loop(Particles& p, std::vector<Image>& wraps, const std::vector<Vec3>& x_build, const FrameStep& f,
                double dt, const PassScratch& s, VelocityMoments& kicked) {
  Drift d;
  VelocityMoments moments;  // a local: the particle stores may alias `kicked`
  double largest2 = 0.0, fastest2 = 0.0, damping = 0.0, imposed = 0.0, check = 0.0;
  const double l00 = f.Lr(0, 0), l01 = f.Lr(0, 1), l02 = f.Lr(0, 2), l11 = f.Lr(1, 1), l12 = f.Lr(1, 2),
               l22 = f.Lr(2, 2);
  const double half[3] = {0.5 * l00, 0.5 * l11, 0.5 * l22};
  const std::size_t n = p.size();
  double* __restrict x = raw(p.x);
  const double* __restrict v = raw(p.v);
  const double* __restrict mass = p.mass.data();
  const double* __restrict kc = s.kicked.data();
  const double* __restrict speed2 = s.speed2.data();
  for (std::size_t i = 0; i < n; ++i) {
    if constexpr (P::kick2) {
      if constexpr (P::ledger) damping += s.drag2[i];
      add_moments<P::reynolds>(moments, mass[i], kc[3 * i], kc[3 * i + 1], kc[3 * i + 2]);
    }
    if constexpr (P::ledger) damping += s.drag1[i];
    if (speed2[i] > fastest2) fastest2 = speed2[i], d.fastest = i;
    if constexpr (P::ledger) imposed += s.imposed[i];
    double x0 = x[3 * i], x1 = x[3 * i + 1], x2 = x[3 * i + 2];
    const Image w = wraps[i];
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
    const Vec3& xb = x_build[i];
    const double m0 = x0 - (l00 * w0i + l01 * w1i + l02 * w2i) - xb[0], m1 = x1 - (l11 * w1i + l12 * w2i) - xb[1],
                 m2 = x2 - l22 * w2i - xb[2];
    largest2 = std::max(largest2, m0 * m0 + m1 * m1 + m2 * m2);
    check += (x0 + x1 + x2) + (v[3 * i] + v[3 * i + 1] + v[3 * i + 2]);
    x[3 * i] = x0, x[3 * i + 1] = x1, x[3 * i + 2] = x2;
    wraps[i] = Image(w0i, w1i, w2i);
    if constexpr (P::kick2 && P::ledger) moments.spin += s.spin[i];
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
  const Mat3 U = U_in;  // locals, as in kick_drift_loop
  const Vec3 w = w_in;
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& xi = p.x[i];
    Vec3& vi = p.v[i];
    Vec3s c{vi[0], vi[1], vi[2]};
    damping += kick<P>(p.force[i].data(), h / p.mass[i], h, cd, U, Vec3s{xi[0], xi[1], xi[2]}, c);
    add_moments<P::reynolds>(moments, p.mass[i], c.a0, c.a1, c.a2);
    vi = Vec3(c.a0, c.a1, c.a2);
    if constexpr (P::rotation || P::ledger) {
      Vec3& oi = p.omega[i];
      Vec3s o{oi[0], oi[1], oi[2]};
      if constexpr (P::rotation) spin_kick(p.torque[i].data(), h / p.inertia[i], o), oi = Vec3(o.a0, o.a1, o.a2);
      if constexpr (P::ledger) moments.spin += spin_moment(p.inertia[i], o, w);
    }
  }
  k.damping = damping;
  k.moments = moments;
  return k;
}

}  // namespace

std::size_t kick_scratch_bytes() {
  const PassScratch& s = pass_scratch();
  std::size_t b = 0;
  for (const auto* v : {&s.kicked, &s.speed2, &s.drag2, &s.drag1, &s.imposed, &s.spin}) b += v->capacity() * sizeof(double);
  return b;
}

Drift kick_drift_wrap(Particles& p, std::vector<Image>& wraps, const std::vector<Vec3>& x_build, const FrameStep& f,
                      const Mat3& U_flow, double dt, const KickOptions& o, DeferredKick& k) {
  const bool kick2 = k.due;
  k.due = false;
  k.moments = VelocityMoments();
  VelocityMoments& m = k.moments;
  return dispatch<true>(turning(f), o.from_rest, o.rotation, o.ledger, kick2, kick2 && k.with_reynolds, [&](auto pass) {
    using P = decltype(pass);
    PassScratch& s = pass_scratch();
    kick_drift_loop<P>(p, f, U_flow, dt, o.damping, s);
    // The wrap loop reads only the ledger, deferred kick and Reynolds flags: 6 copies a level, not 48.
    using Sums = Pass<false, false, false, P::ledger, P::kick2, P::reynolds>;
    // Moments nobody reads: without the ledger (whose drag work the kick2 sums carry) the
    // kick2-free copy, which sums none of them.
    using Unread = Pass<false, false, false, P::ledger, P::kick2 && P::ledger, P::reynolds && P::ledger>;
    if (!k.with_moments) return isa::dispatch([&] { return wrap_loop<Unread>(p, wraps, x_build, f, dt, s, m); });
    return isa::dispatch([&] { return wrap_loop<Sums>(p, wraps, x_build, f, dt, s, m); });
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
