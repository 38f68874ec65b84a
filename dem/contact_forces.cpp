#include "dem/contact_forces.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>

#include "dem/isa_dispatch.hpp"
#include "dem/lattice.hpp"
#include "dem/raw_arrays.hpp"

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

// Contacts are handled in blocks of this many: a block's gathered inputs and
// per-contact outputs (LawBlock: 41 kB, of which a law set without the ledger
// touches 32 kB, each loop a few of them) stay in L1 between its passes.
constexpr std::size_t kBlock = 128;

// One block of contacts, structure of arrays: what pass 2 gathers (from the
// particles and the springs) and what its law loop writes for the scatter.
struct alignas(64) LawBlock {
  double ri[kBlock], rj[kBlock];  // radii, m
  double dv[3][kBlock];           // v_j − v_i, m/s
  double w[3][kBlock];            // r_i ω'_i + r_j ω'_j, m/s (with rotation)
  double spring[3][kBlock];       // the pair's spring in, its next value out, N
  double f[3][kBlock];            // force on i from j, N
  double t[3][kBlock];            // n × f_t (torque per unit radius), N
  double delta[kBlock], excess[kBlock];  // overlap, and its excess over the guard's limit, m
  double n[3][kBlock], fn[kBlock];       // unit normal, normal force, N
  double vt[3][kBlock];                  // tangential velocity of j's contact point relative to i's, m/s
  double rotated[3][kBlock];             // the spring rotated onto the current tangent plane, N
  // The energy ledger's terms per contact (ContactInputs::ledger only), J; W for power; U' l, m/s.
  double stored[kBlock], power_t[kBlock], power_n[kBlock], dashpot_t[kBlock], dashpot_n[kBlock], friction[kBlock];
  double ul[3][kBlock];
};

// Scratch of one force call, shared by the RVEs of a thread (nothing of it
// outlives the call): grown once, then reused without allocation.
struct PairScratch {
  std::vector<double> xu;                 // 3 per particle: x − Lr wraps, the trajectory since the build, m
  std::vector<double> shift;              // 3 per image code: Lr n of this call, m
  std::vector<std::uint32_t> pair, i, j;  // per contact (in pair order): its pair q and particles
  std::vector<double> l[4];               // per contact: l (from i to j through the image), |l|²
  std::vector<std::uint32_t> released;    // open pairs whose springs are loaded
  LawBlock block;
};
PairScratch& scratch() {
  thread_local PairScratch s;
  return s;
}

// Lr n of every image code, and every particle's x − Lr wraps: the branch vector of a
// pair is then xu_j + Lr n − xu_i, with no per-pair wrap arithmetic or conversion.
void image_tables(const Mat3& Lr, const ImageCode& code, const Particles& p, const std::vector<Image>& wraps,
                  double* shift, double* xu) {
  const Image& m = code.half_widths();
  for (int a = -m[0]; a <= m[0]; ++a)
    for (int b = -m[1]; b <= m[1]; ++b)
      for (int c = -m[2]; c <= m[2]; ++c) {
        const Image n(a, b, c);
        const Vec3 s = image_shift(Lr, n);
        double* out = shift + 3 * code(n);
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
std::size_t find_contacts(const Particles& p, const PairList& pairs, const double* __restrict xu,
                          const double* __restrict shift, PairScratch& s, std::size_t& released) {
  const std::size_t n = p.size(), np = pairs.size() + 1;
  std::uint32_t* __restrict cq = sized(s.pair, np);
  std::uint32_t* __restrict ci = sized(s.i, np);
  std::uint32_t* __restrict cj = sized(s.j, np);
  double* __restrict lx = sized(s.l[0], np);
  double* __restrict ly = sized(s.l[1], np);
  double* __restrict lz = sized(s.l[2], np);
  double* __restrict ld2 = sized(s.l[3], np);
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
      const double* sh = shift + 3 * image[q];
      const double l0 = xu[3 * j] + sh[0] - x0, l1 = xu[3 * j + 1] + sh[1] - x1, l2 = xu[3 * j + 2] + sh[2] - x2;
      const double d2 = l0 * l0 + l1 * l1 + l2 * l2, reach = ri + radius[j];
      // A NaN goes on as a contact, into lf, for the guards.
      const bool touches = !(d2 >= reach * reach) & (d2 != 0.0);
      cq[c] = q, ci[c] = i, cj[c] = j;
      lx[c] = l0, ly[c] = l1, lz[c] = l2, ld2[c] = d2;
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

// The contacts [c0, c0 + nb) of a block: pass 2a gathers each one's radii,
// relative velocity, spins and spring into the block's arrays.
template <class L>
void gather_block(const Particles& p, const PairList& pairs, const PairScratch& scr, std::size_t c0, std::size_t nb,
                  LawBlock& b) {
  const double* __restrict v = raw(p.v);
  const double* __restrict omega = raw(p.omega);
  const double* __restrict radius = p.radius.data();
  const double* __restrict springs = raw(pairs.spring);
  const std::uint32_t *ci = scr.i.data() + c0, *cj = scr.j.data() + c0, *cq = scr.pair.data() + c0;
  for (std::size_t k = 0; k < nb; ++k) {
    const std::uint32_t i = ci[k], j = cj[k];
    const double ri = radius[i], rj = radius[j];
    b.ri[k] = ri, b.rj[k] = rj;
    for (int a = 0; a < 3; ++a) b.dv[a][k] = v[3 * j + a] - v[3 * i + a];
    if constexpr (L::rotation)
      for (int a = 0; a < 3; ++a) b.w[a][k] = ri * omega[3 * i + a] + rj * omega[3 * j + a];
    if constexpr (L::Tangential::has_history)
      for (int a = 0; a < 3; ++a) b.spring[a][k] = springs[3 * cq[k] + a];
  }
}

// Pass 2b: the laws over a block's contacts (l the branch vector from i to j
// through its image, 0 < |l|² = d2 < (r_i + r_j)²), one contact per SIMD lane:
// no branch, no gather, no store but the block's arrays (the law set is the
// template's, the cap and the new contact are selects). Two loops, the normal
// then the tangential part: each has one sqrt → division chain, short enough for
// the core to overlap many contacts (one loop held about one contact's chain).
// Sums and maxima over the contacts are left to the scatter, in contact order: a
// reduction here would keep GCC from vectorising (it may not reorder additions).
template <class L>
void normal_block(const L& laws, const PairFrame& f, const double* __restrict lx, const double* __restrict ly,
                  const double* __restrict lz, const double* __restrict ld2, std::size_t nb, LawBlock& b) {
  const auto normal = laws.normal;
  const auto dashpot = laws.dashpot;
  const double limit = f.limit, u00 = f.u00, u01 = f.u01, u02 = f.u02, u11 = f.u11, u12 = f.u12, u22 = f.u22;
  for (std::size_t k = 0; k < nb; ++k) {
    const double l0 = lx[k], l1 = ly[k], l2 = lz[k], d2 = ld2[k];
    const double ri = b.ri[k], rj = b.rj[k], reach = ri + rj;
    const double dist = std::sqrt(d2), inv = 1.0 / dist;
    const double n0 = l0 * inv, n1 = l1 * inv, n2 = l2 * inv;  // from i to j
    const double delta = reach - dist;
    b.delta[k] = delta;
    b.excess[k] = delta - limit * std::min(ri, rj);
    // Velocity of j's contact point relative to i's in the frame: the image
    // carries c_j, the mean flow adds U' l, the spins are relative to the frame
    // (the state ω' = Qᵀω − w'), so a pair turning rigidly with the frame does not slip.
    const double ul0 = u00 * l0 + u01 * l1 + u02 * l2, ul1 = u11 * l1 + u12 * l2, ul2 = u22 * l2;
    double v0 = b.dv[0][k] + ul0, v1 = b.dv[1][k] + ul1, v2 = b.dv[2][k] + ul2;
    if constexpr (L::rotation) {
      const double a0 = b.w[0][k], a1 = b.w[1][k], a2 = b.w[2][k];
      v0 -= a1 * n2 - a2 * n1, v1 -= a2 * n0 - a0 * n2, v2 -= a0 * n1 - a1 * n0;
    }
    const double vn = v0 * n0 + v1 * n1 + v2 * n2;
    const double fel = normal.force(delta);
    double fn = fel;
    if constexpr (L::Dashpot::active) fn = std::max(0.0, fel + dashpot.force(vn));  // no attraction
    b.f[0][k] = -fn * n0, b.f[1][k] = -fn * n1, b.f[2][k] = -fn * n2;  // force on i from j
    b.n[0][k] = n0, b.n[1][k] = n1, b.n[2][k] = n2, b.fn[k] = fn;
    if constexpr (L::Tangential::has_history)
      b.vt[0][k] = v0 - vn * n0, b.vt[1][k] = v1 - vn * n1, b.vt[2][k] = v2 - vn * n2;
    if constexpr (L::ledger) {
      b.ul[0][k] = ul0, b.ul[1][k] = ul1, b.ul[2][k] = ul2;
      if constexpr (L::Dashpot::active) b.dashpot_n[k] = f.dt * (fn - fel) * -vn;
      if constexpr (!L::Tangential::has_history) b.stored[k] = normal.energy(delta);
    }
  }
}

template <class L>
void tangential_block(const L& laws, const PairFrame& f, std::size_t nb, LawBlock& b) {
  const auto normal = laws.normal;
  const auto tangential = laws.tangential;
  const double dt = f.dt, w0 = f.w[0], w1 = f.w[1], w2 = f.w[2];
  for (std::size_t k = 0; k < nb; ++k) {  // the old spring onto the new tangent plane
    const Vec3 r = contact::rotate_onto_plane(Vec3(b.spring[0][k], b.spring[1][k], b.spring[2][k]),
                                              Vec3(b.n[0][k], b.n[1][k], b.n[2][k]));
    b.rotated[0][k] = r[0], b.rotated[1][k] = r[1], b.rotated[2][k] = r[2];
  }
  for (std::size_t k = 0; k < nb; ++k) {
    const Vec3 nrm(b.n[0][k], b.n[1][k], b.n[2][k]), vt(b.vt[0][k], b.vt[1][k], b.vt[2][k]);
    const Vec3 spring(b.spring[0][k], b.spring[1][k], b.spring[2][k]);
    Vec3 next;
    const Vec3 ft =
        tangential.capped_force(Vec3(b.rotated[0][k], b.rotated[1][k], b.rotated[2][k]), next, vt, b.fn[k], dt);
    b.spring[0][k] = next[0], b.spring[1][k] = next[1], b.spring[2][k] = next[2];
    b.f[0][k] += ft[0], b.f[1][k] += ft[1], b.f[2][k] += ft[2];
    const Vec3 tq = cross3(nrm, ft);
    b.t[0][k] = tq[0], b.t[1][k] = tq[1], b.t[2][k] = tq[2];
    if constexpr (L::ledger) {
      const double spring_before = tangential.energy(spring);
      const double spring_after = tangential.energy(next);
      b.stored[k] = normal.energy(b.delta[k]) + spring_after;
      // Work of the tangential force on the slip over the step (trapezoid, as the
      // Verlet kicks: exactly the spring's gain while sticking); what the spring
      // did not store went to the dashpot (γ_t |v_t|² dt, at most the work) and to friction.
      const double work_t = 0.5 * dt * dot3(Vec3(spring[0] + ft[0], spring[1] + ft[1], spring[2] + ft[2]), vt);
      const double into_dashpot_t = std::min(dt * tangential.gamma_t * dot3(vt, vt), std::max(0.0, work_t));
      b.dashpot_t[k] = into_dashpot_t;
      b.friction[k] = work_t - (spring_after - spring_before) - into_dashpot_t;
      b.power_t[k] = (b.ri[k] + b.rj[k]) * (w0 * tq[0] + w1 * tq[1] + w2 * tq[2]);
    }
  }
}

template <class L>
void law_block(const L& laws, const PairFrame& f, const double* lx, const double* ly, const double* lz,
               const double* ld2, std::size_t nb, LawBlock& b) {
  normal_block(laws, f, lx, ly, lz, ld2, nb, b);
  if constexpr (L::Tangential::has_history) tangential_block(laws, f, nb, b);
  if constexpr (L::ledger)  // the power of the whole contact force on the mean flow's U' l
    for (std::size_t k = 0; k < nb; ++k)
      b.power_n[k] = b.f[0][k] * b.ul[0][k] + b.f[1][k] * b.ul[1][k] + b.f[2][k] * b.ul[2][k];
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

// Pass 2c: a block's springs back to their pairs (not in a measurement, dt = 0),
// then its rolling torques (a scalar loop: an effect of few scenes).
template <class L>
void store_block(const L& laws, Particles& p, PairList& pairs, const PairScratch& scr, std::size_t c0,
                 std::size_t nb, double dt, const LawBlock& b, Sums& s) {
  const std::uint32_t* cq = scr.pair.data() + c0;
  if constexpr (L::Tangential::has_history) {
    double* __restrict springs = raw(pairs.spring);
    if (dt > 0.0)
      for (std::size_t k = 0; k < nb; ++k)
        for (int a = 0; a < 3; ++a) springs[3 * cq[k] + a] = b.spring[a][k];
  }
  if constexpr (L::Rolling::active) {
    const std::uint32_t *ci = scr.i.data() + c0, *cj = scr.j.data() + c0;
    for (std::size_t k = 0; k < nb; ++k)
      rolling_pair(laws, p, ci[k], cj[k], Vec3(b.n[0][k], b.n[1][k], b.n[2][k]), b.delta[k], b.fn[k], dt,
                   pairs.rolling[cq[k]], s);
  }
}

// Pass 3: a block's forces and torques onto their particles (in contact order,
// as a running sum would add them), Σ l fᵀ (`Stress`), the deepest overlap and the ledger's sums.
template <class L, bool Stress>
void scatter_block(Particles& p, const PairScratch& scr, std::size_t c0, std::size_t nb, const LawBlock& b,
                   double* __restrict lf, Sums& s) {
  double* __restrict force = raw(p.force);
  double* __restrict torque = raw(p.torque);
  const std::uint32_t *ci = scr.i.data() + c0, *cj = scr.j.data() + c0;
  const double *lx = scr.l[0].data() + c0, *ly = scr.l[1].data() + c0, *lz = scr.l[2].data() + c0;
  double deepest = s.deepest, excess = s.excess;
  for (std::size_t k = 0; k < nb; ++k) {
    const std::size_t i = ci[k], j = cj[k];
    const double f0 = b.f[0][k], f1 = b.f[1][k], f2 = b.f[2][k];
    double *Fi = force + 3 * i, *Fj = force + 3 * j;
    Fi[0] += f0, Fi[1] += f1, Fi[2] += f2;
    Fj[0] -= f0, Fj[1] -= f1, Fj[2] -= f2;
    if constexpr (L::Tangential::has_history) {
      const double ri = b.ri[k], rj = b.rj[k], t0 = b.t[0][k], t1 = b.t[1][k], t2 = b.t[2][k];
      double *Ti = torque + 3 * i, *Tj = torque + 3 * j;
      Ti[0] += ri * t0, Ti[1] += ri * t1, Ti[2] += ri * t2;
      Tj[0] += rj * t0, Tj[1] += rj * t1, Tj[2] += rj * t2;
    }
    if constexpr (Stress) {
      const double l[3] = {lx[k], ly[k], lz[k]}, o[3] = {f0, f1, f2};
      for (int col = 0; col < 3; ++col)
        for (int r = 0; r < 3; ++r) lf[3 * col + r] += l[r] * o[col];
    }
    deepest = std::max(deepest, b.delta[k]);
    excess = std::max(excess, b.excess[k]);
    if constexpr (L::ledger) {  // the terms in the order the laws book them
      s.stored += b.stored[k];
      if constexpr (L::Tangential::has_history)
        s.dashpot += b.dashpot_t[k], s.friction += b.friction[k], s.power += b.power_t[k];
      if constexpr (L::Dashpot::active) s.dashpot += b.dashpot_n[k];
      s.power += b.power_n[k];
    }
  }
  s.deepest = deepest, s.excess = excess;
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
  const std::size_t contacts = isa::dispatch([&] { return find_contacts<L>(p, pairs, xu, shift, scr, released); });
  Sums s;
  if constexpr (L::history) release_springs(laws, pairs, scr.released.data(), released, in.dt, s);
  const Mat3& U = in.U;
  const PairFrame f{U(0, 0), U(0, 1), U(0, 2), U(1, 1), U(1, 2), U(2, 2), in.w, in.dt, in.overlap_limit};
  double lf[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  LawBlock& b = scr.block;
  isa::dispatch([&] {  // the passes at the CPU's vector width
    for (std::size_t c0 = 0; c0 < contacts; c0 += kBlock) {
      const std::size_t nb = std::min(kBlock, contacts - c0);
      gather_block<L>(p, pairs, scr, c0, nb, b);
      const double *lx = scr.l[0].data() + c0, *ly = scr.l[1].data() + c0, *lz = scr.l[2].data() + c0;
      law_block(laws, f, lx, ly, lz, scr.l[3].data() + c0, nb, b);
      store_block(laws, p, pairs, scr, c0, nb, in.dt, b, s);
      if (in.stress) scatter_block<L, true>(p, scr, c0, nb, b, lf, s);  // a choice per call, not per pair
      else scatter_block<L, false>(p, scr, c0, nb, b, lf, s);
    }
  });
  for (int k = 0; k < 9; ++k) s.lf[k] += lf[k];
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
  return xu_j + image_shift(Lr, pairs.image_of(q)) - xu_i;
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
