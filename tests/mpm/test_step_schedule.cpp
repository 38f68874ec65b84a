// Solver::step tells the materials, before each step, whether its end is read (an output time
// k * output.every or the duration): a material may then leave out what only such a reader
// needs (the RVEs' substep means). Checked against the output times computed here.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "mpm/materials/linear_elastic.hpp"
#include "mpm/solver.hpp"

using namespace talus::mpm;

namespace {

// Linear elastic, recording each set_step_end_read(): the flag of every step, in order.
class Recorder final : public Material {
 public:
  explicit Recorder(std::vector<int>& flags) : flags_(flags) {}
  std::string_view type() const override { return "test_recorder"; }
  Matrix3d update(const Matrix3d& G, double dt, const Matrix3d& s, StateRef st) const override {
    return elastic_.update(G, dt, s, st);
  }
  double wave_speed(double rho, const StateRef& st) const override { return elastic_.wave_speed(rho, st); }
  void set_step_end_read(bool read) const override { flags_.push_back(read ? 1 : 0); }

 private:
  std::vector<int>& flags_;
  LinearElastic elastic_{1e6, 0.3};
};

// A falling block of 16 points on 8 x 8 cells, stepped to `duration` with dt_max `dt`.
std::unique_ptr<Solver<2>> falling_block(std::vector<int>& flags, double duration, double every, double dt,
                                         bool on_schedule) {
  Grid<2> grid(Eigen::Vector2d::Constant(-1.0), Eigen::Vector2d::Constant(0.25), {8, 8});
  MaterialTable mats;
  mats.push_back(std::make_unique<Recorder>(flags));
  MaterialPoints<2> pts;
  for (int p = 0; p < 16; ++p) {
    MaterialPoints<2>::Init in;
    in.id = std::uint64_t(p);
    in.position << -0.3 + 0.2 * (p % 4), -0.3 + 0.2 * (p / 4);
    in.mass = 1.0;
    in.volume = 0.01;
    pts.append(in, mats);
  }
  SolverSettings st;
  st.gravity << 0, -9.81, 0;
  st.dt_max = dt;
  st.duration = duration;
  st.output_every = every;
  st.land_on_schedule = on_schedule;
  Walls<2> walls;  // slip walls: the block stays inside
  auto s = std::make_unique<Solver<2>>(std::move(grid), std::move(pts), std::move(mats), make_shape_function("bspline2"),
                                       make_scheme<2>("musl"), walls, st);
  s->hooks.log = [](const std::string&) {};
  return s;
}

TEST(StepSchedule, MaterialsAreToldExactlyWhichStepsEndAtAnOutputOrTheEnd) {
  // dt_max 1.3e-3 s does not divide output.every = 0.01 s, nor the duration 0.035 s (no multiple of it).
  const double duration = 0.035, every = 0.01;
  std::vector<int> flags;
  auto s = falling_block(flags, duration, every, 1.3e-3, true);
  std::vector<double> ends;
  while (s->time() < duration * (1 - 1e-12)) {
    s->step();
    ends.push_back(s->time());
  }
  ASSERT_EQ(flags.size(), ends.size());
  int read = 0;
  for (std::size_t k = 0; k < ends.size(); ++k) {
    // An output time k * every (the step lands on it to round-off), or the end.
    const double t = ends[k], nearest = std::round(t / every) * every;
    const bool at_output = std::abs(t - nearest) <= 1e-12 * every && nearest > 0;
    const bool at_end = std::abs(t - duration) <= 1e-12 * duration;
    EXPECT_EQ(flags[k], at_output || at_end ? 1 : 0) << "step " << k << " ends at t = " << t;
    read += flags[k];
  }
  EXPECT_EQ(read, 4);  // 0.01, 0.02, 0.03 and the end 0.035
  EXPECT_GT(ends.size(), 25u);  // (most steps are not read)

  // A caller on its own schedule may read any step: every one is read.
  flags.clear();
  auto free_running = falling_block(flags, duration, every, 1.3e-3, false);
  for (int k = 0; k < 10; ++k) free_running->step();
  EXPECT_EQ(flags, std::vector<int>(10, 1));
}

}  // namespace
