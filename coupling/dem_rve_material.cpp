#include "coupling/dem_rve_material.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

#include "coupling/rve_state_bytes.hpp"
#include "dem/state_check.hpp"

namespace talus::coupling {

using dem::Mat3;

// ---- per-point state ----

RvePointState::RvePointState(std::shared_ptr<const PreparedPacking> packing, dem::Rve rve, double dt_dem)
    : packing_(std::move(packing)), rve_(std::move(rve)), dt_dem_(dt_dem) {}

std::unique_ptr<mpm::MaterialState> RvePointState::clone() const { return std::make_unique<RvePointState>(*this); }

bool RvePointState::copy_from(const mpm::MaterialState& other) {
  const auto* o = dynamic_cast<const RvePointState*>(&other);
  if (!o) return false;
  *this = *o;
  return true;
}

namespace {
// The per-point counters that travel with the RVE (migration, checkpoints).
struct Counters {
  double inertial_number, pressure, particle_steps;
  std::int64_t substeps, resets, reset_due;
  double contact[9], reynolds[9], scatter[9], kinetic_energy;  // the last update's StressAverage
  std::int64_t contacts;
};
}  // namespace

void RvePointState::pack(std::vector<std::byte>& out) const {
  pack_rve_state(rve_.state(), out);
  Counters c{inertial_number, pressure, particle_steps, substeps, resets, reset_due, {}, {}, {},
             average.kinetic_energy, static_cast<std::int64_t>(average.contacts)};
  Eigen::Map<Mat3>(c.contact) = average.contact;
  Eigen::Map<Mat3>(c.reynolds) = average.reynolds;
  Eigen::Map<Mat3>(c.scatter) = average.scatter;
  const auto* b = reinterpret_cast<const std::byte*>(&c);
  out.insert(out.end(), b, b + sizeof c);
}

void RvePointState::unpack(std::span<const std::byte>& in) {
  dem::Rve::State s = unpack_rve_state(in);
  check_against_packing(s);
  try {
    rve_ = dem::Rve::restore(packing_->params, s);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("RVE image: ") + e.what());
  }
  Counters c;
  if (in.size() < sizeof c) throw std::runtime_error("RVE image ends before its counters");
  std::memcpy(&c, in.data(), sizeof c);
  in = in.subspan(sizeof c);
  inertial_number = c.inertial_number, pressure = c.pressure, particle_steps = c.particle_steps;
  substeps = static_cast<int>(c.substeps);
  resets = static_cast<int>(c.resets);
  reset_due = c.reset_due != 0;
  average.contact = Eigen::Map<const Mat3>(c.contact);
  average.reynolds = Eigen::Map<const Mat3>(c.reynolds);
  average.scatter = Eigen::Map<const Mat3>(c.scatter);
  average.kinetic_energy = c.kinetic_energy;
  average.contacts = static_cast<std::size_t>(std::max<std::int64_t>(0, c.contacts));
  average.steps = static_cast<int>(c.substeps);
}

void RvePointState::check_against_packing(const dem::Rve::State& s) const {
  const dem::Particles& made = packing_->state.particles;
  if (s.particles.size() != made.size())
    throw std::runtime_error("RVE image holds " + std::to_string(s.particles.size()) +
                             " particles, the material's packing " + std::to_string(made.size()));
  // Every point's RVE is a copy of the packing (turned, sheared or re-scaled, never resized).
  for (std::size_t i = 0; i < made.size(); ++i)
    if (s.particles.radius[i] != made.radius[i] || s.particles.mass[i] != made.mass[i] ||
        s.particles.inertia[i] != made.inertia[i])
      throw std::runtime_error("RVE image: particle " + std::to_string(i) +
                               " has another radius, mass or inertia than the material's packing gives it");
  try {
    dem::check_state_values(s);
    // Substeps are at most dt_dem; shorter ones (an MPM step below dt_dem) could leave faster
    // particles, so the bound uses dt_dem / 10: a corrupt value (1e308) is still far past it, and
    // a state that fast would trip the guard in its next full substep anyway.
    dem::check_state_rates(s, 0.1 * dt_dem_);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("RVE image: ") + e.what());
  }
}

std::size_t RvePointState::memory_bytes() const { return rve_.memory_bytes(); }  // its rollback copy included

void RvePointState::mark_step_start() {
  // A reset waits for a step start, so that the step it belongs to can still be rolled back.
  if (reset_due) {
    reset_due = false;
    ++resets;
    rve_ = DemRve::thin_box_reset(*packing_, rve_);
  }
  resets_at_mark_ = resets;
  reset_due_at_mark_ = reset_due;
  rve_.mark_rollback();
}

void RvePointState::roll_back_step() {
  if (!rve_.has_rollback_mark()) return;
  rve_.rollback();
  resets = resets_at_mark_;
  reset_due = reset_due_at_mark_;
}

// ---- material ----

DemRve::DemRve(std::shared_ptr<const PreparedPacking> packing, const DemRveSettings& settings)
    : packing_(std::move(packing)), settings_(settings) {
  if (!packing_ || packing_->state.particles.size() == 0) throw std::invalid_argument("dem_rve: empty packing");
  if (!(settings_.dt_dem > 0) || !std::isfinite(settings_.dt_dem))
    throw std::invalid_argument("dem_rve: the DEM time step must be positive");
  if (!(settings_.time_scale >= 1) || !std::isfinite(settings_.time_scale))
    throw std::invalid_argument("dem_rve: time_scale must be >= 1");
  if (!(packing_->constrained_modulus > 0)) throw std::invalid_argument("dem_rve: the packing has no measured modulus");
  mean_diameter_ = packing_->mean_diameter();
}

int DemRve::substeps(double dt) const {
  const double n = std::ceil(dt / settings_.time_scale / settings_.dt_dem * (1 - 1e-12));
  if (!(n < static_cast<double>(std::numeric_limits<int>::max())))
    throw std::runtime_error("dem_rve: an MPM step of " + std::to_string(dt) + " s needs more DEM substeps than an int holds");
  return std::max(1, static_cast<int>(n));
}

mpm::Matrix3d DemRve::update(const mpm::Matrix3d& grad_v, double dt, const mpm::Matrix3d&, mpm::StateRef ref) const {
  auto& s = static_cast<RvePointState&>(*ref.object);
  const double scale = settings_.time_scale;
  const int n = substeps(dt);
  const Mat3 G = scale * grad_v;  // same strain increment G dt in dt / s of RVE time
  if (s.reset_due && !s.rve().has_rollback_mark()) {  // no solver marks steps here (tests, tools)
    s.reset_due = false;
    ++s.resets;
    s.rve() = thin_box_reset(*packing_, s.rve());
  }
  dem::StressAverage a;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    a = s.rve().advance(G, dt / scale / n, n);
  } catch (const dem::RveError& e) {
    throw std::runtime_error(std::string("its RVE stopped: ") + e.what());
  }
  stats_.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const Mat3 sigma = a.contact + a.reynolds;
  if (settings_.thin_box == DemRveSettings::ThinBox::reset) {
    // 20 % above the limit: one MPM step's strain (< 1e-2) cannot cross it.
    const dem::Mat3& L = s.rve().lattice();
    s.reset_due = std::min({L(0, 0), L(1, 1), L(2, 2)}) < 1.2 * 2.0 * s.rve().cutoff();
    stats_.resets += s.reset_due;  // (counted when due: a rolled-back step may count one twice)
  }
  s.substeps = n;
  s.particle_steps += static_cast<double>(n) * static_cast<double>(s.rve().particles().size());
  s.average = a;
  s.pressure = -sigma.trace() / 3.0;
  // Inertial number of the RVE's own flow (design.md): γ̇ = sqrt(2) |dev D|.
  const Mat3 D = 0.5 * (G + G.transpose());
  const Mat3 dev = D - D.trace() / 3.0 * Mat3::Identity();
  const double rate = std::sqrt(2.0) * dev.norm();
  // Below 1 % of the preparation pressure the RVE is a granular gas: I is not defined there.
  s.inertial_number = rate == 0.0 ? 0.0
                      : s.pressure > 0.01 * packing_->pressure
                          ? rate * mean_diameter_ * std::sqrt(packing_->solid_density / s.pressure)
                          : std::numeric_limits<double>::infinity();
  stats_.particle_steps += static_cast<double>(n) * static_cast<double>(s.rve().particles().size());
  ++stats_.updates;
  stats_.add_inertial_number(s.inertial_number);
  return sigma;
}

double DemRve::wave_speed(double density, const mpm::StateRef& ref) const {
  double M = packing_->constrained_modulus;
  const bool hertz = dem::contact::hertz_normal(dem::contact::contact_model(packing_->params.contact));
  if (ref.object && hertz && packing_->pressure > 0) {
    const double p = static_cast<const RvePointState&>(*ref.object).pressure;
    if (p > packing_->pressure) M *= std::cbrt(p / packing_->pressure);
  }
  return std::sqrt(M / density);
}

double DemRve::cost(const mpm::StateRef& ref) const {
  if (!ref.object) return 1.0;
  const auto& s = static_cast<const RvePointState&>(*ref.object);
  // Measured cost model (issue 7): (45 + 20 Z) ns per particle-step; a phenomenological point ~100 ns.
  const double per_step = static_cast<double>(s.rve().particles().size()) * (45.0 + 20.0 * s.rve().coordination());
  return std::max(1.0, std::max(1, s.substeps) * per_step / 100.0);
}

std::unique_ptr<mpm::MaterialState> DemRve::make_state() const {
  // Every point starts from a copy of the prepared packing.
  return std::make_unique<RvePointState>(packing_, dem::Rve::restore(packing_->params, packing_->state),
                                         settings_.dt_dem);
}

namespace {
// A uniformly distributed rotation from three uniform numbers (Shoemake 1992, via a unit quaternion).
Mat3 random_rotation(std::uint64_t seed) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double u1 = u(g), u2 = 2 * std::numbers::pi * u(g), u3 = 2 * std::numbers::pi * u(g);
  const Eigen::Quaterniond q(std::sqrt(u1) * std::cos(u3), std::sqrt(1 - u1) * std::sin(u2),
                             std::sqrt(1 - u1) * std::cos(u2), std::sqrt(u1) * std::sin(u3));
  return q.normalized().toRotationMatrix();
}
}  // namespace

void DemRve::init_state(mpm::StateRef ref) const {
  if (!settings_.random_rotation) return;
  // The same packing turned by a rotation of its own (the point id seeds it): the body is not one crystal.
  auto& s = static_cast<RvePointState&>(*ref.object);
  const dem::Rve::State& st = packing_->state;
  s.rve() = dem::Rve(packing_->params, st.particles, st.L, random_rotation(0x7a1c5ull ^ (ref.point_id * 0x9e3779b97f4a7c15ull)));
}

dem::Rve DemRve::thin_box_reset(const PreparedPacking& packing, const dem::Rve& thin) {
  // The prepared packing, at rest, scaled isotropically to the thin box's volume.
  const double scale = std::cbrt(thin.volume() / packing.state.L.determinant());
  dem::Particles p = packing.state.particles;
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.x[i] *= scale;
    p.v[i].setZero(), p.omega[i].setZero(), p.force[i].setZero(), p.torque[i].setZero();
  }
  return dem::Rve(packing.params, std::move(p), scale * packing.state.L);
}

std::vector<mpm::OutputField> DemRve::output_fields() const {
  return {{"porosity", 1},     {"coordination", 1}, {"inertial_number", 1}, {"rve_substeps", 1},
          {"rve_cost", 1},     {"rve_resets", 1},   {"stress_scatter", 9}};
}

void DemRve::output_values(const mpm::StateRef& ref, std::span<double> out) const {
  const auto& s = static_cast<const RvePointState&>(*ref.object);
  out[0] = s.rve().porosity();
  out[1] = s.rve().coordination();
  out[2] = s.inertial_number;
  out[3] = s.substeps;
  out[4] = s.particle_steps;
  out[5] = s.resets;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out[6 + 3 * i + j] = s.average.scatter(i, j);  // row-major, as VTK tensors
}

std::optional<mpm::Matrix3d> DemRve::initial_stress(const mpm::StateRef& ref) const {
  auto& s = static_cast<RvePointState&>(*ref.object);
  const dem::StressAverage a = s.rve().measure(Mat3::Zero());
  s.pressure = -(a.contact + a.reynolds).trace() / 3.0;
  return a.contact + a.reynolds;
}

}  // namespace talus::coupling
