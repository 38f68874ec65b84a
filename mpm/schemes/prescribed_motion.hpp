// An element test on the grid: every node moves with a prescribed affine field
// v = G(t) x instead of the momentum balance, so each point's grad v, computed from
// the nodes as in any step, is G to round-off (shape functions reproduce linear
// fields), and its material is driven along a chosen path. Forces, gravity and walls
// do not act. G is piecewise constant: stage k holds from the end of stage k-1 for
// its duration; the grid is at rest after the last stage.
#pragma once

#include <limits>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "mpm/solver.hpp"
#include "mpm/time_reached.hpp"

namespace talus::mpm {

struct MotionStage {
  double duration = 0.0;                        // s
  Eigen::Matrix3d G = Eigen::Matrix3d::Zero();  // lab velocity gradient, 1/s (row i: dv_i/dx_j)
};

template <int D>
class PrescribedMotion final : public Scheme<D> {
 public:
  explicit PrescribedMotion(std::vector<MotionStage> stages) : stages_(std::move(stages)) {
    double t = 0.0;
    for (const MotionStage& s : stages_) ends_.push_back(t += s.duration);
  }
  std::string_view name() const override { return "prescribed"; }

  void advance(Solver<D>& s, double dt) const override {
    const std::size_t k = stage_at(s.time());
    const Eigen::Matrix<double, D, D> G =
        k < stages_.size() ? stages_[k].G.topLeftCorner<D, D>().eval() : Eigen::Matrix<double, D, D>::Zero();
    s.particles_to_grid(/*with_forces=*/false);
    s.prescribe_grid_velocity(G);
    s.update_stress(dt, /*updated=*/true);
    s.grid_to_particles(dt, /*flip=*/0.0);  // the points take the prescribed velocity G x
  }

  // A step ends at the next stage boundary, so each stage's G acts for exactly its duration.
  double max_step(double time) const override {
    const std::size_t k = stage_at(time);
    return k < ends_.size() ? ends_[k] - time : std::numeric_limits<double>::infinity();
  }

 private:
  // The stage that holds at `time` (stages_.size() after the last). A time within
  // round-off of a boundary belongs to the next stage.
  std::size_t stage_at(double time) const {
    std::size_t k = 0;
    while (k < ends_.size() && time_reached(time, ends_[k])) ++k;
    return k;
  }
  std::vector<MotionStage> stages_;
  std::vector<double> ends_;  // s, end time of each stage
};

}  // namespace talus::mpm
