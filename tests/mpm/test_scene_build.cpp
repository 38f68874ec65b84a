// Scenes to solvers: geometry to points, key errors, and the collapse and slope scenes
// on coarse meshes.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "mpm/build_solver.hpp"
#include "mpm/scene_keys.hpp"

using namespace talus;
using namespace talus::mpm;

namespace {
scene::Scene load(const std::string& rel, const std::vector<std::string>& sets = {}) {
  return scene::Scene::load(scene_schema(), std::string(TALUS_SOURCE_DIR) + "/" + rel, sets);
}
template <int D>
double total_mass(const Solver<D>& s) {
  double m = 0;
  for (double x : s.points().mass) m += x;
  return m;
}
double front(const Solver<2>& s) {
  double x = 0;
  for (std::size_t p = 0; p < s.points().size(); ++p) x = std::max(x, s.points().x(p)[0]);
  return x;
}
}  // namespace

TEST(SceneBuild, CollapseColumn) {
  const auto t0 = std::chrono::steady_clock::now();
  const scene::Scene sc = load("cases/collapse/column_dp_2d.toml", {});
  auto s = build_solver_of<2>(sc);
  s->hooks.log = [](const std::string& m) { std::printf("%s\n", m.c_str()); };
  const double m0 = total_mass(*s);
  for (double t = 0.1; t <= 1.0001; t += 0.1) {
    run_serial(*s, t);
    std::printf("t %.2f front %.4f KE %.4e\n", s->time(), front(*s), s->kinetic_energy());
  }
  std::printf("points %zu steps %lu wall %.2f s\n", s->points().size(), (unsigned long)s->steps(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  EXPECT_DOUBLE_EQ(total_mass(*s), m0);
}
