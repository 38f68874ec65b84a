// The grid-mode guard (mpm/grid_mode_guard.hpp) against the analytic limit of FLIP's hidden mode.
// Point x velocities alternating from cell column to cell column (one point per cell, at the cell
// centres, bspline2) are invisible to the grid: their momentum cancels at every node (the slip
// walls' images complete the pattern at the sides), so they make no strain and no force, and each
// step keeps flip times them (the PIC share takes the rest): the grid-scale mode the RVE slope grew. A mode fed at a rate r per second
// (here: the test multiplies the velocities by exp(r dt) after each step, standing in for a
// material that feeds it, docs/studies/slope_1cm_growth.md) therefore grows when
// exp(r dt) flip > 1 and decays when it is < 1: the stable step is dt* = -ln(flip) / r.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "tests/mpm/scene_fixture.hpp"

using namespace talus::mpm;

namespace {

const char* kBlock = R"(
[time]
duration = 100.0
cfl = 1.0
[grid]
origin = [0.0, 0.0]
spacing = [0.01]
cells = [24, 24]
[mpm]
shape_function = "bspline2"
scheme = "musl"
[boundary]
x_min = { type = "slip" }
x_max = { type = "slip" }
[effects]
gravity = false
[[materials]]
name = "soft"
type = "linear_elastic"
youngs_modulus = 1.0e3
poisson_ratio = 0.3
[[bodies]]
shape = "box"
min = [0.0, 0.04]
max = [0.24, 0.2]
material = "soft"
density = 1000.0
points_per_cell = 1
)";

constexpr double kFlip = 0.99;
constexpr double kStableStep = 1e-3;               // s: dt* of the feed below
const double kFeed = -std::log(kFlip) / kStableStep;  // 1/s

// A layer between slip walls whose points carry the alternating x velocities (+-1 mm/s), stepped at
// `dt` with the feed: whether the guard stopped it (and why), else the mode's growth per step.
struct Outcome {
  bool stopped = false;
  std::string why;
  double growth_per_step = 0.0;  // of the mode's energy (amplitude squared) over the last 100 steps
};

Outcome run_fed_checkerboard(double dt, int steps) {
  auto solver = quiet_solver<2>(scene_of_text(kBlock, "block.toml", {"time.dt_max=" + std::to_string(dt)}));
  auto& P = solver->points();
  std::vector<double> sign(P.size());
  for (std::size_t p = 0; p < P.size(); ++p) {
    const auto x = P.x(p);
    sign[p] = int(std::floor(x[0] / 0.01)) % 2 ? 1.0 : -1.0;
    P.v(p) << 1e-3 * sign[p], 0.0;
  }
  // The checkerboard's amplitude (m/s): the projection of the x velocities on the pattern.
  auto amplitude = [&] {
    double a = 0.0;
    for (std::size_t p = 0; p < P.size(); ++p) a += sign[p] * P.v(p)[0];
    return a / static_cast<double>(P.size());
  };
  const double feed = std::exp(kFeed * dt);
  Outcome out;
  double before = 0.0;
  try {
    for (int n = 0; n < steps; ++n) {
      if (n == steps - 100) before = amplitude();
      solver->step();
      const double more = (feed - 1.0) * amplitude();  // the feed acts on the mode alone
      for (std::size_t p = 0; p < P.size(); ++p) P.v(p)[0] += more * sign[p];
    }
  } catch (const std::runtime_error& e) {
    out.stopped = true;
    out.why = e.what();
    return out;
  }
  out.growth_per_step = std::pow(amplitude() / before, 2.0 / 100);
  return out;
}

}  // namespace

TEST(GridModeGuard, StopsAFedHiddenModePastTheAnalyticStepAndNotBelowIt) {
  // 1.25 dt*: the hidden energy grows x(exp(r dt) flip)^2 = x1.0050 per step, x7.4 over 400 steps
  // (the guard's default factor is 2).
  const Outcome fast = run_fed_checkerboard(1.25 * kStableStep, 2000);
  ASSERT_TRUE(fast.stopped) << "the guard let a growing hidden mode run: x" << fast.growth_per_step << " per step";
  EXPECT_NE(fast.why.find("grid-scale mode is growing"), std::string::npos) << fast.why;
  EXPECT_NE(fast.why.find("time.cfl"), std::string::npos) << fast.why;
  // 0.8 dt*: x0.9959 per step, to round-off (the pattern is exactly unseen: no node sees it, so
  // nothing but the PIC share acts on it).
  const Outcome slow = run_fed_checkerboard(0.8 * kStableStep, 800);  // 8 windows: room to stop
  EXPECT_FALSE(slow.stopped) << slow.why;
  const double predicted = std::pow(std::exp(kFeed * 0.8 * kStableStep) * kFlip, 2);
  EXPECT_NEAR(slow.growth_per_step, predicted, 1e-9);
  EXPECT_LT(slow.growth_per_step, 1.0);
}

TEST(GridModeGuard, ZeroTurnsItOff) {
  auto solver = quiet_solver<2>(scene_of_text(kBlock, "block.toml", {"mpm.grid_mode_guard=0"}));
  EXPECT_FALSE(solver->settings().grid_mode_guard > 0);
}

TEST(GridModeGuard, NeedsGrowthInEveryWindowAndTheLargerShare) {
  // Window means (per step) through close_window: 4 rises of x1.5 (x5.1 in all) at a share of 0.8 stop it.
  auto feed = [](GridModeGuard& g, double mean, double share) {
    for (int i = 0; i < GridModeGuard::kWindowSteps; ++i) g.add(0, 0);
    const double hidden = mean * GridModeGuard::kWindowSteps;
    return g.close_window(hidden, hidden / share, 0.0);
  };
  GridModeGuard rising;
  std::string why;
  for (int w = 0; w <= GridModeGuard::kWindows; ++w) why = feed(rising, std::pow(1.5, w), 0.8);
  EXPECT_FALSE(why.empty());
  GridModeGuard seen;  // the same growth carried by the grid (a wave, a flow): not this guard's
  why.clear();
  for (int w = 0; w <= GridModeGuard::kWindows; ++w) why = feed(seen, std::pow(1.5, w), 0.1);
  EXPECT_TRUE(why.empty());
  GridModeGuard standing;  // one window fell: noise about a level, not growth
  const double means[] = {1.0, 2.0, 1.8, 3.0, 5.0};  // (x5 over the four windows)
  for (double m : means) why = feed(standing, m, 0.8);
  EXPECT_TRUE(why.empty());
}
