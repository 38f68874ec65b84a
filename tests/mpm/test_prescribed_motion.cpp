// Prescribed motion (mpm.motion = "prescribed", an element test): every node moves
// with v = G(t) x. Independent expectations: the grad v each point gets from the
// nodes is G (shape functions reproduce linear fields), the points follow the
// affine map x -> (I + G dt) x of each step, a linear-elastic point's stress is
// Hooke's law of the accumulated strain, and stages end exactly on their times.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "mpm/build_solver.hpp"
#include "mpm/scene_keys.hpp"
#include "scene/scene.hpp"

using namespace talus;

namespace {

// A 2D block of linear-elastic points on a grid around the origin.
const char* const kScene = R"(
[time]
duration = 0.3
dt_max = 1.0e-3
[grid]
origin = [-1.0, -1.0]
spacing = [0.1]
cells = [20, 20]
[mpm]
motion = "prescribed"
shape_function = "SHAPE"
[[motion.stages]]
duration = 0.1
velocity_gradient = [[0.0, 0.5, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
[[motion.stages]]
duration = 0.15
velocity_gradient = [[-0.2, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.0]]
[[materials]]
name = "steel"
type = "linear_elastic"
youngs_modulus = 1.0e6
poisson_ratio = 0.25
[[bodies]]
shape = "box"
min = [-0.3, -0.2]
max = [0.3, 0.2]
material = "steel"
density = 1000.0
points_per_cell = 2
)";

scene::Scene scene_with(const std::string& shape, const std::vector<std::string>& sets = {}) {
  std::string text = kScene;
  text.replace(text.find("SHAPE"), 5, shape);
  return scene::Scene::parse(mpm::scene_schema(), text, "prescribed motion test", sets);
}

}  // namespace

TEST(PrescribedMotion, EveryPointGetsTheVelocityGradientAndFollowsTheAffineMap) {
  for (const char* shape : {"linear", "ugimp", "bspline2"}) {
    auto solver = mpm::build_solver_of<2>(scene_with(shape));
    auto& pts = solver->points();
    std::vector<Eigen::Vector2d> expected(pts.size());
    for (std::size_t p = 0; p < pts.size(); ++p) expected[p] = pts.x(p);
    Eigen::Matrix2d G;
    G << 0.0, 0.5, 0.0, 0.0;
    for (int k = 0; k < 20; ++k) {  // inside stage 1 (0.02 s of its 0.1 s)
      solver->step();
      for (std::size_t p = 0; p < pts.size(); ++p) {
        expected[p] += solver->dt() * G * expected[p];
        // Round-off of sum_I (G x_I) dN_I/dx: |x| / h ~ 10 times the unit round-off.
        EXPECT_NEAR((pts.grad_v(p).topLeftCorner<2, 2>() - G).norm(), 0.0, 1e-13) << shape << " point " << p;
        EXPECT_NEAR((pts.x(p) - expected[p]).norm(), 0.0, 1e-13) << shape << " point " << p;
      }
    }
  }
}

TEST(PrescribedMotion, StagesEndOnTheirTimesAndTheGridRestsAfterTheLast) {
  auto solver = mpm::build_solver_of<2>(scene_with("linear"));
  std::vector<double> times;
  while (solver->time() < 0.3 * (1 - 1e-12)) {
    solver->step();
    times.push_back(solver->time());
  }
  auto reached = [&](double t) {
    for (double s : times)
      if (std::abs(s - t) < 1e-15) return true;
    return false;
  };
  EXPECT_TRUE(reached(0.1)) << "a step ends at the end of stage 1";
  EXPECT_TRUE(reached(0.25)) << "a step ends at the end of stage 2";
  // After the stages: no motion, grad v = 0.
  const auto& pts = solver->points();
  for (std::size_t p = 0; p < pts.size(); ++p) EXPECT_EQ(pts.grad_v(p).norm(), 0.0);
}

TEST(PrescribedMotion, LinearElasticStressIsHookesLawOfTheImposedStrain) {
  // Stage 2 alone (a pure stretch, no spin): small strain eps = D t, plane strain.
  auto solver = mpm::build_solver_of<2>(scene_with("linear", {"motion.stages.0.duration=1e-9"}));
  while (solver->time() < 0.1) solver->step();
  const double t = solver->time() - 1e-9;
  const double E = 1.0e6, nu = 0.25, lambda = E * nu / ((1 + nu) * (1 - 2 * nu)), mu = E / (2 * (1 + nu));
  // Logarithmic strains of the stretches exp(D t) equal D t; the rate form integrates to
  // them up to O(dt) (forward Euler of the volume): 1e-3 relative at dt = 1e-3 s.
  const double exx = -0.2 * t, eyy = 0.1 * t;
  const double sxx = lambda * (exx + eyy) + 2 * mu * exx, syy = lambda * (exx + eyy) + 2 * mu * eyy;
  const auto& pts = solver->points();
  for (std::size_t p = 0; p < pts.size(); ++p) {
    EXPECT_NEAR(pts.sigma(p)(0, 0), sxx, 2e-3 * std::abs(sxx)) << "point " << p;
    EXPECT_NEAR(pts.sigma(p)(1, 1), syy, 2e-3 * std::abs(sxx)) << "point " << p;
  }
}

TEST(PrescribedMotion, KeysOfTheMomentumBalanceAndOutOfPlaneRatesAreRefused) {
  auto refused = [](const std::vector<std::string>& sets, const std::string& key) {
    try {
      mpm::build_solver_of<2>(scene_with("linear", sets));
    } catch (const scene::SceneError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
      return;
    }
    ADD_FAILURE() << "accepted " << key;
  };
  refused({"mpm.flip=0.5"}, "mpm.flip");
  refused({"geostatic.duration=0.1"}, "geostatic.duration");
  refused({"motion.stages.0.velocity_gradient=[[0.0,0.0,1.0],[0.0,0.0,0.0],[0.0,0.0,0.0]]"},
          "motion.stages.0.velocity_gradient");
}
