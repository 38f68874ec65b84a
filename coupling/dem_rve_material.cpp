#include "coupling/dem_rve_material.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

#include "coupling/rve_preparation.hpp"
#include "coupling/rve_state_bytes.hpp"
#include "scene/number_text.hpp"
#include "dem/state_check.hpp"
#include "scene/number_text.hpp"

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
  // RvePointState::run
  std::uint64_t updates, without_pressure;
  double largest_inertial_number, largest_physical;
  double histogram[RveStatistics::kBins], physical_histogram[RveStatistics::kBins];
};
// The point's sleep (materials[].rve.sleep), after the counters: an image without it (written
// before sleep existed) is of a point that never slept.
struct SleepRecord {
  std::int64_t asleep;
  double strain, skipped_time, unbalanced_force, kinetic_ratio;
  std::uint64_t slept_updates, sleeps;
  double particle_steps_saved, strain_increment;
};
}  // namespace

void RvePointState::pack(std::vector<std::byte>& out) const {
  pack_rve_state(rve_.state(), out);
  Counters c{inertial_number, pressure, particle_steps, substeps, resets, reset_due, {}, {}, {},
             average.kinetic_energy, static_cast<std::int64_t>(average.contacts)};
  c.updates = run.updates, c.without_pressure = run.without_pressure;
  c.largest_inertial_number = run.largest_inertial_number, c.largest_physical = run.largest_physical;
  std::copy(run.histogram.begin(), run.histogram.end(), c.histogram);
  std::copy(run.physical_histogram.begin(), run.physical_histogram.end(), c.physical_histogram);
  Eigen::Map<Mat3>(c.contact) = average.contact;
  Eigen::Map<Mat3>(c.reynolds) = average.reynolds;
  Eigen::Map<Mat3>(c.scatter) = average.scatter;
  const auto* b = reinterpret_cast<const std::byte*>(&c);
  out.insert(out.end(), b, b + sizeof c);
  const SleepRecord r{sleep.asleep, sleep.strain, sleep.skipped_time, unbalanced_force, kinetic_ratio,
                      run.slept_updates, run.sleeps, run.particle_steps_saved, strain_increment};
  const auto* rb = reinterpret_cast<const std::byte*>(&r);
  out.insert(out.end(), rb, rb + sizeof r);
}

void RvePointState::unpack(std::span<const std::byte>& in) {
  dem::Rve::State s = unpack_rve_state(in);
  check_against_packing(s);
  s.particles.share_constants(packing_->state.particles);  // equal (just checked): held once per packing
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
  run = RveStatistics{};
  run.updates = c.updates, run.without_pressure = c.without_pressure;
  run.largest_inertial_number = c.largest_inertial_number, run.largest_physical = c.largest_physical;
  std::copy(c.histogram, c.histogram + RveStatistics::kBins, run.histogram.begin());
  std::copy(c.physical_histogram, c.physical_histogram + RveStatistics::kBins, run.physical_histogram.begin());
  auto is_count = [](double h) { return h >= 0 && h == std::floor(h) && h <= 9.0e15; };
  const bool counts = std::isfinite(run.largest_inertial_number) && run.largest_inertial_number >= 0 &&
                      std::isfinite(run.largest_physical) && run.largest_physical >= 0 &&
                      std::all_of(run.histogram.begin(), run.histogram.end(), is_count) &&
                      std::all_of(run.physical_histogram.begin(), run.physical_histogram.end(), is_count);
  if (!counts) throw std::runtime_error("RVE image: its inertial-number statistics are not counts of updates");
  unpack_sleep(in);
}

void RvePointState::unpack_sleep(std::span<const std::byte>& in) {
  sleep = SleepState{};
  unbalanced_force = kinetic_ratio = strain_increment = 0.0;
  if (in.empty()) return;  // an image from before sleep existed
  SleepRecord r;
  if (in.size() < sizeof r) throw std::runtime_error("RVE image ends inside its sleep record");
  std::memcpy(&r, in.data(), sizeof r);
  in = in.subspan(sizeof r);
  auto amount = [](double v) { return std::isfinite(v) && v >= 0; };
  if ((r.asleep != 0 && r.asleep != 1) || !amount(r.strain) || !amount(r.skipped_time) ||
      !amount(r.particle_steps_saved) || !amount(r.strain_increment) || !(r.unbalanced_force >= 0) ||
      !(std::isnan(r.kinetic_ratio) || r.kinetic_ratio >= 0) ||
      r.slept_updates > run.updates || r.sleeps > run.updates)
    throw std::runtime_error("RVE image: its sleep record holds values no run makes");
  sleep = {.asleep = r.asleep == 1, .strain = r.strain, .skipped_time = r.skipped_time};
  unbalanced_force = r.unbalanced_force, kinetic_ratio = r.kinetic_ratio, strain_increment = r.strain_increment;
  run.slept_updates = r.slept_updates, run.sleeps = r.sleeps, run.particle_steps_saved = r.particle_steps_saved;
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
    // The springs are checked against the point's rate (DemRve::restored_disagreement).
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
    sleep.asleep = false;  // (a reset was due: the point was not asleep)
  }
  resets_at_mark_ = resets;
  reset_due_at_mark_ = reset_due;
  run_at_mark_ = run;
  // A sleeping point returns `average`; a step that woke it and is rolled back must not change it.
  sleep_at_mark_ = sleep;
  average_at_mark_ = average;
  pressure_at_mark_ = pressure;
  rve_.mark_rollback();
}

void RvePointState::roll_back_step() {
  if (!rve_.has_rollback_mark()) return;
  rve_.rollback();
  resets = resets_at_mark_;
  reset_due = reset_due_at_mark_;
  run = run_at_mark_;
  sleep = sleep_at_mark_;
  average = average_at_mark_;
  pressure = pressure_at_mark_;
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
  hertz_ = dem::contact::hertz_normal(dem::contact::contact_model(packing_->params.contact));
}

int DemRve::substeps(double dt) const {
  const double n = std::ceil(dt / settings_.time_scale / settings_.dt_dem * (1 - 1e-12));
  if (!(n < static_cast<double>(std::numeric_limits<int>::max())))
    throw std::runtime_error("dem_rve: an MPM step of " + std::to_string(dt) + " s needs more DEM substeps than an int holds");
  return std::max(1, static_cast<int>(n));
}

mpm::Matrix3d DemRve::update(const mpm::Matrix3d& grad_v, double dt, const mpm::Matrix3d& stress,
                             mpm::StateRef ref) const {
  auto& s = static_cast<RvePointState&>(*ref.object);
  const double scale = settings_.time_scale;
  const int n = substeps(dt);
  const Mat3 G = scale * grad_v;  // same strain increment G dt in dt / s of RVE time
  if (s.sleep.asleep && stays_asleep(s, grad_v, dt, n)) {
    record_update(s, G);
    return stress;  // the point's: what its RVE handed back when it fell asleep
  }
  if (s.reset_due && !s.rve().has_rollback_mark()) {  // no solver marks steps here (tests, tools)
    s.reset_due = false;
    ++s.resets;
    s.rve() = thin_box_reset(*packing_, s.rve());
  }
  dem::StressAverage a;
  const auto t0 = std::chrono::steady_clock::now();
  const double search0 = s.rve().neighbour_seconds();
  try {
    // The means of the substeps only where they are read: an output, the run's end, the sleep test.
    const bool means = step_end_read_ || settings_.sleep;
    a = s.rve().advance(G, dt / scale / n, n, means ? dem::SubstepStress::mean : dem::SubstepStress::last);
  } catch (const dem::RveError& e) {
    throw std::runtime_error(std::string("its RVE stopped: ") + e.what() + not_reset_note(s.rve()));
  }
  stats_.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  stats_.search_seconds += s.rve().neighbour_seconds() - search0;
  // The stress at the end of the step, as a phenomenological material returns it: the substeps'
  // mean belongs to the step's middle and lagged the strain by dt/2, a negative viscosity -M dt/2
  // that made undamped RVE-backed bodies oscillate with a growing amplitude
  // (docs/studies/slope_oscillation.md, which also measures its noise against the mean's).
  const Mat3 sigma = a.last;
  if (settings_.thin_box == DemRveSettings::ThinBox::reset) {
    s.reset_due = reset_is_due(s.rve());
    stats_.resets += s.reset_due;  // (counted when due: a rolled-back step may count one twice)
  }
  s.substeps = n;
  s.particle_steps += static_cast<double>(n) * static_cast<double>(s.rve().particles().size());
  s.average = a;
  s.pressure = -sigma.trace() / 3.0;
  stats_.particle_steps += static_cast<double>(n) * static_cast<double>(s.rve().particles().size());
  record_update(s, G);
  if (settings_.sleep) judge_sleep(s, grad_v, dt);
  return sigma;
}

void DemRve::record_update(RvePointState& s, const Mat3& G) const {
  // Inertial number of the RVE's own flow (design.md): γ̇ = sqrt(2) |dev D|.
  const Mat3 D = 0.5 * (G + G.transpose());
  const Mat3 dev = D - D.trace() / 3.0 * Mat3::Identity();
  const double rate = std::sqrt(2.0) * dev.norm();
  // Below 1 % of the preparation pressure the RVE is a granular gas: I is not defined there
  // (NaN, not inf: inf breaks ParaView's automatic colour range).
  s.inertial_number = rate == 0.0 ? 0.0
                      : s.pressure > 0.01 * packing_->pressure
                          ? rate * mean_diameter_ * std::sqrt(packing_->solid_density / s.pressure)
                          : std::numeric_limits<double>::quiet_NaN();
  const RveStatistics::Binned binned = RveStatistics::binned(s.inertial_number, settings_.time_scale);  // once for both
  ++stats_.updates;
  stats_.add(binned);
  ++s.run.updates;
  s.run.add(binned);
}

bool DemRve::stays_asleep(RvePointState& s, const mpm::Matrix3d& grad_v, double dt, int substeps) const {
  // The strain and rotation this sleep has skipped, with this step's: past the tolerance, it wakes.
  s.strain_increment = strain_increment(grad_v, dt);
  const double strain = s.sleep.strain + s.strain_increment;
  if (!settings_.sleep || !(strain <= settings_.sleep_tolerances.strain)) {
    s.sleep.asleep = false;
    s.sleep.strain = 0.0;
    return false;
  }
  s.sleep.strain = strain;
  s.sleep.skipped_time += dt / settings_.time_scale;
  s.substeps = 0;
  const double saved = static_cast<double>(substeps) * static_cast<double>(s.rve().particles().size());
  ++s.run.slept_updates, ++stats_.slept_updates;
  s.run.particle_steps_saved += saved, stats_.particle_steps_saved += saved;
  return true;
}

void DemRve::judge_sleep(RvePointState& s, const mpm::Matrix3d& grad_v, double dt) const {
  s.unbalanced_force = unbalanced_ratio(s.rve(), s.average.contact);  // +inf without contacts
  s.kinetic_ratio = kinetic_energy_ratio(s.average.kinetic_energy, s.pressure, s.rve().volume());
  s.strain_increment = strain_increment(grad_v, dt);
  if (s.reset_due) return;  // its next step starts from another RVE
  if (!may_fall_asleep(settings_.sleep_tolerances, s.strain_increment, s.unbalanced_force, s.kinetic_ratio))
    return;
  s.sleep.asleep = true;
  s.sleep.strain = 0.0;
  ++s.run.sleeps, ++stats_.sleeps;
}

double DemRve::wave_speed(double density, const mpm::StateRef& ref) const {
  double M = packing_->constrained_modulus;
  if (ref.object && hertz_ && packing_->pressure > 0) {
    const double p = static_cast<const RvePointState&>(*ref.object).pressure;
    if (p > packing_->pressure) M *= std::cbrt(p / packing_->pressure);
  }
  return std::sqrt(M / density);
}

std::string DemRve::trouble_cause(const mpm::StateRef& ref) const {
  constexpr double kQuasiStatic = kQuasiStaticInertialNumber;
  const double scale = settings_.time_scale;
  if (!ref.object || !(scale > 1)) return "";
  const double I = static_cast<const RvePointState&>(*ref.object).inertial_number;
  if (!(I > kQuasiStatic) || !(I / scale <= kQuasiStatic)) return "";
  return "its RVE ran at inertial number " + scene::number_text(I) + " (" + scene::number_text(I / scale) +
         " without the time scale), past the quasi-static 1e-2, because materials.*.rve.time_scale = " +
         scene::number_text(scale) + " (material '" + std::string(name()) +
         "'): lower that time_scale towards 1 (a smaller time.cfl does not cure it)";
}

double DemRve::cost(const mpm::StateRef& ref) const {
  if (!ref.object) return 1.0;
  const auto& s = static_cast<const RvePointState&>(*ref.object);
  // particle_step_ns: the measured (51 + 9 Z) ns; a phenomenological point ~100 ns.
  const double per_step = static_cast<double>(s.rve().particles().size()) * particle_step_ns(s.rve().coordination());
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

// The frame a point's RVE starts in (DemRveSettings::random_rotation).
Mat3 DemRve::initial_frame(std::uint64_t point_id) const {
  return settings_.random_rotation ? random_rotation(0x7a1c5ull ^ (point_id * 0x9e3779b97f4a7c15ull))
                                   : Mat3::Identity();
}

void DemRve::init_state(mpm::StateRef ref) const {
  if (!settings_.random_rotation) return;
  // The same packing turned by a rotation of its own (the point id seeds it): the body is not one crystal.
  auto& s = static_cast<RvePointState&>(*ref.object);
  const dem::Rve::State& st = packing_->state;
  s.rve() = dem::Rve(packing_->params, st.particles, st.L, initial_frame(ref.point_id));
}

namespace {
std::string num(double v) { return scene::number_text(v, 8); }
}  // namespace

std::string DemRve::restored_disagreement(const mpm::StateRef& ref, const mpm::RestoredPoint& pt) const {
  if (!ref.object) return "it has no RVE";
  const auto& s = static_cast<const RvePointState&>(*ref.object);
  const dem::Rve& rve = s.rve();
  const dem::Rve::State& made = packing_->state;
  // The point's mass is ρ_s (1 − n0) V0 of the packing's porosity n0, the same product.
  const double mass = packing_->bulk_density() * pt.volume0;
  if (!(std::abs(pt.mass - mass) <= kRestoredRoundOff * mass))
    return "its mass " + num(pt.mass) + " kg is not rho_s (1 - n0) V0 = " + num(mass) + " kg of its volume0 " +
           num(pt.volume0) + " m^3 and the packing's porosity " + num(packing_->porosity);
  // Volume: the point's follows det F, the RVE's tr grad v (resets keep it).
  const double J = pt.volume / pt.volume0, J_rve = volume_ratio(rve);
  if (!(std::abs(std::log(J / J_rve)) <= kRestoredKinematics))
    return "its volume ratio V/V0 = " + num(J) + " differs from its RVE's det L / det L_packing = " + num(J_rve);
  if (s.resets < 0 || (s.resets > 0 && settings_.thin_box != DemRveSettings::ThinBox::reset) ||
      static_cast<std::uint64_t>(s.resets) > pt.steps)
    return "its RVE counts " + std::to_string(s.resets) + " thin-box resets (thin_box = " +
           (settings_.thin_box == DemRveSettings::ThinBox::reset ? "\"reset\"" : "\"stop\"") + ", " +
           std::to_string(pt.steps) + " steps)";
  if (s.reset_due && !(settings_.thin_box == DemRveSettings::ThinBox::reset && reset_is_due(rve)))
    return "its RVE has a thin-box reset due, but its box is not near the thin limit (or thin_box is not \"reset\")";
  const double N = static_cast<double>(rve.particles().size());
  if (s.resets > 0) {
    // A reset RVE starts from the packing scaled to the box's volume, in the lab frame.
    const double c = rve.reference_lattice()(0, 0) / made.L(0, 0);
    if (!((rve.reference_lattice() - c * made.L).norm() <= kRestoredRoundOff * c * made.L.norm()) ||
        rve.initial_rotation() != Mat3::Identity() || !(s.particle_steps >= static_cast<double>(rve.steps()) * N))
      return "its RVE was reset, but does not start from the packing scaled (its L0, Q0 or step count)";
    return "";
  }
  if (rve.reference_lattice() != made.L) return "its RVE's initial lattice L0 is not the packing's";
  if (rve.initial_rotation() != initial_frame(pt.id))
    return "its RVE's initial frame Q0 is not the one of point " + std::to_string(pt.id) +
           (settings_.random_rotation ? " (random_rotation seeded by the point id: another point's RVE?)" : " (I)");
  if ((pt.F - rve.deformation_gradient()).norm() > kRestoredKinematics * pt.F.norm())
    return "its deformation gradient F differs from its RVE's Q L B^-1 L0^-1 Q0^T by " +
           num((pt.F - rve.deformation_gradient()).norm()) + " (|F| = " + num(pt.F.norm()) + ")";
  // Spent particle-steps: at least the RVE's own steps (a rolled-back step stays spent).
  if (!(s.particle_steps >= static_cast<double>(rve.steps()) * N))
    return "its particle-step count " + num(s.particle_steps) + " is below its RVE's " + std::to_string(rve.steps()) +
           " steps x " + std::to_string(rve.particles().size()) + " particles";
  if (s.run.updates > pt.steps)
    return "it counts " + std::to_string(s.run.updates) + " RVE updates in " + std::to_string(pt.steps) + " steps";
  if (const std::string d = springs_disagreement(s, pt); !d.empty()) return d;
  // A sum of up to ~1e7 substeps against one of the MPM steps: 1e-9 is far above their round-off.
  // A sleeping point's RVE does not step: its clock and the time it slept make the run's.
  const double t = pt.time / settings_.time_scale, clock = rve.time() + s.sleep.skipped_time;
  if (!(std::abs(clock - t) <= 1e-9 * t))
    return "its RVE's clock " + num(rve.time()) + " s" +
           (s.sleep.skipped_time > 0 ? " and the " + num(s.sleep.skipped_time) + " s it slept" : std::string()) +
           " is not the run's " + num(pt.time) + " s / time_scale";
  return "";
}

std::string DemRve::springs_disagreement(const RvePointState& s, const mpm::RestoredPoint& pt) const {
  if (!pt.grad_v.allFinite()) return "its last velocity gradient is not finite";
  // The last substeps ran under time_scale grad v, so |U' l| <= 2 s |grad v|_F |l| bounds the
  // dashpots' share. A sleeping RVE's springs are older than that rate: the approach limit then.
  const double rate = s.sleep.asleep ? std::numeric_limits<double>::infinity()
                                     : 2.0 * settings_.time_scale * pt.grad_v.norm();
  try {
    dem::check_state_springs(s.rve().state(), packing_->params, settings_.dt_dem, rate);
  } catch (const std::invalid_argument& e) {
    return std::string("RVE image: ") + e.what();
  }
  return "";
}

bool DemRve::near_thin_limit(const dem::Rve& rve) {
  // 20 % above the limit: one MPM step's strain (< 1e-2) cannot cross it.
  const dem::Mat3& L = rve.lattice();
  return std::min({L(0, 0), L(1, 1), L(2, 2)}) < 1.2 * 2.0 * rve.cutoff();
}

double DemRve::volume_ratio(const dem::Rve& rve) const { return rve.volume() / packing_->state.L.determinant(); }

bool DemRve::reset_is_due(const dem::Rve& rve) const {
  // A reset keeps the volume, so only a box made thin by stretching is reset. One that lost
  // volume would become a denser copy of the packing (40 % compression: porosity 0.12, 58
  // resets) that no overlap or porosity guard saw being made; it stops at its limit instead.
  // 1 % of volume is an affine overlap of 0.3 % of a diameter, inside the start-up check's 10 %.
  return near_thin_limit(rve) && volume_ratio(rve) >= 1.0 - kResetVolumeLoss;
}

std::string DemRve::not_reset_note(const dem::Rve& rve) const {
  if (settings_.thin_box != DemRveSettings::ThinBox::reset || !near_thin_limit(rve) ||
      volume_ratio(rve) >= 1.0 - kResetVolumeLoss)
    return "";
  return "; thin_box = \"reset\" was not applied: the box lost volume (" + scene::number_text(volume_ratio(rve), 4) +
         " of its packing's), it was made small by compression, not thin by stretching";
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
  std::vector<mpm::OutputField> f{{"porosity", 1}, {"coordination", 1}, {"inertial_number", 1}, {"rve_substeps", 1},
                                  {"rve_cost", 1},   {"rve_resets", 1},   {"stress_scatter", 9}};
  if (settings_.sleep)  // what decides a point's sleep, to tune materials[].rve.sleep_* by
    f.insert(f.end(), {{"rve_asleep", 1}, {"rve_slept_updates", 1}, {"rve_strain_increment", 1},
                       {"rve_unbalanced_force", 1}, {"rve_kinetic_ratio", 1}});
  return f;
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
  if (!settings_.sleep) return;
  out[15] = s.sleep.asleep ? 1.0 : 0.0;
  out[16] = static_cast<double>(s.run.slept_updates);
  out[17] = s.strain_increment;
  out[18] = std::isfinite(s.unbalanced_force) ? s.unbalanced_force : std::numeric_limits<double>::quiet_NaN();
  out[19] = s.kinetic_ratio;
}

std::optional<mpm::Matrix3d> DemRve::initial_stress(const mpm::StateRef& ref) const {
  auto& s = static_cast<RvePointState&>(*ref.object);
  const dem::StressAverage a = s.rve().measure(Mat3::Zero());
  s.pressure = -(a.contact + a.reynolds).trace() / 3.0;
  return a.contact + a.reynolds;
}

}  // namespace talus::coupling
