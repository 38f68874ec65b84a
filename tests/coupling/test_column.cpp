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

TEST(ColumnCollapse, DefaultColumnStandsBeforeRelease) {
  coupling::register_dem_rve();
  const scene::Scene scene =
      scene::Scene::load(talus::test::coupled_scene_schema(), std::string(TALUS_SOURCE_DIR) + "/cases/collapse/column_2d.toml");
  auto solver = mpm::build_solver_of<2>(scene);
  const double release = scene.real("geostatic.duration");
  mpm::run_serial(*solver, release);
  const auto& p = solver->points();
  const double h = scene.reals("grid.spacing")[0];
  double top = 0.0, vmax = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    top = std::max(top, p.x(i)[1]);
    vmax = std::max(vmax, p.v(i).norm());
  }
  const double H = top + 0.5 * h;  // one point per cell: the surface lies half a cell above the top points
  // At rest: free fall over the stage would reach g t = 0.5 m/s.
  EXPECT_LT(vmax, 0.02) << "the column still moves at the release";
  // Overburden of each interior point (not in the top two rows, not next to the gate):
  // the weight of the material above it per unit width, from the bulk density.
  std::vector<double> misfit;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double x = p.x(i)[0], y = p.x(i)[1];
    if (y > H - 2 * h || x > scene.real("geostatic.gate_x") - h) continue;
    const double rho = p.mass[i] / p.volume[i];
    const double overburden = -rho * 9.81 * (H - y);
    misfit.push_back(std::abs(p.sigma(i)(1, 1) / overburden - 1.0));
  }
  ASSERT_GT(misfit.size(), 50u);
  std::nth_element(misfit.begin(), misfit.begin() + static_cast<long>(misfit.size() / 2), misfit.end());
  const double median = misfit[misfit.size() / 2];
  std::cout << "column stands: max |v| = " << vmax << " m/s, median |s_yy / overburden - 1| = " << median << " over "
            << misfit.size() << " interior points\n";
  EXPECT_LE(median, 0.10);

  // Regression: 0.05 s after the release (the collapse under way), a golden summary.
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
