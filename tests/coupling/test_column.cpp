// The default scene's column (cases/collapse/column_2d.toml) stands before it is
// released: after the geostatic stage the points are nearly at rest and the
// vertical stress of the interior points is the overburden -ρ g (H - y), the
// static equilibrium of a column on a base, computed here from the points' own
// masses and positions.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <vector>

#include "coupling/dem_rve_keys.hpp"
#include "coupling/dem_rve_material.hpp"
#include "mpm/build_solver.hpp"
#include "mpm/scene_keys.hpp"
#include "tests/coupling/coupled_scene_schema.hpp"
#include "tests/golden_summary.hpp"

using namespace talus;

namespace {

// How well a column stands at the end of its geostatic stage: its fastest point and the median
// misfit |s_yy / overburden - 1| of the interior points (not in the top two rows, not next to the
// gate), the overburden the weight of the material above per unit width, from the bulk density.
struct Standing {
  double vmax = 0.0, median = 0.0;
  std::size_t interior = 0;
};

Standing standing(const mpm::Solver<2>& solver, const scene::Scene& scene) {
  const auto& p = solver.points();
  const double h = scene.reals("grid.spacing")[0];
  Standing s;
  double top = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    top = std::max(top, p.x(i)[1]);
    s.vmax = std::max(s.vmax, p.v(i).norm());
  }
  const double H = top + 0.5 * h;  // one point per cell: the surface lies half a cell above the top points
  std::vector<double> misfit;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double x = p.x(i)[0], y = p.x(i)[1];
    if (y > H - 2 * h || x > scene.real("geostatic.gate_x") - h) continue;
    const double rho = p.mass[i] / p.volume[i];
    const double overburden = -rho * 9.81 * (H - y);
    misfit.push_back(std::abs(p.sigma(i)(1, 1) / overburden - 1.0));
  }
  s.interior = misfit.size();
  if (misfit.empty()) return s;
  std::nth_element(misfit.begin(), misfit.begin() + static_cast<long>(misfit.size() / 2), misfit.end());
  s.median = misfit[misfit.size() / 2];
  std::cout << "column stands: max |v| = " << s.vmax << " m/s, median |s_yy / overburden - 1| = " << s.median
            << " over " << s.interior << " interior points\n";
  return s;
}

}  // namespace

TEST(ColumnCollapse, DefaultColumnStandsBeforeRelease) {
  coupling::register_dem_rve();
  const scene::Scene scene =
      scene::Scene::load(talus::test::coupled_scene_schema(), std::string(TALUS_SOURCE_DIR) + "/cases/collapse/column_2d.toml");
  auto solver = mpm::build_solver_of<2>(scene);
  const double release = scene.real("geostatic.duration");
  mpm::run_serial(*solver, release);
  const Standing s = standing(*solver, scene);
  // At rest: free fall over the stage would reach g t = 0.5 m/s.
  EXPECT_LT(s.vmax, 0.02) << "the column still moves at the release";
  ASSERT_GT(s.interior, 50u);
  EXPECT_LE(s.median, 0.10);

  // Regression: 0.05 s after the release (the collapse under way), a golden summary.
  const auto& p = solver->points();
  mpm::run_serial(*solver, release + 0.05);
  double front = 0.0, height = 0.0, ke = 0.0, mass = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    front = std::max(front, p.x(i)[0]);
    height = std::max(height, p.x(i)[1]);
    ke += 0.5 * p.mass[i] * p.v(i).squaredNorm();
    mass += p.mass[i];
  }
  compare_golden("tests/coupling/golden/column_2d_short.txt",
                 {{"front_m", front}, {"top_m", height}, {"kinetic_energy_J_per_m", ke}, {"mass_kg_per_m", mass}});
}

// Its Drucker-Prager twin (cases/collapse/column_2d_dp.toml: the stiff packing's density and
// modulus, the same stage) stands as well: measured max |v| 2.4e-4 m/s, median misfit 0.019.
// The former soft twin (E 4.24e5 Pa, damping 0.3) was still swinging: 0.019 m/s, 0.48.
TEST(ColumnCollapse, DruckerPragerTwinStandsBeforeRelease) {
  const scene::Scene scene =
      scene::Scene::load(talus::test::coupled_scene_schema(), std::string(TALUS_SOURCE_DIR) + "/cases/collapse/column_2d_dp.toml");
  auto solver = mpm::build_solver_of<2>(scene);
  mpm::run_serial(*solver, scene.real("geostatic.duration"));
  const Standing s = standing(*solver, scene);
  EXPECT_LT(s.vmax, 0.02) << "the column still moves at the release";
  ASSERT_GT(s.interior, 50u);
  EXPECT_LE(s.median, 0.10);
}
