// Explicit MPM solver, templated on dimension (2 = plane strain, 3). Owns grid, points,
// materials, shape function, scheme and walls. A step reads as named phases
// particles_to_grid -> grid_update -> grid_to_particles -> update_stress (order set by
// the Scheme). Distribution across ranks plugs in through Hooks: the grid is
// replicated and each rank maps only its own points, so the P2G arrays are summed
// across ranks before the grid update.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "mpm/boundary.hpp"
#include "mpm/grid.hpp"
#include "mpm/grid_mode_guard.hpp"
#include "mpm/material.hpp"
#include "mpm/material_points.hpp"
#include "mpm/scheme.hpp"
#include "mpm/shape_function.hpp"
#include "mpm/time_reached.hpp"

namespace talus::mpm {

// How a point's volumetric rate tr(grad v) enters its constitutive update.
enum class VolumetricSmoothing {
  none,   // the point's own
  nodal,  // mass-weighted nodal average of the points' rates, interpolated back
          // (CB-Geo's pressure smoothing, on the rate)
};

struct SolverSettings {
  double dt_max = std::numeric_limits<double>::infinity();  // s, user cap
  double cfl = 0.5;            // dt = cfl * min_p h_min / (c_p + |v_p|)
  double flip = 0.99;          // FLIP fraction of the velocity update (1 = FLIP, 0 = PIC)
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();  // m/s^2 (first D components used)
  bool with_gravity = true;    // effects.gravity: false = the body force is not computed (gravity unused)
  double damping = 0.0;        // local (Cundall) damping coefficient, 0 = off
  bool fold_ghosts = true;     // slip/fixed walls by the method of images (boundary.hpp fold_ghosts)
  // Geostatic stage: until `release_time` (s) a frictionless gate holds the material
  // on the low side of x = gate_x (m; NaN = no gate: nodes at x >= gate_x get
  // v_x <= 0) and the local damping is `geostatic_damping` instead of `damping`.
  double release_time = 0.0;
  double gate_x = std::numeric_limits<double>::quiet_NaN();
  double geostatic_damping = 0.0;
  // Volume guards (a step stops when a point breaks one): the largest |dJ/J| of one
  // step (the column collapse and slope stay below 1e-3) and the smallest det F.
  double volume_change_limit = 0.1;
  double min_volume_ratio = 0.1;
  VolumetricSmoothing volumetric_smoothing = VolumetricSmoothing::none;
  // The grid-scale mode guard (grid_mode_guard.hpp): the growth factor over its windows that stops
  // the run; 0 = off.
  double grid_mode_guard = 2.0;
  // Read by the run loop, and by step() only with land_on_schedule:
  double duration = 1.0;          // s
  double output_every = 0.0;      // s, 0 = no output
  double checkpoint_every = 0.0;  // s, 0 = no checkpoints
  // step() shortens steps to end exactly at `duration` and at output times (landing_step.hpp);
  // set by `talus run`, off for callers that step a solver on their own schedule.
  bool land_on_schedule = false;
};

template <int D>
class Solver {
 public:
  using Vec = Eigen::Matrix<double, D, 1>;

  struct Hooks {
    // In-place sum across ranks of grid arrays (called on Grid::transfer_block() or a
    // contiguous part of it, and on Grid::momentum() after the MUSL re-map). Empty = serial.
    // Every rank must call step() the same number of times (also with zero points).
    std::function<void(std::span<double>)> sum_grid;
    // Global minimum across ranks (of the stable time step). Empty = serial.
    std::function<double(double)> min_over_ranks;
    // In-place sum across ranks of a few scalars (the grid-mode guard's window sums). Empty = serial.
    std::function<void(std::span<double>)> sum_over_ranks;
    // Messages (the chosen dt). Empty = std::cout.
    std::function<void(const std::string&)> log;
  };

  Solver(Grid<D> grid, MaterialPoints<D> points, MaterialTable materials, std::unique_ptr<ShapeFunction> shape,
         std::unique_ptr<Scheme<D>> scheme, Walls<D> walls, SolverSettings settings);

  // One step of length dt() chosen from the CFL limit (capped by dt_max). Points may
  // be added, removed or reordered between steps (rebalancing): the solver keeps no
  // per-point data of its own across steps. Throws std::runtime_error naming the point
  // and suggesting a remedy when a point leaves the grid, breaks a volume guard
  // (settings volume_change_limit, min_volume_ratio) or its stress is not finite. A step that
  // throws (also from a hook) leaves the points and the clock as they were at its start
  // (restored from a backup of the fields a step changes), so what is then written is
  // a consistent state from which the same step fails again.
  void step();
  // Restores the points and the clock to the start of the last step(), which completed
  // here while another rank failed in it. Only right after that step (no points added,
  // removed or reordered since); throws std::logic_error otherwise or when called twice.
  void undo_step();
  // Local stable step: cfl * min over points of h_min / (c_p + |v_p|), s (infinity with no points).
  double stable_dt() const;
  // `dt` shortened to land on the next output time and the duration (settings().land_on_schedule).
  double landing_dt(double dt) const;
  // Whether the step of `dt` from now ends where the run reads the points (an output time, the
  // duration); always true without settings().land_on_schedule (Material::set_step_end_read).
  bool step_end_read(double dt) const;

  double time() const { return time_; }           // s
  std::uint64_t steps() const { return steps_; }
  double dt() const { return dt_; }               // s, of the last step (or the next, before the first)
  // Restart: set the clock read from a checkpoint.
  void restore_clock(double time, std::uint64_t steps) { time_ = time; steps_ = steps; }

  Grid<D>& grid() { return grid_; }
  const Grid<D>& grid() const { return grid_; }
  MaterialPoints<D>& points() { return points_; }
  const MaterialPoints<D>& points() const { return points_; }
  const MaterialTable& materials() const { return materials_; }
  const ShapeFunction& shape() const { return *shape_; }
  const Scheme<D>& scheme() const { return *scheme_; }
  const Walls<D>& walls() const { return walls_; }
  const SolverSettings& settings() const { return settings_; }
  SolverSettings& settings() { return settings_; }

  // Sums over this rank's points: kinetic energy 1/2 m |v|^2 (J; 2D: J/m), momentum.
  double kinetic_energy() const;
  Vec momentum() const;

  Hooks hooks;

  // ---- phases, called by the Scheme in its order ----
  // Mass and momentum (and, with forces, internal + gravity force) from points to nodes,
  // summed across ranks, then node velocity = momentum / mass with walls applied.
  void particles_to_grid(bool with_forces);
  // Walls on the start-of-step node velocity (particles_to_grid already does it; kept
  // for schemes that change the velocity between phases).
  void apply_walls_to_velocity();
  // Internal + gravity force only (USF, after the stress update), summed across ranks.
  void compute_grid_forces();
  // velocity_new = velocity + dt force / mass, local damping, walls.
  void grid_update(double dt);
  // Point velocity (FLIP/PIC blend, settings().flip or `flip`) and position from the
  // nodes; checks the grid bounds.
  void grid_to_particles(double dt);
  void grid_to_particles(double dt, double flip);
  // Prescribed motion (an element test): every active node's start and end velocity
  // is G x_node (D x D block of the lab velocity gradient, 1/s); walls do not act.
  void prescribe_grid_velocity(const Eigen::Matrix<double, D, D>& G);
  // MUSL: maps the updated point momentum back to the nodes into velocity_new, walls applied.
  void remap_momentum();
  // grad v from node velocities (`updated` = velocity_new, else velocity), then F,
  // volume, and stress through the material. Plane strain keeps grad v's z row/column zero.
  // With settings().volumetric_smoothing = nodal the volumetric part of grad v is
  // replaced by its nodal average first (smooth_volumetric_rate).
  // Every point is updated; the points that failed (a volume guard, a material's
  // std::runtime_error, a non-finite stress) are reported after the loop in one
  // std::runtime_error naming the first of them (id and position) and their count.
  void update_stress(double dt, bool updated);

 private:
  // Node indices, weights and gradients of one point, computed once per step at the
  // start-of-step positions (the grid is Lagrangian within a step).
  struct Stencil {
    static constexpr int kMax = D == 2 ? kMaxSupport * kMaxSupport : kMaxSupport * kMaxSupport * kMaxSupport;
    int count = 0;
    std::array<std::uint32_t, kMax> node{};
    std::array<double, kMax> w{};
    std::array<Vec, kMax> grad{};  // dN/dx, 1/m
    // The uGIMP side volume0^(1/D) of the volume0 it was taken of (a pow per point per step
    // otherwise); NaN: none yet. Compared, not trusted, as points migrate between slots.
    double volume0 = std::numeric_limits<double>::quiet_NaN(), side = 0.0;
  };
  void stencil(std::size_t p, Stencil& s) const;
  // VolumetricSmoothing::nodal: each point's grad_v gets the volumetric part of the
  // smoothed rate, tr(G) -> sum_I N_Ip theta_I with theta_I = sum_p N_Ip m_p tr(G_p) /
  // sum_p N_Ip m_p (the grid's force array holds the two sums: free in this phase).
  // Conserves sum_p m_p tr(G_p) exactly (partition of unity) and leaves an affine
  // velocity field's rate unchanged.
  void smooth_volumetric_rate();
  // grid_update's local damping (coefficient alpha) on the unbalanced force the points see.
  void damp_locally(double alpha, double dt);
  // Walls, and the gate while the geostatic stage lasts, on node velocities (D per node).
  void constrain(std::span<double> v) const;
  bool geostatic() const { return !time_reached(time_, settings_.release_time); }
  // F, volume, stress and cost of point p from its grad_v; returns why it failed ("" when it did not).
  std::string update_point(std::size_t p, double dt);
  // "material point <id> at (<x>) m", for messages.
  std::string describe(std::size_t p) const;
  // Why point p breaks a volume guard (det F = J after a step that changed it by dJ/J),
  // with advice that fits the cause; and why it left the grid through `x_new`.
  std::string volume_failure(std::size_t p, double J, double dJ, double dt) const;
  std::string left_grid_failure(std::size_t p, const Vec& x_new, const Vec& x_old) const;
  // " it moves at |v| m/s, N times the material's P-wave speed c m/s" when |v| > c, else "".
  std::string faster_than_waves(std::size_t p) const;
  // Closes the grid-mode guard's window when it is full (a collective: every rank steps alike);
  // throws std::runtime_error when the mode grows.
  void check_grid_mode();
  std::vector<Stencil> stencils_;  // grows with the point count, never shrinks

  // The per-point fields a step changes (all others are fixed per point), copied at the
  // start of each step: ~30 doubles per point, no allocation once sized. Heavy states
  // are copied with MaterialState::copy_from (clone() when unsupported).
  struct Backup {
    bool valid = false;
    std::vector<std::uint64_t> id;  // to check that the points are the same ones
    std::vector<double> position, velocity, deformation_gradient, velocity_gradient, stress, volume, cost,
        state_values;
    std::vector<std::unique_ptr<MaterialState>> state_object;
    double time = 0, dt = 0;
    std::uint64_t steps = 0;
  };
  void save_backup();
  void restore_backup();
  Backup backup_;

  Grid<D> grid_;
  MaterialPoints<D> points_;
  MaterialTable materials_;
  std::unique_ptr<ShapeFunction> shape_;
  std::unique_ptr<Scheme<D>> scheme_;
  Walls<D> walls_;
  SolverSettings settings_;
  double time_ = 0, dt_ = 0;
  std::uint64_t steps_ = 0;
  bool dt_logged_ = false;
  GridModeGuard guard_;
};

extern template class Solver<2>;
extern template class Solver<3>;

}  // namespace talus::mpm
