// Geostatic stage: a gate holds a column under gravity until the release time,
// then the column spreads. Independent expectations: no point passes the gate
// while it stands; a column released at t = 0 (no stage) is already past it by then.
#include <gtest/gtest.h>

#include <algorithm>

#include "load_case.hpp"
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
