// Volume guards: a step that changes a point's volume by more than
// mpm.volume_change_limit, or takes det F below mpm.min_volume_ratio, stops with the
// point, its position and advice that fits the cause; so does a point leaving the grid.
// The failing step leaves the state at its start (no volume is lost silently).
#include <gtest/gtest.h>

#include <numeric>
#include <string>
#include <vector>

#include "mpm/build_solver.hpp"
#include "tests/mpm/scene_fixture.hpp"

using namespace talus;
using namespace talus::mpm;

namespace {

// An elastic block (c = 36.7 m/s: E = 1e6 Pa, nu = 0.3, 1000 kg/m^3) in a 1 m x 0.5 m
// grid of 5 cm cells, no gravity; tests add bodies and walls with --set style overrides.
const char* kBox = R"(
[time]
duration = 1.0
[grid]
origin = [0.0, 0.0]
spacing = [0.05]
cells = [20, 10]
[mpm]
gravity = [0.0, 0.0]
[[materials]]
name = "block"
type = "linear_elastic"
youngs_modulus = 1.0e6
poisson_ratio = 0.3
[[bodies]]
min = [0.2, 0.1]
max = [0.4, 0.3]
material = "block"
density = 1000.0
)";

std::unique_ptr<Solver<2>> box(const std::vector<std::string>& sets, const char* extra = "") {
  return quiet_solver<2>(scene_of_text(std::string(kBox) + extra, "box.toml", sets));
}

double total_volume(const Solver<2>& s) {
  return std::accumulate(s.points().volume.begin(), s.points().volume.end(), 0.0);
}

// Steps until step() throws (at most `steps`); returns the message ("" if none).
std::string failure(Solver<2>& s, int steps) {
  for (int i = 0; i < steps; ++i) {
    try {
      s.step();
    } catch (const std::runtime_error& e) {
      return e.what();
    }
  }
  return "";
}

bool has(const std::string& message, const std::string& part) { return message.find(part) != std::string::npos; }

}  // namespace

TEST(VolumeGuard, MotionFasterThanTheWavesStopsTheFirstStep) {
  // The issue's case: the column thrown at 1e6 m/s against its slip wall lost 99.94 % of
  // its volume (0.08 -> 4.8e-5 m^2) without a word; the first step now changes the
  // trailing points' volume by ~39 % and stops, naming the cause.
  const scene::Scene sc = load_case("cases/collapse/column_dp_2d.toml", {"bodies.0.velocity=[1e6, 0.0]"});
  auto s = quiet_solver<2>(sc);
  const double v0 = total_volume(*s);
  const std::string m = failure(*s, 1000);
  EXPECT_TRUE(has(m, "material point ") && has(m, " at (")) << m;
  EXPECT_TRUE(has(m, "in one step (limit mpm.volume_change_limit = 10 %)")) << m;
  EXPECT_TRUE(has(m, "times the material's P-wave speed")) << m;
  EXPECT_TRUE(has(m, "bodies.*.velocity")) << m;
  EXPECT_FALSE(has(m, "use a smaller time.cfl")) << m;  // it would not help
  EXPECT_EQ(s->steps(), 0u);
  EXPECT_EQ(total_volume(*s), v0);  // restored: the body keeps its 0.08 m^2
  EXPECT_NEAR(v0, 0.08, 1e-12);     // sum of 3200 equal point volumes: round-off only
}

TEST(VolumeGuard, ShockTooFastForTheStepSuggestsASmallerCfl) {
  // Two blocks meeting head-on at +-18 m/s (half the wave speed) with cfl = 1: the
  // step compresses the contact zone by more than 10 % (an unresolved shock), while each
  // point is slower than the waves. With cfl = 0.1 the same impact passes the guard.
  const char* second = R"(
[[bodies]]
min = [0.4, 0.1]
max = [0.6, 0.3]
material = "block"
density = 1000.0
velocity = [-18.0, 0.0]
)";
  auto fast = box({"bodies.0.velocity=[18.0, 0.0]", "time.cfl=1.0", "mpm.volume_change_limit=0.1"}, second);
  const std::string m = failure(*fast, 200);
  EXPECT_TRUE(has(m, "in one step (limit mpm.volume_change_limit = 10 %)")) << m;
  EXPECT_TRUE(has(m, "too fast for the step")) << m;
  EXPECT_TRUE(has(m, "use a smaller time.cfl or time.dt_max")) << m;
  auto careful = box({"bodies.0.velocity=[18.0, 0.0]", "time.cfl=0.1"}, second);
  EXPECT_EQ(failure(*careful, 200), "");
}

TEST(VolumeGuard, SteadyCompactionBelowTheFloorStops) {
  // The block resting on a fixed floor under gravity compresses by rho g h / M ~ 0.1 %
  // at its base: a floor of det F = 0.9995 is reached in small steps.
  auto s = box({"mpm.gravity=[0.0, -9.81]", "bodies.0.min=[0.2, 0.0]", "bodies.0.max=[0.4, 0.2]",
                "boundary.y_min.type=\"fixed\"", "mpm.min_volume_ratio=0.9995"});
  const std::string m = failure(*s, 5000);
  EXPECT_TRUE(has(m, "of its initial volume (limit mpm.min_volume_ratio = 0.9995)")) << m;
  EXPECT_TRUE(has(m, "compacted steadily")) << m;
}

TEST(VolumeGuard, LeavingThroughAFreeWallSaysWhichWallAndWhy) {
  // Drifting at 1 m/s (slower than the waves) out through a free x_max: the grid is too
  // small or the side should be closed; the CFL is not the cause.
  auto slow = box({"bodies.0.velocity=[1.0, 0.0]", "bodies.0.min=[0.9, 0.1]", "bodies.0.max=[0.98, 0.2]",
                   "boundary.x_max.type=\"free\""});
  std::string m = failure(*slow, 100000);
  EXPECT_TRUE(has(m, "left the grid")) << m;
  EXPECT_TRUE(has(m, "through the free wall x_max")) << m;
  EXPECT_TRUE(has(m, "enlarge the grid (grid.cells, grid.origin) or close that side (boundary.x_max.type")) << m;
  EXPECT_FALSE(has(m, "time.cfl")) << m;
  // Thrown at 1e4 m/s (uniform motion: no volume change) it leaves in a few steps; the
  // cause named is the speed.
  auto thrown = box({"bodies.0.velocity=[1e4, 0.0]", "boundary.x_max.type=\"free\""});
  m = failure(*thrown, 1000);
  EXPECT_TRUE(has(m, "through the free wall x_max")) << m;
  EXPECT_TRUE(has(m, "times the material's P-wave speed")) << m;
}
