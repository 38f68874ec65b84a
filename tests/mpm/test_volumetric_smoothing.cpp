// Volumetric smoothing (mpm.volumetric_smoothing = "nodal"): the nodal average keeps an
// affine field's rate, conserves the mass-weighted total rate, and lets a standing
// Drucker-Prager column carry its overburden point by point (no checkerboard).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <vector>

#include "mpm/build_solver.hpp"
#include "mpm/materials/linear_elastic.hpp"
#include "tests/mpm/scene_fixture.hpp"

using namespace talus;
using namespace talus::mpm;

namespace {

// 300 points scattered in a 2 x 2 m box of 0.25 m cells (bspline2), free walls.
std::unique_ptr<Solver<2>> scattered(VolumetricSmoothing smoothing) {
  Grid<2> grid(Eigen::Vector2d::Constant(-1.0), Eigen::Vector2d::Constant(0.25), {8, 8});
  MaterialTable mats;
  mats.push_back(std::make_unique<LinearElastic>(1e6, 0.3));
  MaterialPoints<2> pts;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.6, 0.6), m(0.5, 2.0);
  for (int p = 0; p < 300; ++p) {
    MaterialPoints<2>::Init in;
    in.id = std::uint64_t(p);
    in.position << u(rng), u(rng);
    in.mass = m(rng);
    in.volume = 0.005;
    pts.append(in, mats);
  }
  SolverSettings st;
  st.volumetric_smoothing = smoothing;
  Walls<2> walls;
  for (auto& w : walls) w.kind = Wall::Kind::free;
  auto s = std::make_unique<Solver<2>>(std::move(grid), std::move(pts), std::move(mats), make_shape_function("bspline2"),
                                       make_scheme<2>("usf"), walls, st);
  s->hooks.log = [](const std::string&) {};
  return s;
}

// Maps the points (for their stencils), sets the node velocities to `field(x_I)` and
// updates the stress from them.
template <class Field>
void update_from(Solver<2>& s, Field field) {
  s.particles_to_grid(false);
  auto v = s.grid().velocity();
  for (std::size_t n = 0; n < s.grid().num_nodes(); ++n) {
    const Eigen::Vector2d x = s.grid().node_position(n);
    const Eigen::Vector2d vn = field(x);
    v[2 * n] = vn[0];
    v[2 * n + 1] = vn[1];
  }
  s.update_stress(1e-4, false);
}

}  // namespace

TEST(VolumetricSmoothing, AffineVelocityFieldKeepsItsRate) {
  // bspline2 reproduces linear fields: every point sees grad v = A, so the nodal average
  // of tr A is tr A, and smoothing changes nothing (round-off of ~9 weights).
  Eigen::Matrix2d A;
  A << -0.3, 0.1, 0.05, 0.2;
  auto s = scattered(VolumetricSmoothing::nodal);
  update_from(*s, [&](const Eigen::Vector2d& x) { return Eigen::Vector2d(A * x); });
  for (std::size_t p = 0; p < s->points().size(); ++p)
    EXPECT_LT((s->points().grad_v(p).topLeftCorner<2, 2>() - A).norm(), 1e-12) << p;
}

TEST(VolumetricSmoothing, ConservesTheMassWeightedRateAndDampsItsScatter) {
  // Random node velocities: sum_p m_p tr(G_p) is the same with and without smoothing
  // (partition of unity; round-off of 300 sums of ~1), the point-to-point scatter drops.
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0, 1e-3);
  std::vector<Eigen::Vector2d> node_v;
  auto field = [&](const Eigen::Vector2d&) {
    node_v.emplace_back(g(rng), g(rng));
    return node_v.back();
  };
  auto plain = scattered(VolumetricSmoothing::none), smooth = scattered(VolumetricSmoothing::nodal);
  update_from(*plain, field);
  std::size_t k = 0;
  update_from(*smooth, [&](const Eigen::Vector2d&) { return node_v[k++]; });  // the same node field
  auto moments = [](const Solver<2>& s, double& total, double& spread) {
    double sum = 0, sum2 = 0, mass = 0;
    for (std::size_t p = 0; p < s.points().size(); ++p) {
      const double r = s.points().grad_v(p).trace(), m = s.points().mass[p];
      sum += m * r;
      sum2 += m * r * r;
      mass += m;
    }
    total = sum;
    spread = std::sqrt(sum2 / mass - (sum / mass) * (sum / mass));
  };
  double t0, s0, t1, s1;
  moments(*plain, t0, s0);
  moments(*smooth, t1, s1);
  EXPECT_NEAR(t1, t0, 1e-12 * s0 * 300);
  EXPECT_LT(s1, 0.5 * s0);
  std::printf("random node field: mass-weighted scatter of tr(grad v) %.3g (none) -> %.3g (nodal)\n", s0, s1);
}

namespace {
struct ColumnStress {
  double median_error;        // median over interior points of |sigma_yy / (-rho g (H - y)) - 1|
  double band_mean, band_sd;  // sigma_yy (Pa, compression positive) at 5-10 cm depth
  double residual_sd;         // Pa, of sigma_yy - rho g (H - y) in that band (the scatter about the answer)
  double local_rms;           // Pa, rms of sigma_yy minus the mean of its 8 neighbours in that band (the checkerboard)
  double max_speed;           // m/s, at the end
  int interior, band;
};

// cases/collapse/column_dp_2d.toml with overrides `sets`, after `duration` s. Standing
// (the geostatic stage: a frictionless gate at the column's side x = 0.2 m, so it is
// laterally confined, and local damping), the exact static answer is
// sigma_yy = -rho0 g (H0 - Y0) with Y0 a point's initial height (the overburden per
// unit width is conserved under the confined compression).
ColumnStress column_stress(const std::string& smoothing, double duration, std::vector<std::string> sets) {
  sets.push_back("time.duration=" + std::to_string(duration));
  sets.push_back("mpm.volumetric_smoothing=\"" + smoothing + "\"");
  const scene::Scene sc = load_case("cases/collapse/column_dp_2d.toml", sets);
  auto s = quiet_solver<2>(sc);
  const auto& P = s->points();
  std::map<std::uint64_t, double> y0;
  for (std::size_t p = 0; p < P.size(); ++p) y0[P.id[p]] = P.x(p)[1];
  run_serial(*s, duration);
  const double rho = 1800, g = 9.81, H = 0.4, h = 0.01;
  ColumnStress out{};
  std::vector<double> errors, band, residual;
  std::vector<Eigen::Vector2d> band_x;
  for (std::size_t p = 0; p < P.size(); ++p) {
    const double x = P.x(p)[0], depth = H - y0[P.id[p]];
    out.max_speed = std::max(out.max_speed, P.v(p).norm());
    const double syy = -P.sigma(p)(1, 1), expected = rho * g * depth;
    // Interior: two cells from the side walls, the base and the free top.
    if (x > 2 * h && x < 0.2 - 2 * h && depth > 2 * h && y0[P.id[p]] > 2 * h)
      errors.push_back(std::abs(syy / expected - 1));
    if (depth >= 0.05 && depth <= 0.10) {
      band.push_back(syy);
      band_x.push_back(P.x(p));
      residual.push_back(syy - expected);
    }
  }
  std::sort(errors.begin(), errors.end());
  out.interior = int(errors.size());
  out.median_error = errors[errors.size() / 2];
  double sum = 0, sum2 = 0;
  for (double b : band) sum += b, sum2 += b * b;
  out.band = int(band.size());
  out.band_mean = sum / out.band;
  out.band_sd = std::sqrt(std::max(0.0, sum2 / out.band - out.band_mean * out.band_mean));
  double r1 = 0, r2 = 0;
  for (double r : residual) r1 += r, r2 += r * r;
  out.residual_sd = std::sqrt(std::max(0.0, r2 / out.band - (r1 / out.band) * (r1 / out.band)));
  double local2 = 0;
  int local_n = 0;
  for (std::size_t i = 0; i < band.size(); ++i) {
    double sum_n = 0;
    int n = 0;
    for (std::size_t j = 0; j < band.size(); ++j)
      // The 8 neighbours on the 5 mm point lattice.
      if (j != i && (band_x[i] - band_x[j]).lpNorm<Eigen::Infinity>() < 0.0075) sum_n += band[j], ++n;
    if (n < 8) continue;
    local2 += std::pow(band[i] - sum_n / n, 2);
    ++local_n;
  }
  out.local_rms = std::sqrt(local2 / std::max(local_n, 1));
  std::string what;
  for (const auto& x : sets) what += x + " ";
  std::printf("column %s: median |sigma_yy/(-rho g (H-y)) - 1| = %.2f %% over %d interior points; "
              "sigma_yy at 5-10 cm depth %.0f +- %.0f Pa over %d points (exact %.0f..%.0f), scatter about the exact "
              "%.0f Pa, point-to-neighbours rms %.0f Pa; max |v| %.2g m/s\n",
              what.c_str(), 100 * out.median_error, out.interior, out.band_mean, out.band_sd, out.band, rho * g * 0.05,
              rho * g * 0.10, out.residual_sd, out.local_rms, out.max_speed);
  return out;
}
}  // namespace

TEST(VolumetricSmoothing, StandingColumnCarriesItsOverburdenPointByPoint) {
  // The geostatic stage before release: behind the gate and damped to rest (max |v| ~
  // 2 mm/s after 0.3 s). Without smoothing it stands too (printed).
  const std::vector<std::string> confined = {"geostatic.duration=0.3", "geostatic.gate_x=0.2", "geostatic.damping=0.2"};
  const ColumnStress smooth = column_stress("nodal", 0.3, confined);
  EXPECT_LE(smooth.median_error, 0.10);  // the 10 %
  EXPECT_LT(smooth.max_speed, 0.01);     // at rest: 1 cm/s moves a point 1 % of a cell per step-second
  column_stress("none", 0.3, confined);
}

TEST(VolumetricSmoothing, ReleasedColumnLosesItsCheckerboard) {
  // The scene as it is, 0.05 s after release: without smoothing sigma_yy differs from its
  // 8 neighbours by 175 Pa rms at 5-10 cm depth (a checkerboard), with it by 22 Pa; the
  // large-scale field (band mean) stays within 5 % (the collapse is the same).
  const ColumnStress plain = column_stress("none", 0.05, {});
  const ColumnStress smooth = column_stress("nodal", 0.05, {});
  EXPECT_LT(smooth.local_rms, 0.25 * plain.local_rms);
  EXPECT_NEAR(smooth.band_mean, plain.band_mean, 0.05 * plain.band_mean);
}
