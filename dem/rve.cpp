#include "dem/contact_cutoff.hpp"
#include "dem/rve.hpp"

#include "dem/rve_frame.hpp"
#include "dem/rve_state_fields.hpp"
#include "dem/state_check.hpp"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cstring>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <utility>

#include "dem/contact_forces.hpp"
#include "dem/integrator.hpp"
#include "dem/rve_guards.hpp"
#include "text/number_text.hpp"

namespace talus::dem {
namespace {

constexpr int drift_interval = 100;   // steps between removals of the fluctuation momentum
constexpr double tilt_limit = 0.6;    // re-reduce the imaging basis past this tilt (flip hysteresis)
constexpr const char* axis_name[3] = {"x", "y", "z"};

// 4 digits: enough to read a message by; a limit rounded down passes the check.
std::string number(double v) { return text::number_text(v, 4); }
std::string limit_number(double v) { return text::upper_limit_text(v, 4); }

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("Rve: " + what);
}

// The same for a literal, whose message is built only on failure: advance()
// checks its arguments at every call, and the time loop allocates nothing.
void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("Rve: ") + what);
}

template <class T>
std::size_t bytes(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}

std::size_t particle_bytes(const Particles& p) {  // the moving fields (the constants: constant_bytes)
  return bytes(p.x) + bytes(p.v) + bytes(p.omega) + bytes(p.force) + bytes(p.torque);
}

std::size_t constant_bytes(const Particles& p) {  // this copy's share of the packing's constants
  return p.radius.bytes_share() + p.mass.bytes_share() + p.inertia.bytes_share();
}

std::size_t pair_bytes(const PairList& p) {
  return bytes(p.j) + bytes(p.image) + bytes(p.spring) + bytes(p.rolling) + bytes(p.first);
}

// Welford accumulation of a 3x3 tensor over the substeps.
struct TensorStats {
  Mat3 mean = Mat3::Zero(), m2 = Mat3::Zero();
  int n = 0;
  void add(const Mat3& x) {
    ++n;
    const Mat3 d = x - mean;
    mean += d / n;
    m2 += d.cwiseProduct(x - mean);
  }
  Mat3 deviation() const { return n > 0 ? Mat3((m2 / n).cwiseSqrt()) : Mat3::Zero(); }
};

}  // namespace

struct Rve::StressSums {
  Mat3 contact = Mat3::Zero(), reynolds = Mat3::Zero();
  int added = 0;                // substeps summed (SubstepStress::last: the last one alone)
  TensorStats total;            // of σ_c + σ_R, for the scatter
  Mat3 last = Mat3::Zero();     // σ_c + σ_R of the latest step
  double kinetic_energy = 0.0;  // at the last step, J
  double largest_flow_step = 0.0;
  VelocityMoments moments;      // of the step's final velocities (half_kick), for accumulate_stress
};

Rve::Rve(RveParams params, Particles particles, const Mat3& L0, const Mat3& Q0)
    : params_(std::move(params)), particles_(std::move(particles)), kept_{.L = L0, .Q = Q0, .L0 = L0, .Q0 = Q0} {
  const ContactParams& c = params_.contact;
  model_ = contact::contact_model(c);
  require(c.kn > 0 && std::isfinite(c.kn), "contact.kn must be positive");
  require(c.kt >= 0 && std::isfinite(c.kt), "contact.kt must be >= 0");
  require(c.friction >= 0 && std::isfinite(c.friction), "contact.friction must be >= 0");
  require(c.normal_damping >= 0 && c.tangential_damping >= 0, "contact dashpots must be >= 0");
  require(params_.damping >= 0 && std::isfinite(params_.damping), "damping must be >= 0");
  require(c.rolling_friction >= 0 && std::isfinite(c.rolling_friction), "contact.rolling_friction must be >= 0");
  require(c.rolling_damping >= 0 && c.rolling_damping <= 1, "contact.rolling_damping must be in [0, 1]");
  require(params_.rotation || !contact::has_rolling(model_), "rolling resistance needs effects.rotation");
  require(params_.skin >= 0 && std::isfinite(params_.skin), "skin must be >= 0");

  Particles& p = particles_;
  const std::size_t n = p.size();
  require(n > 0, "needs at least one particle");
  require(n < std::numeric_limits<std::uint32_t>::max(), "too many particles");
  require(p.v.size() == n && p.omega.size() == n && p.force.size() == n && p.torque.size() == n &&
              p.radius.size() == n && p.mass.size() == n && p.inertia.size() == n,
          "particle fields differ in length");
  double r_min = std::numeric_limits<double>::infinity(), r_max = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    require(p.radius[i] > 0 && p.mass[i] > 0 && p.inertia[i] > 0, "radius, mass and inertia must be positive");
    require(p.x[i].allFinite() && p.v[i].allFinite() && p.omega[i].allFinite(), "non-finite particle state");
    r_min = std::min(r_min, p.radius[i]);
    r_max = std::max(r_max, p.radius[i]);
  }
  require(kept_.L.allFinite() && kept_.L(1, 0) == 0 && kept_.L(2, 0) == 0 && kept_.L(2, 1) == 0, "lattice L0 must be upper triangular");
  require(kept_.L(0, 0) > 0 && kept_.L(1, 1) > 0 && kept_.L(2, 2) > 0, "lattice L0 needs a positive diagonal");
  require(Q0.allFinite() && (Q0.transpose() * Q0 - Mat3::Identity()).cwiseAbs().maxCoeff() <= 1e-12 &&
              Q0.determinant() > 0,
          "initial frame Q0 must be a rotation (|Q0ᵀQ0 − I| <= 1e-12, det Q0 > 0)");
  r_min_ = r_min;
  skin_ = verlet_skin(params_.skin, r_min);
  rc_ = contact_cutoff(r_max, skin_);
  check_box(kept_.L);

  reduction_ = reduction_of(kept_.L);
  Lr_ = reduced_lattice(kept_.L, reduction_);
  // Bring every particle into the box (a wrap keeps the peculiar velocity).
  for (auto& x : p.x)
    for (int a = 2; a >= 0; --a) {
      const double k = std::floor((x[a] + 0.5 * Lr_(a, a)) / Lr_(a, a));
      if (k != 0) x -= k * Lr_.col(a);
    }
  wraps_.assign(n, Image::Zero());
  kept_.x_at_build = p.x;
  kept_.L_at_build = kept_.L;
  Lr_build_ = Lr_;

  // Critical step (see the header): two lightest spheres, stiffest contact.
  double m_min = std::numeric_limits<double>::infinity();
  for (double m : p.mass) m_min = std::min(m_min, m);
  m_star_min_ = 0.5 * m_min;
  delta_ref_ = 0.05 * 2.0 * r_min;
  dt_critical_ = normal_critical_step(delta_ref_);
  if (contact::has_tangential(model_) && c.kt > 0)
    dt_critical_ = std::min(dt_critical_, critical_safety * 2.0 / std::sqrt(7.0 * c.kt / m_min));
  for (double r : p.radius) solid_volume_ += 4.0 / 3.0 * std::numbers::pi * r * r * r;
}

bool Rve::box_fits(const Mat3& L) const {
  return L(0, 0) >= 2.0 * rc_ && L(1, 1) >= 2.0 * rc_ && L(2, 2) >= 2.0 * rc_;
}

void Rve::check_box(const Mat3& L) const {
  for (int a = 0; a < 3; ++a)
    if (!(L(a, a) >= 2.0 * rc_))
      throw RveError("RVE box too thin along " + std::string(axis_name[a]) + ": L" + axis_name[a] + axis_name[a] +
                     " = " + std::to_string(L(a, a)) + " m < 2 r_c = " + std::to_string(2.0 * rc_) +
                     " m (a pair could touch through two images)");
}

double Rve::critical_time_step() const { return dt_critical_; }

double Rve::normal_critical_step(double delta) const {
  const ContactParams& c = params_.contact;
  const double k = contact::normal_stiffness(model_, delta);
  const double omega_n = std::sqrt(k / m_star_min_);
  const double zeta = c.normal_damping / (2.0 * std::sqrt(k * m_star_min_));
  return critical_safety * 2.0 / omega_n * (std::sqrt(1.0 + zeta * zeta) - zeta);
}

void Rve::rebuild() {
  reduction_ = reduction_of(kept_.L);
  Lr_ = reduced_lattice(kept_.L, reduction_);
  kept_.L_at_build = kept_.L;
  Lr_build_ = Lr_;
  kept_.x_at_build = particles_.x;
  build_in_copy_ = false;
  std::fill(wraps_.begin(), wraps_.end(), Image::Zero());
  RveWorkspace& ws = workspace();
  const auto t0 = std::chrono::steady_clock::now();
  ws.search.build(particles_.x, particles_.radius, Lr_, rc_, skin_, ws.pairs);
  adopt_pairs(ws.pairs);
  search_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  built_ = true;
  ++kept_.neighbour_builds;
}

namespace {

// dst emptied with room for exactly n: no capacity slack is kept per RVE (thousands per rank).
// Called where the size changes, a neighbour rebuild (the live list) and a rollback mark (the
// copy's springs), so a reallocation is at most one an array at those, never within a substep.
template <class T>
void reserve_exact(std::vector<T>& dst, std::size_t n) {
  if (dst.capacity() != n) {
    std::vector<T> fresh;
    fresh.reserve(n);
    dst.swap(fresh);
  }
  dst.clear();
}

// The copy's spring store: contacts form between rebuilds, so it keeps room for n/16 more (one
// sixteenth of a spring's bytes) and is refit to that at the first mark after a neighbour rebuild
// (`refit`); a mark reallocates only when more contacts formed since than that room holds.
template <class T>
void reserve_copy(std::vector<T>& dst, std::size_t n, bool refit) {
  const std::size_t room = n + n / 16;
  if (dst.capacity() < n || (refit && dst.capacity() != room)) {
    std::vector<T> fresh;
    fresh.reserve(room);
    dst.swap(fresh);
  }
  dst.clear();
}

// Whether a spring holds anything, as 0 or 1 without a branch (the rollback mark asks it of every
// listed pair at every call): its bits less the signs, so ±0 is nothing and NaN something.
inline std::uint64_t held_bit(const Vec3& v) {
  std::uint64_t a, b, c;
  std::memcpy(&a, v.data(), 8), std::memcpy(&b, v.data() + 1, 8), std::memcpy(&c, v.data() + 2, 8);
  return ((a | b | c) << 1) != 0;
}
inline bool nonzero(const Vec3& v) { return held_bit(v) != 0; }
// dst = src as raw bytes when the sizes agree (a Vec3 array's assignment copies element by element).
template <class T>
void copy_values(std::vector<T>& dst, const std::vector<T>& src) {
  if (dst.size() != src.size()) dst = src;
  else if (!src.empty()) std::memcpy(static_cast<void*>(dst.data()), src.data(), src.size() * sizeof(T));
}
template <class T>
void copy_values(SharedArray<T>& dst, const SharedArray<T>& src) { dst = src; }  // a packing's constants: shared
// Whether pair q holds a spring to keep: its tangential history or, with rolling resistance, its rolling one.
bool holds_spring(const PairList& pairs, std::size_t q) {
  return nonzero(pairs.spring[q]) || (!pairs.rolling.empty() && nonzero(pairs.rolling[q]));
}

template <class T>
void assign_fitted(std::vector<T>& dst, const std::vector<T>& src) {
  reserve_exact(dst, src.size());
  dst.assign(src.begin(), src.end());
}

}  // namespace

void Rve::adopt_pairs(PairList& built) {
  // Carry the tangential (and rolling) springs over by particle pair (one image per pair).
  const bool rolls = contact::has_rolling(model_);
  if (rolls) built.rolling.assign(built.size(), Vec3::Zero());
  if (built_ && !pairs_.first.empty())
    for (std::uint32_t i = 0; i + 1 < built.first.size(); ++i)
      for (std::uint32_t q = built.first[i]; q < built.first[i + 1]; ++q)
        for (std::uint32_t o = pairs_.first[i]; o < pairs_.first[i + 1]; ++o)
          if (pairs_.j[o] == built.j[q]) {
            built.spring[q] = pairs_.spring[o];
            if (rolls) built.rolling[q] = pairs_.rolling[o];
            break;
          }
  assign_fitted(pairs_.j, built.j);
  assign_fitted(pairs_.image, built.image);
  assign_fitted(pairs_.spring, built.spring);
  if (rolls) assign_fitted(pairs_.rolling, built.rolling);
  assign_fitted(pairs_.first, built.first);
  pairs_.largest_image = built.largest_image;
}

void Rve::collect_springs(std::vector<TangentialHistory>& out, std::vector<Vec3>& rolling) const {
  const bool rolls = !pairs_.rolling.empty();
  std::size_t loaded = 0;
  for (std::uint32_t q = 0; q < pairs_.size(); ++q) loaded += holds_spring(pairs_, q) ? 1 : 0;
  reserve_exact(out, loaded);
  rolling.clear();
  if (rolls) rolling.reserve(out.capacity());
  if (pairs_.first.empty()) return;
  for (std::uint32_t i = 0; i + 1 < pairs_.first.size(); ++i)
    for (std::uint32_t q = pairs_.first[i]; q < pairs_.first[i + 1]; ++q)
      if (holds_spring(pairs_, q)) {
        out.push_back({i, pairs_.j[q], pairs_.spring[q]});
        if (rolls) rolling.push_back(pairs_.rolling[q]);
      }
}

void Rve::save_rollback_springs(bool refit) {
  // The mark of every MPM step (most of the coupled grid phase's instructions were here): the
  // bits in one branch-free pass, then the loaded values by their set bits, in list order.
  const bool rolls = !pairs_.rolling.empty();
  rollback_pairs_ = pairs_.size();
  const std::size_t words = (rollback_pairs_ + 63) / 64;
  reserve_copy(rollback_loaded_, words, refit);
  rollback_loaded_.resize(words);
  std::size_t loaded = 0;
  for (std::size_t w = 0; w < words; ++w) {
    const std::size_t q0 = 64 * w, end = std::min(rollback_pairs_, q0 + 64);
    std::uint64_t bits = 0;
    for (std::size_t q = q0; q < end; ++q) {
      std::uint64_t held = held_bit(pairs_.spring[q]);
      if (rolls) held |= held_bit(pairs_.rolling[q]);
      bits |= held << (q - q0);
    }
    rollback_loaded_[w] = bits;
    loaded += static_cast<std::size_t>(std::popcount(bits));
  }
  reserve_copy(rollback_springs_, loaded, refit);
  reserve_copy(rollback_rolling_, rolls ? loaded : 0, refit);
  rollback_springs_.resize(loaded);  // within the reserved capacity: no allocation
  rollback_rolling_.resize(rolls ? loaded : 0);
  std::size_t k = 0;
  for (std::size_t w = 0; w < words; ++w)
    for (std::uint64_t bits = rollback_loaded_[w]; bits != 0; bits &= bits - 1, ++k) {
      const std::size_t q = 64 * w + static_cast<std::size_t>(std::countr_zero(bits));
      rollback_springs_[k] = pairs_.spring[q];
      if (rolls) rollback_rolling_[k] = pairs_.rolling[q];
    }
}

void Rve::install_rollback_springs() {
  if (rollback_springs_.empty()) return;  // none loaded (or no list yet at the mark)
  if (pairs_.size() != rollback_pairs_)  // restore() rebuilt another list: a defect, not input
    throw std::logic_error("Rve: rollback: " + std::to_string(pairs_.size()) + " listed pairs, " +
                           std::to_string(rollback_pairs_) + " at the mark");
  const bool rolls = !pairs_.rolling.empty() && rollback_rolling_.size() == rollback_springs_.size();
  std::size_t k = 0;
  for (std::size_t q = 0; q < rollback_pairs_; ++q)
    if (rollback_loaded_[q / 64] >> (q % 64) & 1u) {
      pairs_.spring[q] = rollback_springs_[k];
      if (rolls) pairs_.rolling[q] = rollback_rolling_[k];
      ++k;
    }
}

bool Rve::install_springs(const std::vector<TangentialHistory>& springs, const std::vector<Vec3>& rolling) {
  bool all = true;
  const bool rolls = !pairs_.rolling.empty() && rolling.size() == springs.size();
  for (std::size_t k = 0; k < springs.size(); ++k) {
    const TangentialHistory& h = springs[k];
    bool found = false;
    for (std::uint32_t q = pairs_.first[h.i]; q < pairs_.first[h.i + 1] && !found; ++q)
      if (pairs_.j[q] == h.j) {
        pairs_.spring[q] = h.force, found = true;
        if (rolls) pairs_.rolling[q] = rolling[k];
      }
    all = all && found;
  }
  return all;
}

RveWorkspace& Rve::workspace() {
  thread_local RveWorkspace ws;
  return ws;
}

std::size_t RveWorkspace::memory_bytes() const {
  return bytes(search.ghosts.owner) + bytes(search.ghosts.image) + bytes(search.ghosts.x) +
         bytes(search.cell_start) + bytes(search.cell_items) + bytes(search.item_cell) + pair_bytes(pairs) +
         kick_scratch_bytes();
}

Mat3 Rve::deformation_gradient() const {
  const Mat3 A = kept_.Q * kept_.L * unimodular_inverse(kept_.basis);  // the starting lab basis F Q0 L0, carried along
  // A L0⁻¹ by back-substitution (L0 upper triangular): X L0 = A ⇔ L0ᵀ Xᵀ = Aᵀ; F = X Q0ᵀ.
  return kept_.L0.transpose().triangularView<Eigen::Lower>().solve(A.transpose()).transpose() * kept_.Q0.transpose();
}

bool Rve::rebase(const Mat3& grad_v, double gain) {
  require(grad_v.allFinite(), "rebase: non-finite velocity gradient");
  require(gain >= 1.0, "rebase: gain must be >= 1");
  Rebasis nb;
  if (!find_rebasis(kept_.L, gain, nb)) return false;
  take_due_copy();
  // L B = R L_new: R turns new-frame components into old-frame ones. The
  // state is frame components of lab vectors (c', Qᵀω, forces, springs):
  // rotated, and a wrap into the new box keeps c.
  const Mat3 Rt = nb.R.transpose();
  const Mat3 Lr = reduced_lattice(nb.L, reduction_of(nb.L));
  Mat3 U_new, W_new;
  frame_rates(grad_v, kept_.Q * nb.R, U_new, W_new);
  const Vec3 w_new = axial(W_new);  // ω' is relative to the frame's spin, which the new basis changes
  Particles& p = particles_;
  for (std::size_t i = 0; i < p.size(); ++i) {
    Vec3 x = Rt * p.x[i];
    p.v[i] = Rt * p.v[i];
    p.omega[i] = Rt * (p.omega[i] + kept_.frame_spin) - w_new;
    p.force[i] = Rt * p.force[i];
    p.torque[i] = Rt * p.torque[i];
    for (int a = 2; a >= 0; --a) {  // into the new box, z, y, x
      const double k = std::floor((x[a] + 0.5 * Lr(a, a)) / Lr(a, a));
      if (k != 0) x -= k * Lr.col(a);
    }
    p.x[i] = x;
  }
  for (auto& f : pairs_.spring) f = Rt * f;  // carried over by pair in rebuild()
  for (auto& m : pairs_.rolling) m = Rt * m;
  kept_.Q = kept_.Q * nb.R;
  kept_.L = nb.L;
  kept_.basis = kept_.basis * nb.B;
  set_frame_rates(grad_v);
  ++kept_.rebases;
  rebuild();
  contacts_ = count_contacts();
  return true;
}

void Rve::set_at_rest_in_lab(const Mat3& grad_v) {
  require(grad_v.allFinite(), "set_at_rest_in_lab: non-finite velocity gradient");
  take_due_copy();
  const Mat3 Gp = kept_.Q.transpose() * grad_v * kept_.Q;
  Mat3 U, W;
  frame_rates(grad_v, kept_.Q, U, W);
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    particles_.v[i] = -(Gp * particles_.x[i]);
    particles_.omega[i] = -axial(W);  // lab spin 0 in a frame that turns with W'
  }
}

bool Rve::wants_rebuild(double largest_displacement) const {
  if (!built_ || largest_tilt(Lr_) > tilt_limit) return true;
  // A pair's separation changes by at most Δx_i + Δx_j + |(Lr - Lr_build) n|:
  // the image shift moves every step even when no particle does.
  const Mat3 dL = Lr_ - Lr_build_;
  double shift = 0.0;
  for (int k = 0; k < 3; ++k) shift += pairs_.largest_image[k] * dL.col(k).norm();
  return 2.0 * largest_displacement + shift > skin_;
}

void Rve::forces(double dt, Mat3& branch_force_sum, bool stress) {
  const ContactInputs in{U_, kept_.frame_spin, Lr_, dt, overlap_limit, params_.energy_ledger, stress};
  const ContactResult r = contact_forces(model_, in, particles_, pairs_, wraps_);
  branch_force_sum = r.lf;
  contacts_ = r.contacts;
  deepest_ = r.deepest;
  overlap_excess_ = r.overlap_excess;
  if (!params_.energy_ledger) return;
  kept_.energy.stored = r.stored;
  if (dt > 0.0) {  // the work of the step at its end point: the sum telescopes to dt (P_end − P_0) / 2
    kept_.energy.imposed_work += dt * r.power;
    kept_.energy.friction += r.friction;
    kept_.energy.dashpot += r.dashpot;
    kept_.energy.rolling += r.rolling;
  }
}

std::size_t Rve::count_contacts() const {
  if (!built_) return 0;
  std::size_t count = 0;
  for (std::uint32_t i = 0; i < particles_.size(); ++i)
    for (std::uint32_t q = pairs_.first[i]; q < pairs_.first[i + 1]; ++q) {
      const Vec3 l = pair_branch(particles_, pairs_, wraps_, Lr_, i, q);
      const double reach = particles_.radius[i] + particles_.radius[pairs_.j[q]];
      if (l.squaredNorm() < reach * reach && l.squaredNorm() > 0) ++count;
    }
  return count;
}

std::size_t Rve::contact_count() const { return contacts_; }

StressAverage Rve::measure(const Mat3& grad_v) {
  require(grad_v.allFinite(), "measure: non-finite velocity gradient");
  take_due_copy();  // it sets the frame rates, the forces and may rebuild the list
  set_frame_rates(grad_v);
  double largest = 0.0;
  for (std::size_t i = 0; i < particles_.size(); ++i)
    largest = std::max(largest, (particles_.x[i] - image_shift(Lr_, wraps_[i]) - kept_.x_at_build[i]).norm());
  if (wants_rebuild(largest)) rebuild();
  Mat3 lf;
  forces(0.0, lf);
  const double V = volume();
  Mat3 reynolds = Mat3::Zero();
  double ke = 0.0;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    const Vec3& u = particles_.v[i];
    if (params_.reynolds_stress) reynolds.noalias() -= particles_.mass[i] * u * u.transpose();
    ke += 0.5 * particles_.mass[i] * u.squaredNorm();
  }
  StressAverage out;
  out.contact = kept_.Q * (lf / V) * kept_.Q.transpose();
  out.reynolds = kept_.Q * (reynolds / V) * kept_.Q.transpose();
  out.last = out.contact + out.reynolds;
  out.kinetic_energy = ke;
  out.contacts = contacts_;
  out.steps = 0;
  return out;
}

void Rve::fail(const std::string& what) {
  reset_to_rollback();
  throw RveError(what + "; RVE reset to step " + std::to_string(kept_.steps));
}

void Rve::cancelled() {
  reset_to_rollback();
  throw RveCancelled();
}

StressAverage Rve::advance(const Mat3& grad_v, double dt, int n_steps, SubstepStress which) {
  require(grad_v.allFinite(), "advance: non-finite velocity gradient");
  require(dt > 0 && std::isfinite(dt), "advance: dt must be positive");
  require(n_steps >= 0, "advance: n_steps must be >= 0");
  if (dt > dt_critical_)
    throw RveError("DEM time step " + number(dt) + " s exceeds the critical step " + limit_number(dt_critical_) +
                   " s of the stiffest contact (two-body estimate at an overlap of 5 % of the smallest diameter, x " +
                   number(critical_safety) + " for the stiffer modes of a dense packing)");
  StressAverage out;
  if (n_steps == 0) return out;
  // Marked: the mark is the rollback (one copy only), taken here if this is the first change since.
  if (marked_) take_due_copy();
  else save_rollback();
  start_forces(grad_v);
  StressSums sums;
  const std::atomic<int>* cancel = workspace().cancel;
  const KickOptions kick = kick_options();
  const FlowExponentials flow = flow_exponentials(grad_v, dt);  // exp(±G dt): grad v is constant over the call
  // A step's second half kick is left to the next step's first pass (one walk over the particles,
  // the same arithmetic), but for the last step and a drift removal; so is its stress.
  // SubstepStress::last: only the call's last step sums its stress, and a deferred kick is
  // never of the last step (nor is the kick a call settles early), so none of them sums.
  const bool every = which == SubstepStress::mean;
  DeferredKick deferred;
  deferred.with_reynolds = params_.reynolds_stress;
  deferred.with_moments = every;
  Mat3 lf_deferred;
  auto settle = [&] {  // the deferred kick on its own, before anything else may read or turn the state
    if (!deferred.due) return;
    deferred.due = false;
    const HalfKick k = half_kick(particles_, U_, kept_.frame_spin, 0.5 * dt, kick, params_.reynolds_stress);
    if (kick.ledger) kept_.energy.damping += k.damping;
    sums.moments = k.moments;
    if (every) accumulate_stress(lf_deferred, sums);
  };
  for (int step = 0; step < n_steps; ++step) {
    if (cancel && cancel->load(std::memory_order_relaxed)) cancelled();
    if (deferred.due && rebase_due()) settle();
    const FrameStep frame = frame_step(grad_v, flow, dt, step > 0);
    if (!box_fits(frame.L)) settle(), check_box(frame.L);  // throws before anything of this step changed
    const bool kicked = deferred.due;
    const Drift drift = kick_drift_wrap(particles_, wraps_, kept_.x_at_build, frame, U_, dt, kick, deferred);
    if (kicked && every) sums.moments = deferred.moments, accumulate_stress(lf_deferred, sums);  // of the last step
    if (kick.ledger) kept_.energy.damping += drift.damping, kept_.energy.imposed_work += drift.imposed;
    guard_flow_step(drift, dt);
    sums.largest_flow_step = std::max(sums.largest_flow_step, drift.flow_step);
    commit_frame(grad_v, frame, dt);
    Mat3 lf = Mat3::Zero();
    const bool summed = every || step + 1 == n_steps;  // this step's stress is read
    if (drift.intact()) {
      if (wants_rebuild(drift.largest_move)) rebuild();
      forces(dt, lf, summed);
    }
    guard_forces(drift, lf, dt);
    if (step + 1 < n_steps && kept_.steps % drift_interval != 0) {
      deferred.due = true, lf_deferred = lf;
      continue;
    }
    const HalfKick k = half_kick(particles_, U_, kept_.frame_spin, 0.5 * dt, kick, params_.reynolds_stress);
    if (kick.ledger) kept_.energy.damping += k.damping;
    sums.moments = k.moments;  // the kicked velocities' Reynolds sums and kinetic energy, from the same pass
    if (kept_.steps % drift_interval == 0) {
      const double removed = remove_drift(particles_);
      if (kick.ledger) kept_.energy.damping += removed;
      const double spin = sums.moments.spin;  // the removal leaves the spins
      if (summed) sums.moments = velocity_moments(particles_, params_.reynolds_stress);
      sums.moments.spin = spin;
    }
    if (summed) accumulate_stress(lf, sums);
  }
  out.contact = sums.contact / sums.added;  // (added = n_steps with SubstepStress::mean)
  out.reynolds = sums.reynolds / sums.added;
  out.scatter = sums.total.deviation();
  out.last = sums.last;
  out.kinetic_energy = sums.kinetic_energy;
  out.contacts = contacts_;
  out.steps = n_steps;
  out.largest_flow_step = sums.largest_flow_step;
  return out;
}

void Rve::start_forces(const Mat3& grad_v) {
  if (!built_) rebuild();
  if (kept_.steps != 0) return;
  // The first half kick needs the forces of the starting configuration (a
  // packing may start in contact); without them Verlet drops to first order.
  // dt = 0: springs act but are not incremented, so this is idempotent.
  Mat3 lf;
  set_frame_rates(grad_v);
  forces(0.0, lf);
  kept_.energy.kinetic = kept_.energy.kinetic0 = kinetic_energy();
  kept_.energy.stored0 = kept_.energy.stored;
}

double Rve::kinetic_energy() const {
  const Particles& p = particles_;
  double k = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) k += p.mass[i] * p.v[i].squaredNorm();
  return 0.5 * k + spin_energy(kept_.frame_spin);
}

bool Rve::rebase_due() {
  if (volume() != gate_volume_) gate_volume_ = volume(), gate_ = rebase_gate * std::cbrt(gate_volume_);
  return std::min({kept_.L(0, 0), kept_.L(1, 1), kept_.L(2, 2)}) < gate_;
}

FrameStep Rve::frame_step(const Mat3& grad_v, const FlowExponentials& flow, double dt, bool rates_known) {
  // Frame: G' = Qᵀ G Q = U' + W'; the lattice follows U', the frame W'.
  const Vec3 w_before = kept_.frame_spin;
  Mat3 W = rates_known ? W_ : set_frame_rates(grad_v);
  // A new grad v (between advance() calls) keeps the spins relative to the frame (design.md):
  // the lab spins change with w', work the continuum does on the grains.
  if (kept_.frame_spin_known && kept_.frame_spin != w_before) kept_.energy.imposed_work += spin_energy(kept_.frame_spin) - spin_energy(w_before);
  kept_.frame_spin_known = true;
  // A thin box (e.g. lower-triangle shear, which the flip cannot reduce):
  // re-express the RVE in a reduced basis before the step. Upper shear keeps
  // min L_ii = V^(1/3) and never gets here.
  if (rebase_due() && rebase(grad_v)) W = set_frame_rates(grad_v);
  return step_frame(grad_v, flow, kept_.Q, kept_.L, U_, W, reduction_, dt);
}

KickOptions Rve::kick_options() const {
  return {params_.damping, params_.damping_reference == DampingReference::rest, params_.rotation,
          params_.energy_ledger};
}

void Rve::guard_flow_step(const Drift& d, double dt) {
  const std::string trouble = flow_step_failure(d, dt, flow_step_limit * r_min_, flow_step_limit, kept_.steps + 1);
  if (!trouble.empty()) fail(trouble);
}

void Rve::commit_frame(const Mat3& grad_v, const FrameStep& f, double dt) {
  kept_.L = f.L;
  Lr_ = f.Lr;
  kept_.Q = f.Q;
  // Round-off makes the product drift from orthonormal (7e-11 after 2e6
  // steps, measured); one Newton-Schulz step Q (3I − QᵀQ)/2 every 100 steps
  // squares the error. W = 0 skips it: Q stays exactly what it was.
  const bool reorthonormalize = (kept_.steps + 1) % drift_interval == 0 && !f.W.isZero(0.0);
  if (reorthonormalize) kept_.Q = 0.5 * kept_.Q * (3.0 * Mat3::Identity() - kept_.Q.transpose() * kept_.Q);
  kept_.time += dt;
  ++kept_.steps;
  // The rates of the frame the forces are evaluated in: frame_step's for f.Q, unless Q was just corrected.
  if (reorthonormalize) set_frame_rates(grad_v);
  else U_ = f.U1, W_ = f.W1, kept_.frame_spin = f.w1;
}

double Rve::spin_energy(const Vec3& w) const {
  const Particles& p = particles_;
  double k = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) k += p.inertia[i] * (p.omega[i] + w).squaredNorm();
  return 0.5 * k;
}

Mat3 Rve::set_frame_rates(const Mat3& grad_v) {
  frame_rates(grad_v, kept_.Q, U_, W_);
  kept_.frame_spin = axial(W_);
  return W_;
}

void Rve::guard_forces(const Drift& d, const Mat3& lf, double dt) {
  std::string trouble = state_failure(d, lf, kept_.steps);
  if (trouble.empty() && overlap_excess_ > 0)  // the pair named by a scan, only now
    trouble = overlap_failure(deepest_overlap(particles_, pairs_, wraps_, Lr_), overlap_limit, kept_.steps);
  if (trouble.empty()) trouble = porosity_failure(volume(), solid_volume_, kept_.steps);
  // A Hertz contact stiffens with overlap: past the δ of the start-up check
  // the step may no longer be stable for it (a hard collision would gain energy).
  if (trouble.empty() && deepest_ > delta_ref_)
    trouble = hertz_step_failure(dt, deepest_, normal_critical_step(deepest_), kept_.steps);
  if (!trouble.empty()) fail(trouble);
}

void Rve::accumulate_stress(const Mat3& lf, StressSums& sums) {
  const double ke = sums.moments.kinetic;
  const Mat3 reynolds = -sums.moments.matrix();  // σ_R V = −Σ m c' c'ᵀ
  // Stress of this step, in the lab frame (paper Eqs. 20-21).
  const double V = volume();
  const Mat3 sc = kept_.Q * (lf / V) * kept_.Q.transpose();
  const Mat3 sr = kept_.Q * (reynolds / V) * kept_.Q.transpose();
  sums.contact += sc;
  sums.reynolds += sr;
  ++sums.added;
  sums.total.add(sc + sr);
  sums.last = sc + sr;
  sums.kinetic_energy = ke;
  if (params_.energy_ledger) kept_.energy.kinetic = ke + 0.5 * sums.moments.spin;  // the kick's pass summed the spins
}

double Rve::porosity() const {
  return 1.0 - solid_volume_ / volume();
}

double Rve::coordination() const {
  return particles_.size() > 0 ? 2.0 * static_cast<double>(contacts_) / static_cast<double>(particles_.size()) : 0.0;
}

Rve::MemoryParts Rve::memory_parts() const {
  MemoryParts m;
  m.particles = particle_bytes(particles_);
  m.constants = constant_bytes(particles_);
  m.constants_whole = particles_.radius.capacity_bytes() + particles_.mass.capacity_bytes() +
                      particles_.inertia.capacity_bytes();
  m.build = bytes(kept_.x_at_build) + bytes(wraps_);
  m.pairs = bytes(pairs_.j) + bytes(pairs_.image) + bytes(pairs_.first);
  m.springs = bytes(pairs_.spring) + bytes(pairs_.rolling);
  m.rollback_particles = particle_bytes(rollback_.particles);
  m.rollback_build = bytes(rollback_.x_at_build);
  m.rollback_springs = bytes(rollback_.history) + bytes(rollback_.rolling) + bytes(rollback_loaded_) +
                       bytes(rollback_springs_) + bytes(rollback_rolling_);
  m.other = params_.contact.normal.capacity() + params_.contact.tangential.capacity();
  return m;
}

std::size_t Rve::memory_bytes() const {
  const MemoryParts m = memory_parts();
  return m.particles + m.constants + m.build + m.pairs + m.springs + m.rollback_particles + m.rollback_build +
         m.rollback_springs + m.other;
}

void Rve::save_state(State& s) const {
  s.particles = particles_;
  save_lattice_and_counters(s);
}

void Rve::save_lattice_and_counters(State& s) const {
  static_cast<LatticeAndCounters&>(s) = kept_;  // every field the RVE keeps as stored, at once
  collect_springs(s.history, s.rolling);
}

void Rve::save_rollback() {
  // Everything of save_state() but the constant fields (radius, mass, inertia).
  State& s = rollback_;
  for_each_field(particle_fields, [&](const auto& field) {
    if (!field.info.constant) copy_values(field.get(s.particles), field.get(particles_));
  });
  const bool rebuilt = s.neighbour_builds != kept_.neighbour_builds;  // since the last mark
  // The build positions as raw bytes, and only when a rebuild changed them since the last copy
  // (a vector assignment copies element by element); the other fields as one struct.
  std::vector<Vec3> live = std::move(kept_.x_at_build), copy = std::move(s.x_at_build);
  static_cast<LatticeAndCounters&>(s) = kept_;
  kept_.x_at_build = std::move(live);
  if (!build_in_copy_) copy_values(copy, kept_.x_at_build);
  s.x_at_build = std::move(copy);
  build_in_copy_ = true;
  save_rollback_springs(rebuilt);  // by pair-list place, not as s.history (which stays empty)
}

void Rve::reset_to_rollback() {
  if (copy_due_) return;  // nothing changed since the mark: the live state is it
  State s = std::move(rollback_);
  for_each_field(particle_fields, [&](const auto& field) {
    if (field.info.constant) field.get(s.particles) = field.get(particles_);
  });
  const bool marked = marked_;
  const double searched = search_seconds_;  // a diagnostic of this object, not of the state
  std::vector<std::uint64_t> loaded = std::move(rollback_loaded_);
  std::vector<Vec3> springs = std::move(rollback_springs_), rolling = std::move(rollback_rolling_);
  const std::size_t listed = rollback_pairs_;
  *this = restore(params_, s);  // rebuilds the mark's pair list from x_at_build, springs unloaded
  rollback_loaded_ = std::move(loaded), rollback_springs_ = std::move(springs), rollback_rolling_ = std::move(rolling);
  rollback_pairs_ = listed;
  install_rollback_springs();
  search_seconds_ = searched;
  for_each_field(particle_fields, [&](const auto& field) {  // constant: not kept twice
    if (field.info.constant) std::remove_reference_t<decltype(field.get(s.particles))>().swap(field.get(s.particles));
  });
  rollback_ = std::move(s);
  build_in_copy_ = true;  // the live build positions are the copy's
  marked_ = marked;
}

void Rve::mark_rollback() {
  // Lazily (the header): the grid phase then walks no RVE state, and advance() reads it once.
  marked_ = true;
  copy_due_ = true;
}

void Rve::take_due_copy() {
  if (!copy_due_) return;
  save_rollback();
  copy_due_ = false;
}

void Rve::rollback() {
  if (!marked_) throw std::logic_error("Rve::rollback() without mark_rollback()");
  reset_to_rollback();
}

Rve::State Rve::state() const {
  State s;
  save_state(s);
  return s;
}

void Rve::compute_wraps() {
  // x = (trajectory since the build) + Lr w, the trajectory within skin/2 of
  // x_at_build: back-substitution with rounding recovers w exactly.
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    Vec3 d = particles_.x[i] - kept_.x_at_build[i];
    Image w;
    for (int a = 2; a >= 0; --a) {
      w[a] = static_cast<int>(std::lround(d[a] / Lr_(a, a)));
      d -= w[a] * Lr_.col(a);
    }
    wraps_[i] = w;
  }
}

Rve Rve::restore(RveParams params, const State& s) {
  // A checkpoint is outside input: check every invariant the RVE relies on, so
  // a corrupt one gives a message rather than garbage physics. The fields'
  // own invariants are the table's (rve_state_fields.hpp, state_check.cpp).
  const Particles& p = s.particles;
  const std::size_t n = p.size();
  check_state_fields(s, StateNames::api, true, "Rve: restore: ");
  // Rolling springs: one per history entry with rolling resistance, none without.
  const bool rolls = params.contact.rolling != "none";
  require(s.rolling.size() == (rolls ? s.history.size() : 0),
          "restore: " + std::to_string(s.rolling.size()) + " rolling springs for " + std::to_string(s.history.size()) +
              " history entries (contact.rolling = " + params.contact.rolling + ")");
  // Inside the box of L (a wrap may land within round-off of a face).
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a)
      require(std::abs(p.x[i][a]) <= 0.5 * s.L(a, a) * (1.0 + 1e-9),
              "restore: particle " + std::to_string(i) + " lies outside the box along " + axis_name[a]);

  Rve r(std::move(params), s.particles, s.L, s.Q0);
  r.particles_ = s.particles;  // exactly as saved (the constructor may have re-wrapped round-off)
  r.kept_ = s;                 // and every field the RVE keeps as stored
  // The neighbour list is rebuilt as it was built: from x_at_build and L_at_build.
  r.kept_.L = s.L_at_build;
  r.particles_.x = s.x_at_build;
  r.rebuild();
  r.kept_.neighbour_builds = s.neighbour_builds;  // (rebuild() counted one)
  r.particles_.x = s.particles.x;
  r.kept_.L = s.L;
  r.Lr_ = reduced_lattice(r.kept_.L, r.reduction_);
  r.compute_wraps();
  // advance() rebuilds once a particle has moved skin/2 since the build, so a
  // saved state lies within skin/2 of its x_at_build (modulo wraps).
  for (std::size_t i = 0; i < n; ++i)
    require((r.particles_.x[i] - image_shift(r.Lr_, r.wraps_[i]) - r.kept_.x_at_build[i]).norm() <= 0.5 * r.skin_ * (1.0 + 1e-6),
            "restore: particle " + std::to_string(i) + " is farther than skin/2 from its x_at_build "
            "(x_at_build does not belong to this state)");
  if (!r.install_springs(s.history, s.rolling))
    for (const auto& h : s.history) {
      bool found = false;
      for (std::uint32_t q = r.pairs_.first[h.i]; q < r.pairs_.first[h.i + 1]; ++q) found = found || r.pairs_.j[q] == h.j;
      require(found, "restore: history pair (" + std::to_string(h.i) + ", " + std::to_string(h.j) +
                         ") is not a neighbour at the saved build");
    }
  r.contacts_ = r.count_contacts();
  return r;
}

}  // namespace talus::dem
