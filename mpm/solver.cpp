#include "mpm/solver.hpp"

#include "mpm/landing_step.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>
#include <stdexcept>

namespace talus::mpm {

namespace {
const Eigen::IOFormat kRow(Eigen::StreamPrecision, Eigen::DontAlignCols, " ", " ");  // "x y" in messages
}  // namespace

template <int D>
Solver<D>::Solver(Grid<D> grid, MaterialPoints<D> points, MaterialTable materials, std::unique_ptr<ShapeFunction> shape,
                  std::unique_ptr<Scheme<D>> scheme, Walls<D> walls, SolverSettings settings)
    : grid_(std::move(grid)),
      points_(std::move(points)),
      materials_(std::move(materials)),
      shape_(std::move(shape)),
      scheme_(std::move(scheme)),
      walls_(walls),
      settings_(settings),
      guard_(settings.grid_mode_guard) {
  if (!shape_ || !scheme_) throw std::invalid_argument("Solver needs a shape function and a scheme");
  if (shape_->support() > kMaxSupport) throw std::invalid_argument("shape function support too wide");
  for (std::size_t p = 0; p < points_.size(); ++p)
    if (!grid_.contains(points_.x(p))) {
      std::ostringstream m;
      m << "material point " << points_.id[p] << " at (" << points_.x(p).transpose() << ") m is outside the grid";
      throw std::runtime_error(m.str());
    }
}

// Tensor product of the 1-D kernel weights; uGIMP half-width from the initial volume
// (square/cubic point domains).
template <int D>
void Solver<D>::stencil(std::size_t p, Stencil& s) const {
  const int n = shape_->support();
  std::array<int, D> first{};
  double w1[D][kMaxSupport], dw1[D][kMaxSupport];
  if (!(s.volume0 == points_.volume0[p])) s.volume0 = points_.volume0[p], s.side = std::pow(s.volume0, 1.0 / D);
  const double side = s.side;
  const auto x = points_.x(p);
  for (int d = 0; d < D; ++d) {
    const double h = grid_.spacing()[d];
    shape_->weights((x[d] - grid_.origin()[d]) / h, 0.5 * side / h, first[d], w1[d], dw1[d]);
  }
  s.count = 0;
  std::array<int, D> k{};
  const int total = D == 2 ? n * n : n * n * n;
  for (int c = 0; c < total; ++c) {
    int r = c;
    for (int d = 0; d < D; ++d) { k[d] = r % n; r /= n; }
    typename Grid<D>::Index ijk;
    double w = 1.0;
    for (int d = 0; d < D; ++d) { ijk[d] = first[d] + k[d]; w *= w1[d][k[d]]; }
    Vec g;
    for (int d = 0; d < D; ++d) {
      double gd = dw1[d][k[d]] / grid_.spacing()[d];
      for (int e = 0; e < D; ++e)
        if (e != d) gd *= w1[e][k[e]];
      g[d] = gd;
    }
    if (w == 0.0 && g.isZero(0.0)) continue;
    s.node[std::size_t(s.count)] = std::uint32_t(grid_.node(ijk));
    s.w[std::size_t(s.count)] = w;
    s.grad[std::size_t(s.count)] = g;
    ++s.count;
  }
}

template <int D>
double Solver<D>::stable_dt() const {
  double h = grid_.spacing().minCoeff();
  double dt = std::numeric_limits<double>::infinity();
  for (std::size_t p = 0; p < points_.size(); ++p) {
    const double rho = points_.mass[p] / points_.volume[p];
    const Material& mat = *materials_[std::size_t(points_.material[p])];
    const double c = mat.wave_speed(rho, points_.state(p)) + points_.v(p).norm();
    dt = std::min(dt, h / c);
  }
  return settings_.cfl * dt;
}

template <int D>
double Solver<D>::landing_dt(double dt) const {
  // Each target's rule applied to the stable step, the shorter wins.
  double landed = landing_step(time_, dt, settings_.duration, true);
  if (settings_.output_every > 0) {
    const double next_output = static_cast<double>(next_index_after(time_, settings_.output_every)) * settings_.output_every;
    if (next_output < settings_.duration) landed = std::min(landed, landing_step(time_, dt, next_output, false));
  }
  return landed;
}

template <int D>
bool Solver<D>::step_end_read(double dt) const {
  if (!settings_.land_on_schedule) return true;  // a caller on its own schedule may read any step
  // The run's outputs fall on multiples of output_every (landing_dt ends a step there) and on its end.
  const double end = time_ + dt;  // the clock after the step, as the run reads it
  if (time_reached(end, settings_.duration)) return true;
  if (!(settings_.output_every > 0)) return false;
  const double next_output = static_cast<double>(next_index_after(time_, settings_.output_every)) * settings_.output_every;
  return time_reached(end, next_output);
}

template <int D>
void Solver<D>::step() {
  double dt = stable_dt();
  if (hooks.min_over_ranks) dt = hooks.min_over_ranks(dt);
  const double stable = dt;
  dt = std::min(dt, settings_.dt_max);
  // Up to a scheme's own schedule (a prescribed motion's next stage), unless that is a round-off sliver away.
  if (const double rest = scheme_->max_step(time_); rest < dt && rest > 1e-9 * dt) dt = rest;
  if (settings_.land_on_schedule) dt = landing_dt(dt);
  if (!std::isfinite(dt) || !(dt > 0))
    throw std::runtime_error("cannot choose a time step (no material points, or a zero wave speed)");
  // A step that cannot move the clock would repeat forever (a corrupt restart gave 2e-154 s).
  if (!(time_ + dt > time_)) {
    std::ostringstream m;
    m << "the time step " << dt << " s is too small to advance the clock from t = " << time_
      << " s (an absurd wave speed or velocity: check the materials and the restart file)";
    throw std::runtime_error(m.str());
  }
  save_backup();
  dt_ = dt;
  if (!dt_logged_) {
    std::ostringstream m;
    m << "mpm: dt = " << dt << " s (CFL " << settings_.cfl << " limit " << stable << " s, cap "
      << settings_.dt_max << " s)";
    if (hooks.log) hooks.log(m.str());
    else std::cout << m.str() << std::endl;
    dt_logged_ = true;
  }
  const bool read = step_end_read(dt);
  for (const auto& m : materials_) m->set_step_end_read(read);
  try {
    scheme_->advance(*this, dt);
    check_grid_mode();
  } catch (...) {
    // The phases update the points one by one: undo the part of the step already done.
    restore_backup();
    throw;
  }
  time_ += dt;
  ++steps_;
}

template <int D>
void Solver<D>::check_grid_mode() {
  if (!guard_.window_full()) return;
  double sums[2] = {guard_.hidden_sum(), guard_.kinetic_sum()};
  if (hooks.sum_over_ranks) hooks.sum_over_ranks(sums);
  const std::string why = guard_.close_window(sums[0], sums[1], time_ + dt_);
  if (!why.empty()) throw std::runtime_error(why);
}

template <int D>
void Solver<D>::undo_step() {
  if (!backup_.valid) throw std::logic_error("Solver::undo_step: no step to undo");
  restore_backup();
}

template <int D>
void Solver<D>::save_backup() {
  auto& P = points_;
  Backup& b = backup_;
  b.id.assign(P.id.begin(), P.id.end());
  b.position.assign(P.position.begin(), P.position.end());
  b.velocity.assign(P.velocity.begin(), P.velocity.end());
  b.deformation_gradient.assign(P.deformation_gradient.begin(), P.deformation_gradient.end());
  b.velocity_gradient.assign(P.velocity_gradient.begin(), P.velocity_gradient.end());
  b.stress.assign(P.stress.begin(), P.stress.end());
  b.volume.assign(P.volume.begin(), P.volume.end());
  b.cost.assign(P.cost.begin(), P.cost.end());
  b.state_values.assign(P.state_values.begin(), P.state_values.end());
  b.state_object.resize(P.size());
  for (std::size_t p = 0; p < P.size(); ++p) {
    MaterialState* o = P.state_object[p].get();
    const bool own_copy = o && o->rolls_back_itself();
    if (!o || own_copy) b.state_object[p].reset();
    if (own_copy) o->mark_step_start();
    else if (o && (!b.state_object[p] || !b.state_object[p]->copy_from(*o))) b.state_object[p] = o->clone();
  }
  b.time = time_;
  b.dt = dt_;
  b.steps = steps_;
  b.valid = true;
}

template <int D>
void Solver<D>::restore_backup() {
  auto& P = points_;
  Backup& b = backup_;
  if (!b.valid || b.id != P.id)
    throw std::logic_error("Solver: the points changed since the step began; cannot restore its start");
  std::copy(b.position.begin(), b.position.end(), P.position.begin());
  std::copy(b.velocity.begin(), b.velocity.end(), P.velocity.begin());
  std::copy(b.deformation_gradient.begin(), b.deformation_gradient.end(), P.deformation_gradient.begin());
  std::copy(b.velocity_gradient.begin(), b.velocity_gradient.end(), P.velocity_gradient.begin());
  std::copy(b.stress.begin(), b.stress.end(), P.stress.begin());
  std::copy(b.volume.begin(), b.volume.end(), P.volume.begin());
  std::copy(b.cost.begin(), b.cost.end(), P.cost.begin());
  std::copy(b.state_values.begin(), b.state_values.end(), P.state_values.begin());
  // Swap, not copy: the backup's object becomes the point's (the changed one is dropped next save).
  for (std::size_t p = 0; p < P.size(); ++p) {
    MaterialState* o = P.state_object[p].get();
    if (o && o->rolls_back_itself()) o->roll_back_step();
    else if (o) std::swap(P.state_object[p], b.state_object[p]);
  }
  time_ = b.time;
  dt_ = b.dt;
  steps_ = b.steps;
  b.valid = false;  // restored once; a second restore would be a programming error
}

template <int D>
void Solver<D>::particles_to_grid(bool with_forces) {
  grid_.clear_transfer();
  auto mass = grid_.mass();
  auto mom = grid_.momentum();
  auto force = grid_.force();
  const Vec g = settings_.gravity.template head<D>();
  const bool with_gravity = settings_.with_gravity;  // effects.gravity
  if (stencils_.size() < points_.size()) stencils_.resize(points_.size());
  for (std::size_t p = 0; p < points_.size(); ++p) {
    Stencil& s = stencils_[p];
    stencil(p, s);
    const double m = points_.mass[p];
    const auto v = points_.v(p);
    const Eigen::Matrix<double, D, D> sig = points_.sigma(p).template topLeftCorner<D, D>();
    const double V = points_.volume[p];
    for (int a = 0; a < s.count; ++a) {
      const std::size_t n = s.node[std::size_t(a)];
      const double w = s.w[std::size_t(a)];
      mass[n] += w * m;
      for (int d = 0; d < D; ++d) mom[D * n + std::size_t(d)] += w * m * v[d];
      if (with_forces) {
        Vec f = -V * (sig * s.grad[std::size_t(a)]);
        if (with_gravity) f += w * m * g;
        for (int d = 0; d < D; ++d) force[D * n + std::size_t(d)] += f[d];
      }
    }
  }
  if (hooks.sum_grid) {
    auto block = grid_.transfer_block();
    hooks.sum_grid(with_forces ? block : block.first((1 + D) * grid_.num_nodes()));
  }
  if (settings_.fold_ghosts) {
    fold_ghosts<D>(walls_, grid_, mass, mom);
    if (with_forces) fold_ghosts<D>(walls_, grid_, {}, force);
  }
  grid_.rebuild_active();
  auto vel = grid_.velocity();
  for (std::uint32_t n : grid_.active())
    for (int d = 0; d < D; ++d) vel[D * n + std::size_t(d)] = mom[D * n + std::size_t(d)] / mass[n];
  // Walls on the start-of-step velocity too, so that the FLIP increment v_new - v of a
  // wall or ghost node is the change the step made, not the constraint itself.
  constrain(vel);
}

template <int D>
void Solver<D>::apply_walls_to_velocity() {
  constrain(grid_.velocity());
}

template <int D>
void Solver<D>::constrain(std::span<double> v) const {
  apply_walls<D>(walls_, grid_, v);
  if (!geostatic() || std::isnan(settings_.gate_x)) return;
  // A frictionless gate: the nodes on or past it may not move through it.
  const double tol = 1e-9 * grid_.spacing()[0];
  for (std::uint32_t n : grid_.active())
    if (grid_.node_position(n)[0] >= settings_.gate_x - tol) v[D * n] = std::min(v[D * n], 0.0);
}

template <int D>
void Solver<D>::compute_grid_forces() {
  auto force = grid_.force();
  std::fill(force.begin(), force.end(), 0.0);
  const Vec g = settings_.gravity.template head<D>();
  const bool with_gravity = settings_.with_gravity;  // effects.gravity
  for (std::size_t p = 0; p < points_.size(); ++p) {
    const Stencil& s = stencils_[p];
    const double m = points_.mass[p];
    const Eigen::Matrix<double, D, D> sig = points_.sigma(p).template topLeftCorner<D, D>();
    const double V = points_.volume[p];
    for (int a = 0; a < s.count; ++a) {
      const std::size_t n = s.node[std::size_t(a)];
      Vec f = -V * (sig * s.grad[std::size_t(a)]);
      if (with_gravity) f += s.w[std::size_t(a)] * m * g;
      for (int d = 0; d < D; ++d) force[D * n + std::size_t(d)] += f[d];
    }
  }
  if (hooks.sum_grid) hooks.sum_grid(force);
  if (settings_.fold_ghosts) fold_ghosts<D>(walls_, grid_, {}, force);
}

template <int D>
void Solver<D>::grid_update(double dt) {
  auto mass = grid_.mass();
  auto force = grid_.force();
  auto v = grid_.velocity();
  auto vn = grid_.velocity_new();
  const double alpha = geostatic() ? settings_.geostatic_damping : settings_.damping;
  for (std::uint32_t n : grid_.active())
    for (int d = 0; d < D; ++d) {
      const std::size_t k = D * n + std::size_t(d);
      vn[k] = v[k] + dt * force[k] / mass[n];
    }
  constrain(vn);
  if (alpha > 0) damp_locally(alpha, dt);
}

// Local (Cundall) damping, a force opposing each node's motion of alpha times its unbalanced
// force as the points see it: the step's constrained increment gathered to the points and
// spread back (the MUSL re-map of it). With one point per cell a static column's raw nodal
// forces keep a checkerboard no point feels (a point moves with the mean of its nodes); alpha
// times it was a dry friction that held a stiff column 13-15 % above its overburden.
template <int D>
void Solver<D>::damp_locally(double alpha, double dt) {
  auto mass = grid_.mass();
  auto force = grid_.force();
  auto v = grid_.velocity();
  auto vn = grid_.velocity_new();
  auto seen = grid_.momentum();  // scratch: momentum is not read again in the step (MUSL re-maps it)
  std::fill(seen.begin(), seen.end(), 0.0);
  for (std::size_t p = 0; p < points_.size(); ++p) {
    const Stencil& s = stencils_[p];
    Vec dv = Vec::Zero();
    for (int a = 0; a < s.count; ++a) {
      const std::size_t n = s.node[std::size_t(a)];
      for (int d = 0; d < D; ++d) dv[d] += s.w[std::size_t(a)] * (vn[D * n + std::size_t(d)] - v[D * n + std::size_t(d)]);
    }
    for (int a = 0; a < s.count; ++a) {
      const std::size_t n = s.node[std::size_t(a)];
      for (int d = 0; d < D; ++d) seen[D * n + std::size_t(d)] += s.w[std::size_t(a)] * points_.mass[p] * dv[d];
    }
  }
  if (hooks.sum_grid) hooks.sum_grid(seen);
  if (settings_.fold_ghosts) fold_ghosts<D>(walls_, grid_, {}, seen);
  for (std::uint32_t n : grid_.active())
    for (int d = 0; d < D; ++d) {
      const std::size_t k = D * n + std::size_t(d);
      const double damping = v[k] == 0 ? 0.0 : alpha * std::abs(seen[k]) * (v[k] > 0 ? 1.0 : -1.0);
      vn[k] = v[k] + (dt * force[k] - damping) / mass[n];  // the walls once, on the damped velocity
    }
  constrain(vn);
}

template <int D>
void Solver<D>::grid_to_particles(double dt) {
  grid_to_particles(dt, settings_.flip);
}

template <int D>
void Solver<D>::prescribe_grid_velocity(const Eigen::Matrix<double, D, D>& G) {
  auto v = grid_.velocity();
  auto vn = grid_.velocity_new();
  for (std::uint32_t n : grid_.active()) {
    const Vec u = G * grid_.node_position(n);
    for (int d = 0; d < D; ++d) v[D * n + std::size_t(d)] = vn[D * n + std::size_t(d)] = u[d];
  }
}

template <int D>
void Solver<D>::grid_to_particles(double dt, double flip) {
  const auto v = grid_.velocity();
  const auto vn = grid_.velocity_new();
  // The grid-mode guard watches the released material only (the geostatic stage starts from rest).
  const bool watch = guard_.on() && !geostatic();
  if (!watch) guard_.reset();
  double hidden = 0.0, kinetic = 0.0;
  for (std::size_t p = 0; p < points_.size(); ++p) {
    const Stencil& s = stencils_[p];
    Vec v_pic = Vec::Zero(), dv = Vec::Zero();
    for (int a = 0; a < s.count; ++a) {
      const std::size_t n = s.node[std::size_t(a)];
      const double w = s.w[std::size_t(a)];
      for (int d = 0; d < D; ++d) {
        v_pic[d] += w * vn[D * n + std::size_t(d)];
        dv[d] += w * (vn[D * n + std::size_t(d)] - v[D * n + std::size_t(d)]);
      }
    }
    auto vp = points_.v(p);
    vp = flip * (vp + dv) + (1.0 - flip) * v_pic;
    if (watch) {
      hidden += 0.5 * points_.mass[p] * (vp - v_pic).squaredNorm();
      kinetic += 0.5 * points_.mass[p] * vp.squaredNorm();
    }
    auto x = points_.x(p);
    const Vec x_old = x;
    x += dt * v_pic;
    if (!grid_.contains(x)) throw std::runtime_error(left_grid_failure(p, x, x_old));
  }
  if (watch) guard_.add(hidden, kinetic);
}

template <int D>
void Solver<D>::remap_momentum() {
  auto mass = grid_.mass();
  auto mom = grid_.momentum();
  std::fill(mom.begin(), mom.end(), 0.0);
  for (std::size_t p = 0; p < points_.size(); ++p) {
    const Stencil& s = stencils_[p];
    const double m = points_.mass[p];
    const auto vp = points_.v(p);
    for (int a = 0; a < s.count; ++a) {
      const std::size_t n = s.node[std::size_t(a)];
      for (int d = 0; d < D; ++d) mom[D * n + std::size_t(d)] += s.w[std::size_t(a)] * m * vp[d];
    }
  }
  if (hooks.sum_grid) hooks.sum_grid(mom);
  if (settings_.fold_ghosts) fold_ghosts<D>(walls_, grid_, {}, mom);
  auto vn = grid_.velocity_new();
  for (std::uint32_t n : grid_.active())
    for (int d = 0; d < D; ++d) vn[D * n + std::size_t(d)] = mom[D * n + std::size_t(d)] / mass[n];
  constrain(vn);
}

template <int D>
void Solver<D>::update_stress(double dt, bool updated) {
  const auto vel = updated ? grid_.velocity_new() : grid_.velocity();
  for (std::size_t p = 0; p < points_.size(); ++p) {
    const Stencil& s = stencils_[p];
    Eigen::Matrix<double, D, D> G = Eigen::Matrix<double, D, D>::Zero();
    for (int a = 0; a < s.count; ++a) {
      const std::size_t n = s.node[std::size_t(a)];
      const Eigen::Map<const Vec> vi(vel.data() + D * n);
      G += vi * s.grad[std::size_t(a)].transpose();
    }
    auto G3 = points_.grad_v(p);
    G3.setZero();
    G3.template topLeftCorner<D, D>() = G;
  }
  if (settings_.volumetric_smoothing == VolumetricSmoothing::nodal) smooth_volumetric_rate();
  // Failures are collected and reported after the loop (the first by point order, so
  // the message does not depend on how the loop is split); the step is then restored.
  std::size_t failed = 0;
  std::string first;
  for (std::size_t p = 0; p < points_.size(); ++p) {
    std::string why = update_point(p, dt);
    if (!why.empty() && failed++ == 0) first = std::move(why);
  }
  if (failed > 1) first += " (and " + std::to_string(failed - 1) + " more points failed in this step)";
  if (failed > 0) throw std::runtime_error(first);
}

template <int D>
void Solver<D>::smooth_volumetric_rate() {
  // force holds D doubles per node and is not read again in this step after the stress
  // update (USL/MUSL used it in grid_update, USF recomputes it after): component 0
  // collects sum N m tr(G), component 1 sum N m. Not the grid mass: that one has the
  // ghosts folded into their mirrors, these are plain weighted averages.
  auto sums = grid_.force();
  std::fill(sums.begin(), sums.end(), 0.0);
  for (std::size_t p = 0; p < points_.size(); ++p) {
    const Stencil& s = stencils_[p];
    const double m = points_.mass[p], rate = points_.grad_v(p).trace();
    for (int a = 0; a < s.count; ++a) {
      const std::size_t n = s.node[std::size_t(a)];
      sums[D * n] += s.w[std::size_t(a)] * m * rate;
      sums[D * n + 1] += s.w[std::size_t(a)] * m;
    }
  }
  if (hooks.sum_grid) hooks.sum_grid(sums);
  for (std::size_t p = 0; p < points_.size(); ++p) {
    const Stencil& s = stencils_[p];
    double smoothed = 0;
    for (int a = 0; a < s.count; ++a) {
      const std::size_t n = s.node[std::size_t(a)];
      if (sums[D * n + 1] > 0) smoothed += s.w[std::size_t(a)] * sums[D * n] / sums[D * n + 1];
    }
    auto G3 = points_.grad_v(p);
    const double shift = (smoothed - G3.trace()) / D;  // in-plane only: plane strain keeps G_zz = 0
    for (int d = 0; d < D; ++d) G3(d, d) += shift;
  }
}

template <int D>
std::string Solver<D>::describe(std::size_t p) const {
  std::ostringstream m;
  m << "material point " << points_.id[p] << " at (" << points_.x(p).transpose().format(kRow) << ") m";
  return m.str();
}

template <int D>
std::string Solver<D>::faster_than_waves(std::size_t p) const {
  const double speed = points_.v(p).norm();
  const double c = materials_[std::size_t(points_.material[p])]->wave_speed(points_.mass[p] / points_.volume[p],
                                                                           points_.state(p));
  if (!(speed > c)) return "";
  std::ostringstream m;
  m << " it moves at " << speed << " m/s, " << speed / c << " times the material's P-wave speed " << c << " m/s";
  return m.str();
}

template <int D>
std::string Solver<D>::volume_failure(std::size_t p, double J, double dJ, double dt) const {
  std::ostringstream m;
  m << describe(p) << ": ";
  if (!(J > 0)) m << "det F = " << J << " <= 0";
  else if (J < settings_.min_volume_ratio)
    m << "its volume has shrunk to det F = " << J << " of its initial volume (limit mpm.min_volume_ratio = "
      << settings_.min_volume_ratio << ")";
  else
    m << "its volume changed by " << 100 * dJ << " % in one step (limit mpm.volume_change_limit = "
      << 100 * settings_.volume_change_limit << " %)";
  m << " at t = " << time_ << " s;";
  // The cause: motion faster than the material's waves (a smaller step only spreads the
  // collapse over more steps), an unstable step, or a steady compaction.
  const std::string fast = faster_than_waves(p);
  if (!fast.empty())
    m << fast << ": the scene's velocities or loads (bodies.*.velocity, mpm.gravity) are beyond what the material "
                 "can carry; a smaller time.cfl would only spread the collapse over more steps";
  else if (const std::string cause = materials_[std::size_t(points_.material[p])]->trouble_cause(points_.state(p));
           !cause.empty())
    m << " " << cause;
  else if (std::abs(dJ) > settings_.volume_change_limit || !(J > 0))
    m << " its volume rate tr(grad v) = " << dJ / dt << " 1/s is too fast for the step dt = " << dt
      << " s (an unstable step): use a smaller time.cfl or time.dt_max";
  else
    m << " it is compacted steadily (this step by " << 100 * dJ << " %): the material is too soft for its load "
      << "(youngs_modulus) or the points are pressed into a wall";
  return m.str();
}

template <int D>
std::string Solver<D>::left_grid_failure(std::size_t p, const Vec& x_new, const Vec& x_old) const {
  if (!x_new.allFinite()) {  // no wall, no CFL: a value turned NaN (a corrupt state, a material out of range)
    std::ostringstream m;
    m << "material point " << points_.id[p] << " (from (" << x_old.transpose().format(kRow) << ") m, material "
      << materials_[std::size_t(points_.material[p])]->name() << ", mass " << points_.mass[p] << ", volume "
      << points_.volume[p] << ") got a position that is not a number at t = " << time_
      << " s: its velocity or the grid's turned NaN, from a non-finite mass, volume or stress (check the restart file "
         "and the material's keys, materials.*), not from the time step";
    return m.str();
  }
  int face = 0;
  for (int d = D - 1; d >= 0; --d) {
    if (x_new[d] < grid_.origin()[d]) face = 2 * d;
    if (x_new[d] > grid_.upper()[d]) face = 2 * d + 1;
  }
  const Wall& wall = walls_[std::size_t(face)];
  const double cells = (x_new - x_old).norm() / grid_.spacing().minCoeff();
  std::ostringstream m;
  m << "material point " << points_.id[p] << " left the grid: now at (" << x_new.transpose().format(kRow)
    << ") m, grid [" << grid_.origin().transpose().format(kRow) << "] to [" << grid_.upper().transpose().format(kRow)
    << "] m, at t = " << time_
    << " s, through the " << wall_kind_name(wall.kind) << " wall " << face_name(face) << " moving " << cells
    << " cells in the step;";
  const std::string fast = faster_than_waves(p);
  if (cells > 1)
    m << " the CFL step moves a point at most time.cfl = " << settings_.cfl
      << " cells at its start velocity, so its velocity jumped within the step (unstable): use a smaller time.cfl"
      << " or time.dt_max";
  else if (!fast.empty())
    m << fast << ": check the scene's velocities or loads (bodies.*.velocity, mpm.gravity)";
  else if (wall.kind == Wall::Kind::free)
    m << " the material flowed out: enlarge the grid (grid.cells, grid.origin) or close that side (boundary."
      << face_name(face) << ".type = \"slip\")";
  else
    m << " a wall holds material back only to within a step's motion: use a smaller time.cfl or time.dt_max";
  return m.str();
}

template <int D>
std::string Solver<D>::update_point(std::size_t p, double dt) {
  const Matrix3d G3 = points_.grad_v(p);
  using MatD = Eigen::Matrix<double, D, D>;
  const MatD step_F = MatD::Identity() + dt * G3.template topLeftCorner<D, D>();
  const double dJ = step_F.determinant() - 1;  // relative volume change of this step
  auto F = points_.F(p);
  F = step_F * F;
  const double J = F.determinant();
  if (!(J >= settings_.min_volume_ratio) || !(std::abs(dJ) <= settings_.volume_change_limit))
    return volume_failure(p, J, dJ, dt);
  points_.volume[p] = J * points_.volume0[p];
  const Material& mat = *materials_[std::size_t(points_.material[p])];
  Matrix3d sig;
  try {
    sig = mat.update(G3, dt, points_.sigma(p), points_.state(p));
  } catch (const std::runtime_error& e) {
    std::ostringstream m;
    m << describe(p) << ": " << e.what() << " (at t = " << time_ << " s)";
    return m.str();
  }
  if (!sig.allFinite()) {
    std::ostringstream m;
    m << describe(p) << ": stress is not finite at t = " << time_ << " s";
    if (const std::string cause = mat.trouble_cause(points_.state(p)); !cause.empty()) m << ": " << cause;
    else m << " (an unstable step?): use a smaller time.cfl or time.dt_max";
    return m.str();
  }
  points_.sigma(p) = sig;
  points_.cost[p] = mat.cost(points_.state(p));
  return {};
}

template <int D>
double Solver<D>::kinetic_energy() const {
  double e = 0;
  for (std::size_t p = 0; p < points_.size(); ++p) e += 0.5 * points_.mass[p] * points_.v(p).squaredNorm();
  return e;
}

template <int D>
typename Solver<D>::Vec Solver<D>::momentum() const {
  Vec m = Vec::Zero();
  for (std::size_t p = 0; p < points_.size(); ++p) m += points_.mass[p] * points_.v(p);
  return m;
}

template class Solver<2>;
template class Solver<3>;

}  // namespace talus::mpm
