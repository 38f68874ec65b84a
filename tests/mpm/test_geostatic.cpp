// Geostatic stage: a gate holds a column under gravity until the release time,
// then the column spreads. Independent expectations: no point passes the gate
// while it stands; a column released at t = 0 (no stage) is already past it by then.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "load_case.hpp"
#include "tests/mpm/scene_fixture.hpp"
#include "mpm/build_solver.hpp"

using namespace talus;

namespace {

// The largest x of a point (m) and the largest speed (m/s) after running to `until`.
std::pair<double, double> front_after(const std::vector<std::string>& sets, double until) {
  auto solver = mpm::build_solver_of<2>(load_case("cases/collapse/column_dp_2d.toml", sets));
  mpm::run_serial(*solver, until);
  const auto& p = solver->points();
  double front = 0.0, speed = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    front = std::max(front, p.x(i)[0]);
    speed = std::max(speed, p.v(i).norm());
  }
  return {front, speed};
}

}  // namespace

TEST(Geostatic, GateHoldsTheColumnUntilReleaseThenItSpreads) {
  const std::vector<std::string> coarse = {"grid.spacing=[0.02]", "grid.cells=[50, 23]", "bodies.0.points_per_cell=1"};
  auto with = [&](std::vector<std::string> extra) {
    extra.insert(extra.end(), coarse.begin(), coarse.end());
    return extra;
  };
  // The column's points start at x <= 0.19 (one point per 2 cm cell, at cell centres).
  const auto held = front_after(with({"geostatic.duration=0.2", "geostatic.gate_x=0.2", "geostatic.damping=0.5"}), 0.2);
  EXPECT_LE(held.first, 0.2) << "a point passed the gate while it stood";
  // Damped and held: the column settles (the free-fall speed after 0.2 s would be ~2 m/s).
  EXPECT_LT(held.second, 0.05);
  const auto free = front_after(with({}), 0.2);
  EXPECT_GT(free.first, 0.25) << "without a gate the column collapses within 0.2 s";
  const auto released = front_after(with({"geostatic.duration=0.2", "geostatic.gate_x=0.2", "geostatic.damping=0.5"}), 0.4);
  EXPECT_GT(released.first, 0.25) << "after the release the column spreads";
}

TEST(Geostatic, GateOutsideTheGridIsRefusedNamingTheKey) {
  try {
    mpm::build_solver_of<2>(load_case("cases/collapse/column_dp_2d.toml", {"geostatic.duration=0.1", "geostatic.gate_x=5"}));
    FAIL() << "accepted a gate outside the grid";
  } catch (const scene::SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("geostatic.gate_x"), std::string::npos) << e.what();
  }
}

// A gate holds a body at its face: one through the body (here the middle of the 0.2 m
// column) would cut it in two, and is refused naming the key and the body's extent;
// at the face itself it is the scene's own gate. check_scene_before_materials (what
// talus prepare runs) refuses it the same way.
TEST(Geostatic, GateThroughABodyIsRefusedNamingTheKey) {
  const auto scene = load_case("cases/collapse/column_dp_2d.toml", {"geostatic.duration=0.1", "geostatic.gate_x=0.1"});
  for (int k = 0; k < 2; ++k) {
    try {
      if (k == 0) mpm::build_solver_of<2>(scene);
      else mpm::check_scene_before_materials(scene);
      FAIL() << "accepted a gate through the column";
    } catch (const scene::SceneError& e) {
      EXPECT_NE(std::string(e.what()).find("key 'geostatic.gate_x': 0.1 m lies inside body 0 (x from 0 to 0.2 m)"),
                std::string::npos)
          << e.what();
    }
  }
  EXPECT_NO_THROW(
      mpm::build_solver_of<2>(load_case("cases/collapse/column_dp_2d.toml", {"geostatic.duration=0.1", "geostatic.gate_x=0.2"})));
}

// The default column's grid and stage (cases/collapse/column_2d.toml: 8 cells across, one point
// per cell, bspline2, MUSL, gate, rough base, 0.05 s damped) with a stiff elastic material
// (constrained modulus ~5.7e6 Pa, that of the stiff-contact RVEs): once at rest, a laterally
// confined column's sigma_yy is the weight above, -rho g (H - y), whatever E and nu.
// Before the damping acted on the force the points see, grid_update's alpha |f_node| on the
// nodal checkerboard of one point per cell held this column above its overburden: at this
// damping 0.5 mean ratio 1.075 (median misfit 0.094); at the scene's former 0.3, 1.15 (rows
// alternating 1.15 / 1.11, the base carrying 359 N/m of a 313.5 N/m weight).
TEST(Geostatic, StiffElasticColumnOfTheDefaultGridCarriesItsOverburden) {
  const std::string text = R"(
[time]
duration = 0.05
cfl = 0.4
[geostatic]
duration = 0.05
gate_x = 0.1
damping = 0.5
[grid]
origin = [0.0, 0.0]
spacing = [0.0125]
cells = [40, 20]
[mpm]
shape_function = "bspline2"
scheme = "musl"
flip = 0.99
[boundary]
x_min = { type = "slip" }
y_min = { type = "friction", friction = 0.5 }
[[materials]]
name = "stiff"
type = "linear_elastic"
youngs_modulus = 4.24e6
poisson_ratio = 0.3
[[bodies]]
shape = "box"
min = [0.0, 0.0]
max = [0.1, 0.2]
material = "stiff"
density = 1598.0
points_per_cell = 1
)";
  auto solver = quiet_solver<2>(scene_of_text(text, "stiff_column.toml"));
  mpm::run_serial(*solver, 0.05);
  const auto& p = solver->points();
  const double h = 0.0125, rho = 1598.0, g = 9.81;
  double top = 0, vmax = 0;
  for (std::size_t i = 0; i < p.size(); ++i) top = std::max(top, p.x(i)[1]), vmax = std::max(vmax, p.v(i).norm());
  const double H = top + 0.5 * h;
  // Interior points as in ColumnCollapse.DefaultColumnStandsBeforeRelease (not the top two rows, not by the gate).
  std::vector<double> misfit;
  double ratio = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double x = p.x(i)[0], y = p.x(i)[1];
    if (y > H - 2 * h || x > 0.1 - h) continue;
    const double r = p.sigma(i)(1, 1) / (-rho * g * (H - y));
    ratio += r;
    misfit.push_back(std::abs(r - 1));
  }
  ASSERT_EQ(misfit.size(), 98u);
  ratio /= double(misfit.size());
  std::nth_element(misfit.begin(), misfit.begin() + 49, misfit.end());
  std::printf("stiff elastic column: max |v| %.3g m/s, mean sigma_yy/overburden %.4f, median |misfit| %.4f\n", vmax, ratio,
              misfit[49]);
  EXPECT_LT(vmax, 0.02);  // at rest: free fall over the stage would reach 0.5 m/s
  // The mean over 14 rows (an even number) cancels the even/odd split that one point per cell
  // leaves between point rows (+-3 % at depth, a mode no point feels); 3 %: that split's residue
  // (the base then carries 2.8 % more than the weight, measured), a fifth of the bias fixed.
  EXPECT_NEAR(ratio, 1.0, 0.03);
  EXPECT_LE(misfit[49], 0.05);
}
