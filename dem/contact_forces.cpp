#include "dem/contact_forces.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>

#include "dem/lattice.hpp"

namespace talus::dem {
namespace {

// What one force evaluation sums over its contacts. Held in locals: the loop
// stores forces and torques through double pointers, which may alias any
// double, so sums kept in members or behind a reference would be reloaded and
// stored again at every pair.
struct Sums {
  double lf[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};  // Σ l f_iᵀ, N m, column-major (Mat3's order)
  double stored = 0.0, power = 0.0, dashpot = 0.0, friction = 0.0, rolling = 0.0;  // J, W, J, J, J
  double deepest = 0.0, excess = -1.0;
};

// The frame and the coefficients every contact reads, copied out for the same reason.
struct PairFrame {
  double u00, u01, u02, u11, u12, u22;  // U', upper triangular
  Vec3 w;                               // w'
  double dt, limit;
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
  static constexpr bool history = Tangential::has_history || Rolling::has_history;
  static constexpr bool ledger = Ledger;
};

// Scratch of one force call, shared by the RVEs of a thread (nothing of it
// outlives the call): grown once, then reused without allocation.
struct PairScratch {
  std::vector<double> xu;                // 3 per particle: x − Lr wraps, the trajectory since the build, m
  std::vector<double> shift;             // 3 per image code: Lr n of this call, m
  std::vector<std::uint32_t> pair, i, j;  // per contact (in pair order): its pair q and particles
  std::vector<double> branch;            // 4 per contact: l (from i to j through the image), |l|²
  std::vector<double> out;               // 6 per contact: force on i, n × f_t (torque per unit radius)
  std::vector<std::uint32_t> released;   // open pairs whose springs are loaded
};
PairScratch& scratch() {
  thread_local PairScratch s;
  return s;
}
template <class T>
T* sized(std::vector<T>& v, std::size_t n) {
  if (v.size() < n) v.resize(n);
  return v.data();
}
// The doubles of a Vec3 array, for the loops below (Vec3 is three packed doubles).
inline double* raw(std::vector<Vec3>& v) { return v.empty() ? nullptr : v.data()->data(); }
inline const double* raw(const std::vector<Vec3>& v) { return v.empty() ? nullptr : v.data()->data(); }

// A pair's build image n as an index into the call's shift table (|n_k| <= m_k).
struct ImageCode {
  int s1, s2, base;  // strides of n1 and n0; code of n = 0
  explicit ImageCode(const Image& m)
      : s1(2 * m[2] + 1), s2((2 * m[1] + 1) * s1), base(m[0] * s2 + m[1] * s1 + m[2]), m_(m) {}
  std::size_t size() const { return static_cast<std::size_t>((2 * m_[0] + 1) * s2); }
  int operator()(const PairImage& n) const { return n[0] * s2 + n[1] * s1 + n[2] + base; }
  const Image& half_widths() const { return m_; }

 private:
  Image m_;
};

// Lr n of every image code, and every particle's x − Lr wraps: the branch vector of a
// pair is then xu_j + Lr n − xu_i, with no per-pair wrap arithmetic or conversion.
void image_tables(const Mat3& Lr, const ImageCode& code, const Particles& p, const std::vector<Image>& wraps,
                  double* shift, double* xu) {
  const Image& m = code.half_widths();
  for (int a = -m[0]; a <= m[0]; ++a)
    for (int b = -m[1]; b <= m[1]; ++b)
      for (int c = -m[2]; c <= m[2]; ++c) {
        const Vec3 s = image_shift(Lr, Image(a, b, c));
        double* out = shift + 3 * code({static_cast<std::int8_t>(a), static_cast<std::int8_t>(b),
                                        static_cast<std::int8_t>(c)});
        out[0] = s[0], out[1] = s[1], out[2] = s[2];
      }
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 s = image_shift(Lr, wraps[i]);
    for (int k = 0; k < 3; ++k) xu[3 * i + k] = p.x[i][k] - s[k];
  }
}

// Whether a history vector holds anything (±0 is nothing): its bits less the sign.
inline bool loaded(const double* h) {
  std::uint64_t a, b, c;
  std::memcpy(&a, h, 8), std::memcpy(&b, h + 1, 8), std::memcpy(&c, h + 2, 8);
  return ((a | b | c) << 1) != 0;
}

// Pass 1 over the candidate pairs: the branch vectors of the touching ones are
// written out (always written, the cursor advanced by the test: no branch), and
// the open pairs with a loaded spring listed for release. Returns the contacts.
template <class L>
std::size_t find_contacts(const Particles& p, const PairList& pairs, const ImageCode& code,
                          const double* __restrict xu, const double* __restrict shift, PairScratch& s,
                          std::size_t& released) {
  const std::size_t n = p.size(), np = pairs.size() + 1;
  std::uint32_t* __restrict cq = sized(s.pair, np);
  std::uint32_t* __restrict ci = sized(s.i, np);
  std::uint32_t* __restrict cj = sized(s.j, np);
  double* __restrict branch = sized(s.branch, 4 * np);
  std::uint32_t* __restrict release = L::history ? sized(s.released, np) : nullptr;
  const double* __restrict radius = p.radius.data();
  const std::uint32_t* __restrict pj = pairs.j.data();
  const std::uint32_t* __restrict first = pairs.first.data();
  const PairImage* __restrict image = pairs.image.data();
  const double* __restrict spring = raw(pairs.spring);
  const double* __restrict rolling = raw(pairs.rolling);
  std::size_t c = 0, r = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    const double x0 = xu[3 * i], x1 = xu[3 * i + 1], x2 = xu[3 * i + 2], ri = radius[i];
    const std::uint32_t end = first[i + 1];
    for (std::uint32_t q = first[i]; q < end; ++q) {
      const std::uint32_t j = pj[q];
      const double* sh = shift + 3 * code(image[q]);
      const double l0 = xu[3 * j] + sh[0] - x0, l1 = xu[3 * j + 1] + sh[1] - x1, l2 = xu[3 * j + 2] + sh[2] - x2;
      const double d2 = l0 * l0 + l1 * l1 + l2 * l2, reach = ri + radius[j];
      // A NaN goes on as a contact, into lf, for the guards.
      const bool touches = !(d2 >= reach * reach) & (d2 != 0.0);
      cq[c] = q, ci[c] = i, cj[c] = j;
      double* b = branch + 4 * c;
      b[0] = l0, b[1] = l1, b[2] = l2, b[3] = d2;
      c += touches;
      if constexpr (L::history) {
        bool held = false;
        if constexpr (L::Tangential::has_history) held = loaded(spring + 3 * q);
        if constexpr (L::Rolling::active) held = held | loaded(rolling + 3 * q);
        release[r] = q;
        r += !touches & held;
      }
    }
  }
  released = r;
  return c;
}

// Springs of the pairs that opened, released as the contact opens; with the
// ledger the tangential spring's energy goes to friction (its rolling work was
// booked as it was done).
template <class L>
void release_springs(const L& laws, PairList& pairs, const std::uint32_t* release, std::size_t count, double dt,
                     Sums& s) {
  for (std::size_t k = 0; k < count; ++k) {
    const std::uint32_t q = release[k];
    if constexpr (L::Tangential::has_history) {
      if constexpr (L::ledger)
        if (dt > 0.0) s.friction += laws.tangential.energy(pairs.spring[q]);
      pairs.spring[q].setZero();
    }
    if constexpr (L::Rolling::active) pairs.rolling[q].setZero();
  }
}

// Rolling resistance of the pair (rolling_resistance.hpp): M_r on i, −M_r on j,
// no force; with the ledger its work on the relative spin.
template <class L>
inline void rolling_pair(const L& laws, Particles& p, std::uint32_t i, std::uint32_t j, const Vec3& nrm,
                         double delta, double fn, double dt, Vec3& spring, Sums& s) {
  const double ri = p.radius[i], rj = p.radius[j];
  const Vec3 spin_rel = p.omega[i] - p.omega[j];  // ω'_i − ω'_j: the frame's spin cancels
  const double Rr = contact::rolling_radius(ri, rj);
  const double kr = contact::rolling_stiffness(laws.rolling.mu_r, laws.normal.stiffness(delta), Rr);
  const double Ir =
      1.0 / (1.0 / (p.inertia[i] + p.mass[i] * ri * ri) + 1.0 / (p.inertia[j] + p.mass[j] * rj * rj));
  const Vec3 old = spring;
  const Vec3 m =
      laws.rolling.torque(spring, nrm, spin_rel, kr, Rr, fn, contact::rolling_dashpot(laws.rolling.eta_r, Ir, kr), dt);
  if constexpr (L::ledger) s.rolling -= 0.5 * dt * dot3(Vec3(old[0] + m[0], old[1] + m[1], old[2] + m[2]), spin_rel);
  for (int k = 0; k < 3; ++k) p.torque[i][k] += m[k], p.torque[j][k] -= m[k];
}

// Pass 2: the force of each contact (l the branch vector from i to j through
// its image, 0 < |l|² = d2 < (r_i + r_j)²), written per contact into `out` (the
// force on i and n × f_t); springs updated. Component by component in scalars:
// Eigen's 2+1 packets of a Vec3 went through the stack and stalled on store forwarding.
template <class L>
void contact_law_pass(const L& laws, const PairFrame& f, Particles& p, PairList& pairs, const PairScratch& scr,
                      std::size_t contacts, double* __restrict out, Sums& s) {
  const double* __restrict v = raw(p.v);
  const double* __restrict omega = raw(p.omega);
  const double* __restrict radius = p.radius.data();
  double* __restrict springs = raw(pairs.spring);
  const std::uint32_t *cq = scr.pair.data(), *ci = scr.i.data(), *cj = scr.j.data();
  const double* branch = scr.branch.data();
  const double dt = f.dt;
  double deepest = s.deepest, excess = s.excess;
  for (std::size_t c = 0; c < contacts; ++c) {
    const std::uint32_t i = ci[c], j = cj[c], q = cq[c];
    const double* b = branch + 4 * c;
    const double l0 = b[0], l1 = b[1], l2 = b[2], d2 = b[3];
    const double ri = radius[i], rj = radius[j], reach = ri + rj;
    const double dist = std::sqrt(d2), inv = 1.0 / dist;
    const Vec3 nrm(l0 * inv, l1 * inv, l2 * inv);  // from i to j
    const double delta = reach - dist;
    deepest = std::max(deepest, delta);
    excess = std::max(excess, delta - f.limit * std::min(ri, rj));
    // Velocity of j's contact point relative to i's in the frame: the image
    // carries c_j, the mean flow adds U' l, the spins are relative to the frame
    // (the state ω' = Qᵀω − w'), so a pair turning rigidly with the frame does not slip.
    const double ul0 = f.u00 * l0 + f.u01 * l1 + f.u02 * l2, ul1 = f.u11 * l1 + f.u12 * l2, ul2 = f.u22 * l2;
    const double* vi = v + 3 * i;
    const double* vj = v + 3 * j;
    double v0 = vj[0] - vi[0] + ul0, v1 = vj[1] - vi[1] + ul1, v2 = vj[2] - vi[2] + ul2;
    if constexpr (L::rotation) {
      const double* oi = omega + 3 * i;
      const double* oj = omega + 3 * j;
      const double w0 = ri * oi[0] + rj * oj[0], w1 = ri * oi[1] + rj * oj[1], w2 = ri * oi[2] + rj * oj[2];
      v0 -= w1 * nrm[2] - w2 * nrm[1], v1 -= w2 * nrm[0] - w0 * nrm[2], v2 -= w0 * nrm[1] - w1 * nrm[0];
    }
    const double vn = v0 * nrm[0] + v1 * nrm[1] + v2 * nrm[2];
    const double fel = laws.normal.force(delta);
    double fn = fel;
    if constexpr (L::Dashpot::active) fn = std::max(0.0, fel + laws.dashpot.force(vn));  // no attraction
    double* o = out + 6 * c;
    o[0] = -fn * nrm[0], o[1] = -fn * nrm[1], o[2] = -fn * nrm[2];  // force on i from j
    if constexpr (L::Tangential::has_history) {
      const Vec3 vt(v0 - vn * nrm[0], v1 - vn * nrm[1], v2 - vn * nrm[2]);
      double* sp = springs + 3 * q;
      Vec3 spring(sp[0], sp[1], sp[2]);
      const Vec3 spring_old = spring;
      const Vec3 ft = laws.tangential.force(spring, nrm, vt, fn, dt);
      sp[0] = spring[0], sp[1] = spring[1], sp[2] = spring[2];
      o[0] += ft[0], o[1] += ft[1], o[2] += ft[2];
      const Vec3 tq = cross3(nrm, ft);
      o[3] = tq[0], o[4] = tq[1], o[5] = tq[2];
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
      s.power += o[0] * ul0 + o[1] * ul1 + o[2] * ul2;
    }
    if constexpr (L::Rolling::active) rolling_pair(laws, p, i, j, nrm, delta, fn, dt, pairs.rolling[q], s);
  }
  s.deepest = deepest, s.excess = excess;
}

// Pass 3: the contacts' forces and torques onto their particles (in contact
// order, as a running sum would add them) and Σ l fᵀ.
template <class L>
void scatter_pass(Particles& p, const PairScratch& scr, std::size_t contacts, const double* __restrict out,
                  Sums& s) {
  double* __restrict force = raw(p.force);
  double* __restrict torque = raw(p.torque);
  const double* __restrict radius = p.radius.data();
  const std::uint32_t *ci = scr.i.data(), *cj = scr.j.data();
  const double* branch = scr.branch.data();
  double lf[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  for (std::size_t c = 0; c < contacts; ++c) {
    const std::size_t i = ci[c], j = cj[c];
    const double* o = out + 6 * c;
    const double f0 = o[0], f1 = o[1], f2 = o[2];
    double *Fi = force + 3 * i, *Fj = force + 3 * j;
    Fi[0] += f0, Fi[1] += f1, Fi[2] += f2;
    Fj[0] -= f0, Fj[1] -= f1, Fj[2] -= f2;
    if constexpr (L::Tangential::has_history) {
      const double ri = radius[i], rj = radius[j], t0 = o[3], t1 = o[4], t2 = o[5];
      double *Ti = torque + 3 * i, *Tj = torque + 3 * j;
      Ti[0] += ri * t0, Ti[1] += ri * t1, Ti[2] += ri * t2;
      Tj[0] += rj * t0, Tj[1] += rj * t1, Tj[2] += rj * t2;
    }
    const double* b = branch + 4 * c;
    for (int col = 0; col < 3; ++col)
      for (int r = 0; r < 3; ++r) lf[3 * col + r] += b[r] * o[col];
  }
  for (int k = 0; k < 9; ++k) s.lf[k] += lf[k];
}

template <class L>
[[gnu::flatten]] ContactResult pair_loop(const L& laws, const ContactInputs& in, Particles& p, PairList& pairs,
                                         const std::vector<Image>& wraps) {
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    p.force[i].setZero();
    p.torque[i].setZero();
  }
  PairScratch& scr = scratch();
  const ImageCode code(pairs.largest_image);
  double* shift = sized(scr.shift, 3 * code.size());
  double* xu = sized(scr.xu, 3 * n);
  image_tables(in.Lr, code, p, wraps, shift, xu);
  std::size_t released = 0;
  const std::size_t contacts = find_contacts<L>(p, pairs, code, xu, shift, scr, released);
  Sums s;
  if constexpr (L::history) release_springs(laws, pairs, scr.released.data(), released, in.dt, s);
  const Mat3& U = in.U;
  const PairFrame f{U(0, 0), U(0, 1), U(0, 2), U(1, 1), U(1, 2), U(2, 2), in.w, in.dt, in.overlap_limit};
  double* out = sized(scr.out, 6 * contacts + 6);
  contact_law_pass(laws, f, p, pairs, scr, contacts, out, s);
  scatter_pass<L>(p, scr, contacts, out, s);
  ContactResult r;
  r.lf = Eigen::Map<const Mat3>(s.lf);
  r.contacts = contacts;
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

Vec3 pair_branch(const Particles& p, const PairList& pairs, const std::vector<Image>& wraps, const Mat3& Lr,
                 std::uint32_t i, std::uint32_t q) {
  const std::uint32_t j = pairs.j[q];
  const Vec3 xu_i = p.x[i] - image_shift(Lr, wraps[i]), xu_j = p.x[j] - image_shift(Lr, wraps[j]);
  return xu_j + image_shift(Lr, to_image(pairs.image[q])) - xu_i;
}

DeepestOverlap deepest_overlap(const Particles& p, const PairList& pairs, const std::vector<Image>& wraps,
                               const Mat3& Lr) {
  DeepestOverlap d;
  for (std::uint32_t i = 0; i + 1 < pairs.first.size(); ++i)
    for (std::uint32_t q = pairs.first[i]; q < pairs.first[i + 1]; ++q) {
      const std::uint32_t j = pairs.j[q];
      const Vec3 l = pair_branch(p, pairs, wraps, Lr, i, q);
      const double delta = p.radius[i] + p.radius[j] - l.norm();
      const double ratio = delta / std::min(p.radius[i], p.radius[j]);
      if (delta > 0 && ratio > d.ratio) d = {ratio, i, j};
    }
  return d;
}

}  // namespace talus::dem
