// Grid transfers: P2G and G2P conserve mass and momentum to round-off, for every shape
// function; walls; a point leaving the grid is an error naming it.
#include <gtest/gtest.h>

#include <random>

#include "mpm/materials/linear_elastic.hpp"
#include "mpm/solver.hpp"

using namespace talus::mpm;

namespace {
template <int D>
std::unique_ptr<Solver<D>> random_solver(const std::string& shape, double flip, unsigned seed, Wall::Kind wall) {
  using Vec = Eigen::Matrix<double, D, 1>;
  typename Grid<D>::Index cells;
  cells.fill(8);
  Grid<D> grid(Vec::Constant(-1.0), Vec::Constant(0.25), cells);
  MaterialTable mats;
  mats.push_back(std::make_unique<LinearElastic>(1e6, 0.3));
  MaterialPoints<D> pts;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.7, 0.7), m(0.5, 2.0), vel(-1, 1);
  for (int p = 0; p < 200; ++p) {
    typename MaterialPoints<D>::Init in;
    in.id = std::uint64_t(p);
    for (int d = 0; d < D; ++d) { in.position[d] = u(rng); in.velocity[d] = vel(rng); }
    in.mass = m(rng);
    in.volume = 0.01;
    pts.append(in, mats);
  }
  SolverSettings st;
  st.flip = flip;
  Walls<D> walls;
  for (auto& w : walls) w.kind = wall;
  return std::make_unique<Solver<D>>(std::move(grid), std::move(pts), std::move(mats), make_shape_function(shape),
                                     make_scheme<D>("usl"), walls, st);
}

template <int D>
void check_conservation(const std::string& shape, double flip) {
  auto s = random_solver<D>(shape, flip, 3, Wall::Kind::free);
  const double m0 = [&] { double m = 0; for (double x : s->points().mass) m += x; return m; }();
  const auto p0 = s->momentum();
  s->particles_to_grid(false);
  double mg = 0;
  Eigen::Matrix<double, D, 1> pg = Eigen::Matrix<double, D, 1>::Zero();
  for (std::uint32_t n : s->grid().active()) {
    mg += s->grid().mass()[n];
    for (int d = 0; d < D; ++d) pg[d] += s->grid().momentum()[D * n + d];
  }
  // Partition of unity: the same numbers summed in another order (round-off, ~200 terms).
  EXPECT_NEAR(mg, m0, 1e-13 * m0) << shape;
  EXPECT_LT((pg - p0).norm(), 1e-13 * m0) << shape;
  // G2P without forces (stress zero, no gravity): point momentum returns to the same total.
  s->grid_update(1e-3);
  s->grid_to_particles(1e-3);
  EXPECT_LT((s->momentum() - p0).norm(), 1e-13 * m0) << shape << " flip " << flip;
}
}  // namespace

TEST(Transfer, MassAndMomentumConserved2D) {
  for (const char* shape : {"linear", "ugimp", "bspline2"})
    for (double flip : {0.0, 0.5, 1.0}) check_conservation<2>(shape, flip);
}

TEST(Transfer, MassAndMomentumConserved3D) {
  for (const char* shape : {"linear", "ugimp", "bspline2"})
    for (double flip : {0.0, 1.0}) check_conservation<3>(shape, flip);
}

TEST(Transfer, InternalForcesSumToZero) {
  // Gradients sum to zero per point, so internal forces cancel: Newton's third law on the grid.
  auto s = random_solver<2>("bspline2", 1.0, 5, Wall::Kind::free);
  for (std::size_t p = 0; p < s->points().size(); ++p) {
    s->points().sigma(p) << 1e3 * double(p % 7), 2e2, 0, 2e2, -5e2, 0, 0, 0, 1e2;
  }
  s->particles_to_grid(true);
  Eigen::Vector2d f = Eigen::Vector2d::Zero();
  for (std::uint32_t n : s->grid().active()) f += Eigen::Vector2d(s->grid().force()[2 * n], s->grid().force()[2 * n + 1]);
  EXPECT_LT(f.norm(), 1e-10 * 1e3);  // round-off of ~1800 terms of size ~1e2 N
}

TEST(Transfer, FixedWallNodesStayAtRest) {
  auto s = random_solver<2>("bspline2", 1.0, 9, Wall::Kind::fixed);
  s->particles_to_grid(true);
  s->grid_update(1e-3);
  for (std::uint32_t n : s->grid().active()) {
    const auto ijk = s->grid().logical(n);
    if (ijk[0] == 0 || ijk[1] == 0 || ijk[0] == 8 || ijk[1] == 8) {
      EXPECT_EQ(s->grid().velocity_new()[2 * n], 0.0);
      EXPECT_EQ(s->grid().velocity_new()[2 * n + 1], 0.0);
    }
  }
}

TEST(Transfer, PointLeavingTheGridNamesIt) {
  auto s = random_solver<2>("linear", 1.0, 1, Wall::Kind::free);
  s->points().v(17) << 1e4, 0;  // the CFL step follows |v|: it crosses half a cell per step
  s->hooks.log = [](const std::string&) {};
  try {
    for (int i = 0; i < 100; ++i) s->step();
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("material point 17"), std::string::npos) << e.what();
  }
}
