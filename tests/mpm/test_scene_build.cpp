// Scenes to solvers: geometry to points, key errors, and the collapse and slope scenes
// on coarse meshes.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "mpm/build_solver.hpp"
#include "mpm/scene_keys.hpp"
#include "tests/golden_summary.hpp"
#include "tests/mpm/scene_fixture.hpp"

using namespace talus;
using namespace talus::mpm;

namespace {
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

TEST(SceneBuild, CollapseColumnCoarse) {
  // Coarse mesh (h = 2 cm) version of cases/collapse/column_dp_2d.toml.
  const scene::Scene sc = load_case("cases/collapse/column_dp_2d.toml",
                               {"grid.spacing=[0.02]", "grid.cells=[50,23]", "time.duration=1.0"});
  auto s = quiet_solver<2>(sc);
  const double m0 = total_mass(*s);
  run_serial(*s, 1.0);
  double top = 0;
  for (std::size_t p = 0; p < s->points().size(); ++p) top = std::max(top, s->points().x(p)[1]);
  std::printf("collapse: front %.3f m top %.3f m KE %.3e J/m steps %lu\n", front(*s), top, s->kinetic_energy(),
              (unsigned long)s->steps());
  EXPECT_DOUBLE_EQ(total_mass(*s), m0);  // points carry fixed masses: exact
  // Deposit at rest: kinetic energy below 1e-4 of the potential energy released (~ m g H / 4).
  EXPECT_LT(s->kinetic_energy(), 1e-4 * m0 * 9.81 * 0.1);
  // Run-out (L_f - L0)/L0 against experiments, ~1.2 a = 2.4 for a = 2 (Lube et al. 2005,
  // Lajeunesse et al. 2005); the band allows for the coarse mesh and a rate-independent model.
  const double L0 = 0.2, runout = (front(*s) - L0) / L0;
  EXPECT_GT(runout, 1.5);
  EXPECT_LT(runout, 3.0);
  EXPECT_LT(top, 0.8 * 0.4);  // the column has slumped
  compare_golden("tests/mpm/golden/column_dp_2d_coarse.txt", {{"runout_m", front(*s)},
                                             {"final_height_m", top},
                                             {"kinetic_energy_J_per_m", s->kinetic_energy()},
                                             {"mass_kg_per_m", total_mass(*s)}});
}

TEST(SceneBuild, SlopeFailsCoarse) {
  const scene::Scene sc = load_case("cases/slope/slope_dp_2d.toml",
                               {"grid.spacing=[0.05]", "grid.cells=[70,32]", "time.duration=0.6"});
  auto s = quiet_solver<2>(sc);
  std::vector<double> x0 = s->points().position;
  run_serial(*s, 0.6);
  double worst = 0;
  for (std::size_t k = 0; k < x0.size(); ++k) worst = std::max(worst, std::abs(s->points().position[k] - x0[k]));
  std::printf("slope: largest displacement %.3f m after %.2f s\n", worst, s->time());
  // An elastic slope would settle by ~ rho g H^2 / E ~ 4 mm; failure moves the crest by decimetres.
  EXPECT_GT(worst, 0.1);
  // Then on to the scene's 1.5 s, by which the slide has stopped (kinetic energy < 1 % of
  // its ~160 J/m peak), for the golden summary: crest height (highest point), toe (furthest
  // point above the foundation, y > 0.5 m + half a cell), largest displacement.
  run_serial(*s, 1.5);
  worst = 0;
  for (std::size_t k = 0; k < x0.size(); ++k) worst = std::max(worst, std::abs(s->points().position[k] - x0[k]));
  double crest = 0, toe = 0;
  for (std::size_t p = 0; p < s->points().size(); ++p) {
    const auto x = s->points().x(p);
    crest = std::max(crest, x[1]);
    if (x[1] > 0.5 + 0.025) toe = std::max(toe, x[0]);
  }
  compare_golden("tests/mpm/golden/slope_dp_2d_coarse.txt", {{"largest_displacement_m", worst},
                                            {"crest_height_m", crest},
                                            {"toe_m", toe},
                                            {"kinetic_energy_J_per_m", s->kinetic_energy()},
                                            {"mass_kg_per_m", total_mass(*s)}});
}

TEST(SceneBuild, BadInputNamesTheKey) {
  auto err = [](const std::vector<std::string>& sets) {
    try {
      build_solver(load_case("cases/collapse/column_dp_2d.toml", sets));
    } catch (const scene::SceneError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(err({"bodies.0.material=clay"}).find("bodies.0.material"), std::string::npos);
  EXPECT_NE(err({"materials.0.type=hypoplastic"}).find("materials.0.type"), std::string::npos);
  EXPECT_NE(err({"grid.origin=[0,0,0]"}).find("grid.origin"), std::string::npos);
  EXPECT_NE(err({"bodies.0.max=[2.0,0.4]"}).find("bodies.0"), std::string::npos);
}

TEST(SceneBuild, BoxAndPolygonPointCounts) {
  // A 0.2 x 0.4 box on 1 cm cells with 2x2 points per cell: 20 * 40 * 4 points, each of a quarter cell.
  auto s = build_solver_of<2>(load_case("cases/collapse/column_dp_2d.toml"));
  EXPECT_EQ(s->points().size(), 3200u);
  EXPECT_NEAR(s->points().volume[0], 0.25e-4, 1e-18);
  // The slope polygon's area: 3.5 * 0.5 + trapezoid (1.5 + 1.0) / 2 * 1.0 = 3.0 m^2; sub-cells of
  // (0.0125 m)^2, so 19200 points up to the cut sub-cells along the slanted face (~ perimeter / sub-cell).
  auto t = build_solver_of<2>(load_case("cases/slope/slope_dp_2d.toml"));
  EXPECT_NEAR(double(t->points().size()), 3.0 / (0.0125 * 0.0125), 60.0);
}

TEST(SceneBuild, DruckerPragerTwinOfTheDefaultColumnHasItsPointsAndMass) {
  // cases/collapse/column_2d_dp.toml: the default column's 0.1 x 0.2 m body, one point per
  // 1.25 cm cell (8 x 16 = 128, as the coupled scene), at the packing's bulk density 1590 kg/m^3.
  auto s = build_solver_of<2>(load_case("cases/collapse/column_2d_dp.toml"));
  ASSERT_EQ(s->points().size(), 128u);
  double mass = 0.0;
  for (std::size_t p = 0; p < s->points().size(); ++p) mass += s->points().mass[p];
  EXPECT_NEAR(mass, 1590.0 * 0.1 * 0.2, 1e-9);  // kg per metre of depth
}
