// The validation scenes of cases/validation as regression tests on their own (small) meshes.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "mpm/build_solver.hpp"
#include "mpm/scene_keys.hpp"
#include "tests/mpm/scene_fixture.hpp"

using namespace talus;
using namespace talus::mpm;

namespace {

// Strain energy 1/2 sigma : eps V with eps from the isotropic compliance (independent of the
// material's rate update): eps = ((1 + nu) sigma - nu tr(sigma) I) / E.
template <int D>
double strain_energy(const Solver<D>& s, double E, double nu) {
  const auto& pts = s.points();
  double w = 0;
  for (std::size_t p = 0; p < pts.size(); ++p) {
    const Matrix3d sig = pts.sigma(p);
    const Matrix3d eps = ((1 + nu) * sig - nu * sig.trace() * Matrix3d::Identity()) / E;
    w += 0.5 * (sig.array() * eps.array()).sum() * pts.volume[p];
  }
  return w;
}

// The elastic column scene `rel` (E = 1e7 Pa, nu = 0.3) run to its duration; it must have come
// to rest: kinetic energy tiny against the elastic energy.
template <int D>
std::unique_ptr<Solver<D>> column_at_rest(const std::string& rel) {
  const scene::Scene sc = load_case(rel);
  auto solver = quiet_solver<D>(sc);
  run_serial(*solver, sc.real("time.duration"));
  EXPECT_LT(solver->kinetic_energy(), 1e-3 * strain_energy(*solver, 1e7, 0.3));
  return solver;
}
}  // namespace

TEST(Validation, ElasticColumnSelfWeight) {
  const auto solver = column_at_rest<2>("cases/validation/elastic_column_2d.toml");
  const double rho = 1000, g = 9.81, H = 1.0;
  const auto& pts = solver->points();
  int checked = 0;
  for (std::size_t p = 0; p < pts.size(); ++p) {
    const double y = pts.x(p)[1];
    if (y < 0.2) continue;  // "away from the base": the fixed base layer bends the stress field within ~2 cells
    const double exact = -rho * g * (H - y);
    // 2 % as the issue asks: of the local value up to 0.8 m; above, where the exact stress
    // tends to zero at the free top, 2 % of the stress scale rho g H (the top row of points
    // sees the free-surface error of the B-spline, ~0.7 % of rho g H).
    const double tol = 0.02 * (y <= 0.8 ? std::abs(exact) : rho * g * H);
    EXPECT_NEAR(pts.sigma(p)(1, 1), exact, tol) << "point " << pts.id[p] << " at y = " << y;
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

TEST(Validation, ElasticColumnSelfWeight3D) {
  const auto solver = column_at_rest<3>("cases/validation/elastic_column_3d.toml");
  const double rho = 1000, g = 9.81, H = 1.0;
  const auto& pts = solver->points();
  int checked = 0;
  double worst = 0;
  for (std::size_t p = 0; p < pts.size(); ++p) {
    const double z = pts.x(p)[2];
    if (z < 0.2) continue;  // "away from the base", as in 2D: the fixed base bends the field within ~2 cells
    const double exact = -rho * g * (H - z);
    // 2 % as the issue asks, of the local value up to 0.8 m and of rho g H above (as in 2D).
    const double tol = 0.02 * (z <= 0.8 ? std::abs(exact) : rho * g * H);
    EXPECT_NEAR(pts.sigma(p)(2, 2), exact, tol) << "point " << pts.id[p] << " at z = " << z;
    worst = std::max(worst, std::abs(pts.sigma(p)(2, 2) - exact) / (z <= 0.8 ? std::abs(exact) : rho * g * H));
    // Lateral confinement of a laterally fixed elastic column: sigma_xx = sigma_yy = nu / (1 - nu) sigma_zz.
    EXPECT_NEAR(pts.sigma(p)(0, 0), 0.3 / 0.7 * exact, tol) << "point " << pts.id[p];
    EXPECT_NEAR(pts.sigma(p)(1, 1), 0.3 / 0.7 * exact, tol) << "point " << pts.id[p];
    ++checked;
  }
  EXPECT_GT(checked, 400);
  std::printf("column 3d: %d points checked, worst sigma_zz error %.3f %% (of the local value / rho g H)\n", checked,
              100 * worst);
}

namespace {
// Period (from the zero crossings of the momentum) and worst energy error of the bar scene.
void check_bar(const std::vector<std::string>& sets) {
  const scene::Scene sc = load_case("cases/validation/elastic_bar_1d.toml", sets);
  auto solver = quiet_solver<2>(sc);
  const double E = 1e7, rho = 1000, L = 1.0, v0 = 0.01;
  const double A = sc.reals("bodies.0.max")[1] - sc.reals("bodies.0.min")[1];  // m^2 per m
  const double c = std::sqrt(E / rho), T = 4 * L / c;
  // Energy of the first mode at rest strain: 1/2 rho A v0^2 int sin^2 = rho A v0^2 L / 4.
  const double e0 = rho * A * v0 * v0 * L / 4;
  std::vector<double> crossings;
  double prev_t = 0, prev_p = solver->momentum()[0];
  double worst = 0;
  while (solver->time() < sc.real("time.duration")) {
    solver->step();
    const double p = solver->momentum()[0], t = solver->time();
    if ((prev_p > 0) != (p > 0)) crossings.push_back(prev_t + (t - prev_t) * prev_p / (prev_p - p));
    prev_t = t;
    prev_p = p;
    const double e = solver->kinetic_energy() + strain_energy(*solver, E, 0.0);
    worst = std::max(worst, std::abs(e - e0) / e0);
  }
  std::string what;
  for (const auto& s : sets) what += s + " ";
  ASSERT_GE(crossings.size(), 19u) << what;
  // Momentum crosses zero twice per period.
  const double period = 2 * (crossings.back() - crossings.front()) / double(crossings.size() - 1);
  EXPECT_NEAR(period, T, 0.01 * T) << what;  // the 1 %
  EXPECT_LT(worst, 0.01) << what;            // the 1 % over ten periods
  std::printf("bar %s: period %.6f s (analytic %.6f, %+.3f %%), worst energy error %.4f %%\n", what.c_str(), period, T,
              100 * (period - T) / T, 100 * worst);
}
}  // namespace

TEST(Validation, ElasticBarPeriodAndEnergy) { check_bar({}); }

TEST(Validation, ElasticBarTwoPointsPerCellNextToTheFixedWall) {
  // With 2 points per cell the points next to the fixed end reach the ghost layer; the
  // walls' method of images (fold_ghosts) keeps the 1 % there, for USL and MUSL.
  // (Before it: period 0.42 % long, energy error 1.06 %.)
  for (const char* scheme : {"mpm.scheme=\"musl\"", "mpm.scheme=\"usl\""})
    check_bar({"bodies.0.points_per_cell=2", scheme});
}
