// The stress a dem_rve point hands back belongs to the end of its MPM step (the last
// substep's, docs/studies/slope_oscillation.md), checked two ways: one RVE's returned stress
// increment against its own stress measured after the step (the substeps' mean lags it by
// half a step); and a standing RVE-backed layer whose kinetic energy must not grow once the
// geostatic damping ends (the lag made it grow x~200 in 0.1 s).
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

using namespace talus;
using dem::Mat3;

TEST(StepStress, ReturnedStressFollowsTheRveToTheEndOfTheStep) {
  coupling::register_dem_rve();
  const scene::Scene scene =
      scene::Scene::load(talus::test::coupled_scene_schema(), std::string(TALUS_SOURCE_DIR) + "/tests/coupling/standing_layer.toml");
  const auto material = mpm::make_material(scene, "materials.0");
  const auto& m = static_cast<const coupling::DemRve&>(*material);
  const double M = m.packing().constrained_modulus;
  // The layer's MPM step (cfl 0.4 of 2 cm at c = sqrt(M / rho)): 39 substeps of the time-scaled RVE.
  const double dt = 0.4 * 0.02 / std::sqrt(M / *m.bulk_density());
  std::array<double, mpm::kStateValues> values{};
  const auto rest = m.make_state();
  const auto loaded = m.make_state();
  mpm::StateRef r_rest{std::span<double, mpm::kStateValues>(values), rest.get(), 1};
  mpm::StateRef r_loaded{std::span<double, mpm::kStateValues>(values), loaded.get(), 2};
  mpm::Matrix3d G = mpm::Matrix3d::Zero();
  G(1, 1) = -1e-5 / dt;  // a uniaxial (constrained) compression of 1e-5 in one step
  const Mat3 s_rest = m.update(mpm::Matrix3d::Zero(), dt, mpm::Matrix3d::Zero(), r_rest);
  const Mat3 s_loaded = m.update(G, dt, mpm::Matrix3d::Zero(), r_loaded);
  // The independent reading: each RVE's own stress at the end of the step, measured after it.
  auto end_of = [&m](mpm::MaterialState& s, const Mat3& grad_v) {
    const dem::StressAverage a =
        static_cast<coupling::RvePointState&>(s).rve().measure(m.settings().time_scale * grad_v);  // as update() drove it
    return Mat3(a.contact + a.reynolds);
  };
  const double returned = (s_loaded(1, 1) - s_rest(1, 1)) / -1e-5;
  const double end = (end_of(*loaded, G)(1, 1) - end_of(*rest, Mat3::Zero())(1, 1)) / -1e-5;
  std::cout << "tangent of one step / M: returned " << returned / M << ", the RVE's own at the step's end " << end / M
            << "\n";
  // The substeps' mean sits half a step back: 0.555 M here against 0.979 M at the end (a 43 % lag).
  // The last substep's stress is the end's but for its dashpots, which saw the step's half-kick
  // velocities where measure() sees the kicked ones: measured 1.2e-4 apart; 1 % is 1/40 of the lag.
  EXPECT_NEAR(returned / end, 1.0, 0.01);
}

TEST(StandingRveLayer, KineticEnergyDoesNotGrowAfterTheGeostaticStage) {
  coupling::register_dem_rve();
  const scene::Scene scene =
      scene::Scene::load(talus::test::coupled_scene_schema(), std::string(TALUS_SOURCE_DIR) + "/tests/coupling/standing_layer.toml");
  auto solver = mpm::build_solver_of<2>(scene);
  const double release = scene.real("geostatic.duration"), end = scene.real("time.duration");
  mpm::run_serial(*solver, release);
  const auto& p = solver->points();
  const double h = scene.reals("grid.spacing")[0];
  const double M = static_cast<const coupling::DemRve&>(*solver->materials()[0]).packing().constrained_modulus;
  double top = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) top = std::max(top, p.x(i)[1]);
  const double H = top + 0.5 * h;  // one point per cell: the surface half a cell above the top points
  // The energy a dissipative layer can still turn into motion after the release: its kinetic
  // energy then plus the elastic energy of its stress's misfit from the static overburden
  // -rho g (H - y), sum V (sigma_yy - overburden)^2 / 2M (a laterally confined column moves in
  // uniaxial strain, modulus M; the RVEs' noise counts as misfit, so this overestimates it).
  double available = solver->kinetic_energy();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double rho = p.mass[i] / p.volume[i];
    const double misfit = p.sigma(i)(1, 1) + rho * 9.81 * (H - p.x(i)[1]);
    available += p.volume[i] * misfit * misfit / (2.0 * M);
  }
  const double at_release = solver->kinetic_energy();
  double largest = 0.0;
  for (double t = release + 0.01; t < end + 1e-9; t += 0.01) {
    mpm::run_serial(*solver, t);
    largest = std::max(largest, solver->kinetic_energy());
  }
  std::cout << "standing layer: kinetic energy " << 1e3 * at_release << " mJ/m at the release, largest after it "
            << 1e3 * largest << " mJ/m, at most " << 1e3 * available << " mJ/m available\n";
  // Measured: largest / available = 0.55 here, 0.32-0.62 over packing seeds 1, 2 and 4, cfl 0.3 and
  // time_scale 1; 87 with the substeps' mean handed back (the lag's growth).
  EXPECT_LE(largest, available) << "the layer gained energy after the geostatic stage (an unstable coupling)";
}
