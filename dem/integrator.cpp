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
// and a full C), drag from rest, rotation, the ledger's sums.
template <bool Turning, bool FromRest, bool Rotation, bool Ledger, bool Kick2 = false, bool Reynolds = false>
struct Pass {
  static constexpr bool turning = Turning, from_rest = FromRest, rotation = Rotation, ledger = Ledger;
  static constexpr bool kick2 = Kick2, reynolds = Reynolds;  // a deferred half kick first; its moments' six sums
};

// f(Pass<...>{}) for the pass the flags name; `kick2` (a deferred half kick,
// never with the ledger) and `reynolds` only for kick_drift_wrap.
template <bool WithKick2 = false, class F>
auto dispatch(bool turning, bool from_rest, bool rotation, bool ledger, F&& f, bool kick2 = false,
              bool reynolds = false) {
  auto with_ledger = [&]<bool T, bool D, bool R>() {
    if (ledger) return f(Pass<T, D, R, true>{});
    if constexpr (WithKick2)
      if (kick2) return reynolds ? f(Pass<T, D, R, false, true, true>{}) : f(Pass<T, D, R, false, true, false>{});
    return f(Pass<T, D, R, false>{});
  };
  auto with_rotation = [&]<bool T, bool D>() {
    return rotation ? with_ledger.template operator()<T, D, true>() : with_ledger.template operator()<T, D, false>();
  };
  auto with_drag = [&]<bool T>() {
    return from_rest ? with_rotation.template operator()<T, true>() : with_rotation.template operator()<T, false>();
  };
  return turning ? with_drag.template operator()<true>() : with_drag.template operator()<false>();
}

// Global damping force (N): c_d c', or c_d (c' + U' x') from rest.
template <bool FromRest>
inline Vec3 drag(double cd, const Mat3& U, const Vec3& c, const Vec3& x) {
  if constexpr (FromRest) return Vec3(cd * (c + U * x));
  else return Vec3(cd * c);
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
// bitwise the products of kick_drift_wrap_pass, checked on 2e6 random cases.
inline void eigen_times(const Mat3& M, double a0, double a1, double a2, double& r0, double& r1, double& r2) {
  r0 = M(0, 0) * a0 + M(0, 1) * a1 + M(0, 2) * a2;
  r1 = M(1, 0) * a0 + M(1, 1) * a1 + M(1, 2) * a2;
  r2 = M(2, 0) * a0 + (M(2, 1) * a1 + M(2, 2) * a2);
}

// The sums of a kick-drift-wrap pass into its Drift: largest |moved|² and |c|², the ledger's works.
void finish_drift(Drift& d, double largest2, double fastest2, double damping, double imposed, double dt) {
  d.damping = damping;
  d.imposed = imposed;
  d.largest_move = std::sqrt(largest2);
  d.speed = std::sqrt(fastest2);
  d.flow_step = d.speed * dt;
}

// kick_drift_wrap_pass without drag from rest (every seed case, and with Turning
// the coupled points, whose grad v turns the frame), written component by component in Eigen's order of
// operations (the same round-off): GCC keeps the components in registers,
// where Eigen's 2+1 packet splitting of a Vec3 shuffles them (198 -> 175
// instructions a particle on the loose 864, callgrind).
// Kick2: the last step's deferred second half kick first (half_kick_plain's arithmetic,
// its moments into `moments`), so velocities and spins are loaded and stored once.
// Turning (the coupled case, W' != 0; not with the ledger): Rᵀ c', the full C and
// ω' ← Rᵀ (ω' + w'_0) − w'_1 as kick_drift_wrap_pass computes them (eigen_times).
template <bool Turning, bool Rotation, bool Ledger, bool Kick2, bool Reynolds>
Drift kick_drift_wrap_plain(Particles& p, std::vector<Image>& wraps, const std::vector<Vec3>& x_build,
                            const FrameStep& f, double dt, double cd, VelocityMoments& kicked) {
  static_assert(!(Turning && Ledger), "the ledger's turning pass is kick_drift_wrap_pass");
  const Mat3 Rt = f.Rt, C = f.C;  // locals: the particle stores may alias f
  const double a0 = f.w0[0], a1 = f.w0[1], a2 = f.w0[2], e0 = f.w1[0], e1 = f.w1[1], e2 = f.w1[2];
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
    double x0 = xi[0], x1 = xi[1], x2 = xi[2];
    double b0 = vi[0], b1 = vi[1], b2 = vi[2];  // c before the kick
    const double s = h / p.mass[i];
    if constexpr (Kick2) {
      b0 = b0 + s * (fi[0] - cd * b0), b1 = b1 + s * (fi[1] - cd * b1), b2 = b2 + s * (fi[2] - cd * b2);
      add_moments<Reynolds>(moments, p.mass[i], b0, b1, b2);
    }
    const double d0 = cd * b0, d1 = cd * b1, d2 = cd * b2;
    double c0 = b0 + s * (fi[0] - d0), c1 = b1 + s * (fi[1] - d1), c2 = b2 + s * (fi[2] - d2);
    if constexpr (Ledger) damping += h * (d0 * (0.5 * (b0 + c0)) + d1 * (0.5 * (b1 + c1)) + d2 * (0.5 * (b2 + c2)));
    const double u2 = c0 * c0 + c1 * c1 + c2 * c2;  // this drift moves i by dt c relative to the flow
    if (u2 > fastest2) fastest2 = u2, d.fastest = i;
    double r0 = c0, r1 = c1, r2 = c2;  // Rᵀ c' (c' without a turn)
    if constexpr (Turning) eigen_times(Rt, c0, c1, c2, r0, r1, r2);
    const double f0 = u00 * x0 + u01 * x1 + u02 * x2 + r0, f1 = u11 * x1 + u12 * x2 + r1,
                 f2 = u22 * x2 + r2;
    x0 += dt * f0, x1 += dt * f1, x2 += dt * f2;
    double n0, n1, n2;
    if constexpr (Turning) eigen_times(C, c0, c1, c2, n0, n1, n2);
    else n0 = c00 * c0 + c01 * c1 + c02 * c2, n1 = c11 * c1 + c12 * c2, n2 = c22 * c2;
    if constexpr (Ledger) imposed += 0.5 * p.mass[i] * ((n0 * n0 + n1 * n1 + n2 * n2) - u2);
    // Wrap z, y, x (Lr upper triangular: column a moves components 0..a).
    Image w = wraps[i];
    int w0 = w[0], w1 = w[1], w2 = w[2];
    for (int guard = 0; x2 >= half[2]; ++guard) {
      if (guard == 4) { d.lost = true; break; }
      x0 -= l02, x1 -= l12, x2 -= l22, --w2;
    }
    for (int guard = 0; x2 < -half[2]; ++guard) {
      if (guard == 4) { d.lost = true; break; }
      x0 += l02, x1 += l12, x2 += l22, ++w2;
    }
    for (int guard = 0; x1 >= half[1]; ++guard) {
      if (guard == 4) { d.lost = true; break; }
      x0 -= l01, x1 -= l11, --w1;
    }
    for (int guard = 0; x1 < -half[1]; ++guard) {
      if (guard == 4) { d.lost = true; break; }
      x0 += l01, x1 += l11, ++w1;
    }
    for (int guard = 0; x0 >= half[0]; ++guard) {
      if (guard == 4) { d.lost = true; break; }
      x0 -= l00, --w0;
    }
    for (int guard = 0; x0 < -half[0]; ++guard) {
      if (guard == 4) { d.lost = true; break; }
      x0 += l00, ++w0;
    }
    w = Image(w0, w1, w2);
    const Vec3& xb = x_build[i];
    const double m0 = x0 - (l00 * w[0] + l01 * w[1] + l02 * w[2]) - xb[0],
                 m1 = x1 - (l11 * w[1] + l12 * w[2]) - xb[1], m2 = x2 - l22 * w[2] - xb[2];
    largest2 = std::max(largest2, m0 * m0 + m1 * m1 + m2 * m2);
    check += (x0 + x1 + x2) + (n0 + n1 + n2);
    p.x[i] = Vec3(x0, x1, x2), p.v[i] = Vec3(n0, n1, n2), wraps[i] = w;
    if constexpr (Rotation || Turning) {  // last: its stores may alias anything read above
      Vec3& o = p.omega[i];
      double o0 = o[0], o1 = o[1], o2 = o[2];
      if constexpr (Rotation) {
        const Vec3& t = p.torque[i];
        const double r = h / p.inertia[i];
        if constexpr (Kick2) o0 = o0 + r * t[0], o1 = o1 + r * t[1], o2 = o2 + r * t[2];
        o0 = o0 + r * t[0], o1 = o1 + r * t[1], o2 = o2 + r * t[2];
      }
      if constexpr (Turning) {  // relative to the frame: the lab spin is kept through the drift
        double q0, q1, q2;
        eigen_times(Rt, o0 + a0, o1 + a1, o2 + a2, q0, q1, q2);
        o0 = q0 - e0, o1 = q1 - e1, o2 = q2 - e2;
      }
      o = Vec3(o0, o1, o2);
    }
  }
  kicked = moments;
  d.check = check;
  finish_drift(d, largest2, fastest2, damping, imposed, dt);
  return d;
}

template <class P>
Drift kick_drift_wrap_pass(P, Particles& p, std::vector<Image>& wraps, const std::vector<Vec3>& x_build,
                           const FrameStep& f, const Mat3& U_flow_in, double dt, double cd, VelocityMoments& kicked) {
  const double h = 0.5 * dt;
  VelocityMoments moments;  // a local: the particle stores may alias `kicked`
  // The step's maps in locals and each particle read and written once: the
  // particle stores may alias any double.
  Drift d;
  double largest2 = 0.0, fastest2 = 0.0;  // largest |c|², (m/s)², for the high-rate guard
  double damping = 0.0, imposed = 0.0;    // J
  const Mat3 U = f.U, Rt = f.Rt, C = f.C, Lr = f.Lr, U_flow = U_flow_in;
  const Vec3 w0 = f.w0, w1 = f.w1;
  const double half[3] = {0.5 * Lr(0, 0), 0.5 * Lr(1, 1), 0.5 * Lr(2, 2)};
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 x = p.x[i], c = p.v[i];
    Vec3 omega = p.omega[i];
    if constexpr (P::kick2) {  // half_kick_pass's arithmetic
      c += (h / p.mass[i]) * (p.force[i] - drag<P::from_rest>(cd, U_flow, c, x));
      if constexpr (P::rotation) omega += (h / p.inertia[i]) * p.torque[i];
      add_moments<P::reynolds>(moments, p.mass[i], c[0], c[1], c[2]);
    }
    const Vec3 fd = drag<P::from_rest>(cd, U_flow, c, x), before = c;
    c += (h / p.mass[i]) * (p.force[i] - fd);
    if constexpr (P::ledger) damping += h * fd.dot(0.5 * (before + c));  // the kick's exact share of Δ ½ m |c|²
    if constexpr (P::rotation) omega += (h / p.inertia[i]) * p.torque[i];
    const double u2 = c.squaredNorm();  // this drift moves i by dt c relative to the flow
    if (u2 > fastest2) fastest2 = u2, d.fastest = i;
    if constexpr (P::turning) {
      x += dt * (upper_times(U, x) + Rt * c);
      const double c2 = c.squaredNorm();
      c = C * c;
      if constexpr (P::ledger) imposed += 0.5 * p.mass[i] * (c.squaredNorm() - c2);
      p.omega[i] = Rt * (omega + w0) - w1;  // ω' relative to the frame: the lab spin is kept through the drift
    } else {
      x += dt * (upper_times(U, x) + c);
      const double c2 = c.squaredNorm();
      c = upper_times(C, c);
      if constexpr (P::ledger) imposed += 0.5 * p.mass[i] * (c.squaredNorm() - c2);
      if constexpr (P::rotation) p.omega[i] = omega;
    }
    Image w = wraps[i];
    for (int a = 2; a >= 0; --a) {
      for (int guard = 0; x[a] >= half[a]; ++guard) {
        if (guard == 4) { d.lost = true; break; }
        x -= Lr.col(a), w[a] -= 1;
      }
      for (int guard = 0; x[a] < -half[a]; ++guard) {
        if (guard == 4) { d.lost = true; break; }
        x += Lr.col(a), w[a] += 1;
      }
    }
    const Vec3 moved = x - image_shift(Lr, w) - x_build[i];
    largest2 = std::max(largest2, moved.squaredNorm());
    d.check += x.sum() + c.sum();
    p.x[i] = x, p.v[i] = c, wraps[i] = w;
  }
  kicked = moments;
  finish_drift(d, largest2, fastest2, damping, imposed, dt);
  return d;
}

// half_kick_pass with the drag c_d c', component by component (as kick_drift_wrap_plain).
template <bool Rotation, bool Ledger, bool Reynolds>
HalfKick half_kick_plain(Particles& p, double h, double cd) {
  double damping = 0.0;
  VelocityMoments moments;
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    Vec3& v = p.v[i];
    const Vec3& fi = p.force[i];
    const double b0 = v[0], b1 = v[1], b2 = v[2], s = h / p.mass[i];
    const double d0 = cd * b0, d1 = cd * b1, d2 = cd * b2;
    const double c0 = b0 + s * (fi[0] - d0), c1 = b1 + s * (fi[1] - d1), c2 = b2 + s * (fi[2] - d2);
    if constexpr (Ledger) damping += h * (d0 * (0.5 * (b0 + c0)) + d1 * (0.5 * (b1 + c1)) + d2 * (0.5 * (b2 + c2)));
    v = Vec3(c0, c1, c2);
    add_moments<Reynolds>(moments, p.mass[i], c0, c1, c2);
    if constexpr (Rotation) {
      Vec3& o = p.omega[i];
      const Vec3& t = p.torque[i];
      const double r = h / p.inertia[i];
      o = Vec3(o[0] + r * t[0], o[1] + r * t[1], o[2] + r * t[2]);
    }
  }
  return {damping, moments};
}

template <class P>
double half_kick_pass(P, Particles& p, const Mat3& U_in, double h, double cd) {
  double damping = 0.0;
  const Mat3 U = U_in;  // in a local, as in kick_drift_wrap
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 before = p.v[i];
    const Vec3 d = drag<P::from_rest>(cd, U, before, p.x[i]);
    const Vec3 c = before + (h / p.mass[i]) * (p.force[i] - d);
    if constexpr (P::ledger) damping += h * d.dot(0.5 * (before + c));
    p.v[i] = c;
    if constexpr (P::rotation) p.omega[i] += (h / p.inertia[i]) * p.torque[i];
  }
  return damping;
}

}  // namespace

Drift kick_drift_wrap(Particles& p, std::vector<Image>& wraps, const std::vector<Vec3>& x_build, const FrameStep& f,
                      const Mat3& U_flow, double dt, const KickOptions& o) {
  DeferredKick none;
  return kick_drift_wrap(p, wraps, x_build, f, U_flow, dt, o, none);
}

Drift kick_drift_wrap(Particles& p, std::vector<Image>& wraps, const std::vector<Vec3>& x_build, const FrameStep& f,
                      const Mat3& U_flow, double dt, const KickOptions& o, DeferredKick& k) {
  const bool kick2 = k.due && !o.ledger;
  k.due = false;
  k.moments = VelocityMoments();
  VelocityMoments& m = k.moments;
  const bool turns = turning(f);
  if (!o.from_rest && !(turns && o.ledger)) {
    auto plain = [&]<bool Turning, bool Rotation>() {
      if constexpr (!Turning)
        if (o.ledger)
          return kick_drift_wrap_plain<Turning, Rotation, true, false, false>(p, wraps, x_build, f, dt, o.damping, m);
      if (!kick2)
        return kick_drift_wrap_plain<Turning, Rotation, false, false, false>(p, wraps, x_build, f, dt, o.damping, m);
      return k.with_reynolds
                 ? kick_drift_wrap_plain<Turning, Rotation, false, true, true>(p, wraps, x_build, f, dt, o.damping, m)
                 : kick_drift_wrap_plain<Turning, Rotation, false, true, false>(p, wraps, x_build, f, dt, o.damping, m);
    };
    if (turns) return o.rotation ? plain.template operator()<true, true>() : plain.template operator()<true, false>();
    return o.rotation ? plain.template operator()<false, true>() : plain.template operator()<false, false>();
  }
  return dispatch<true>(
      turning(f), o.from_rest, o.rotation, o.ledger,
      [&](auto pass) { return kick_drift_wrap_pass(pass, p, wraps, x_build, f, U_flow, dt, o.damping, m); }, kick2,
      k.with_reynolds);
}

HalfKick half_kick(Particles& p, const Mat3& U, double h, const KickOptions& o, bool with_reynolds) {
  if (!o.from_rest) {
    auto plain = [&]<bool Rotation, bool Ledger>() {
      return with_reynolds ? half_kick_plain<Rotation, Ledger, true>(p, h, o.damping)
                           : half_kick_plain<Rotation, Ledger, false>(p, h, o.damping);
    };
    if (o.rotation)
      return o.ledger ? plain.template operator()<true, true>() : plain.template operator()<true, false>();
    return o.ledger ? plain.template operator()<false, true>() : plain.template operator()<false, false>();
  }
  // The turn does not enter the kick: one flag less to instantiate.
  HalfKick k;
  k.damping = dispatch(false, o.from_rest, o.rotation, o.ledger,
                       [&](auto pass) { return half_kick_pass(pass, p, U, h, o.damping); });
  k.moments = velocity_moments(p, with_reynolds);
  return k;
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
