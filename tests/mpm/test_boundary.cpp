// Grid walls: ghost nodes as reflections of the nodes in front of the walls (also at
// edges and corners where two or three walls meet).
#include <gtest/gtest.h>

#include <random>

#include "mpm/boundary.hpp"
#include "mpm/solver.hpp"

using namespace talus::mpm;

namespace {
// A grid with every node active (unit mass) and random node velocities.
template <int D>
Grid<D> random_grid(std::vector<double>& v) {
  typename Grid<D>::Index cells;
  cells.fill(4);
  Grid<D> grid(Grid<D>::Vec::Zero(), Grid<D>::Vec::Constant(0.5), cells);
  std::fill(grid.mass().begin(), grid.mass().end(), 1.0);
  grid.rebuild_active();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  v.resize(D * grid.num_nodes());
  for (double& x : v) x = u(rng);
  return grid;
}

// The image of an interior node under reflection across every wall the ghost lies
// behind: reflected normal component(s) for slip, every component reflected once per
// wall for fixed walls (composition of the single-wall rules, which commute).
template <int D>
void check_ghost_images(Wall::Kind kind) {
  std::vector<double> v;
  Grid<D> grid = random_grid<D>(v);
  Walls<D> walls;
  for (auto& w : walls) w.kind = kind;
  apply_walls<D>(walls, grid, v);
  int corner_ghosts = 0;
  for (std::size_t n = 0; n < grid.num_nodes(); ++n) {
    auto ijk = grid.logical(n);
    auto image = ijk;
    std::array<double, D> sign;
    sign.fill(1.0);
    int behind = 0;
    for (int d = 0; d < D; ++d) {
      const int c = grid.cells()[d];
      if (ijk[d] < 0 || ijk[d] > c) {
        image[d] = ijk[d] < 0 ? -ijk[d] : 2 * c - ijk[d];
        ++behind;
        for (int e = 0; e < D; ++e)
          if (e == d || kind == Wall::Kind::fixed) sign[std::size_t(e)] *= -1;
      }
    }
    if (behind == 0) continue;
    corner_ghosts += behind > 1;
    const std::size_t m = grid.node(image);
    for (int e = 0; e < D; ++e)
      EXPECT_EQ(v[D * n + std::size_t(e)], sign[std::size_t(e)] * v[D * m + std::size_t(e)])
          << "ghost " << n << " component " << e << " (behind " << behind << " walls)";
  }
  EXPECT_GT(corner_ghosts, 0);
}
}  // namespace

TEST(Walls, EdgeAndCornerGhostsAreComposedReflections2D) {
  check_ghost_images<2>(Wall::Kind::slip);
  check_ghost_images<2>(Wall::Kind::fixed);
}

TEST(Walls, EdgeAndCornerGhostsAreComposedReflections3D) {
  check_ghost_images<3>(Wall::Kind::slip);
  check_ghost_images<3>(Wall::Kind::fixed);
}

// ---- Coulomb-frictional base: a block sliding to rest ----
#include <cmath>

#include "mpm/build_solver.hpp"
#include "mpm/scene_keys.hpp"

namespace {
// A stiff 0.2 m x 0.1 m elastic block launched along a friction base (mu = 0.3) at v0.
const char* kSlidingBlock = R"(
[time]
duration = 0.9
[grid]
origin = [0.0, 0.0]
spacing = [0.05]
cells = [40, 6]
[mpm]
shape_function = "bspline2"
scheme = "musl"
[boundary]
y_min = { type = "friction", friction = 0.3 }
x_max = { type = "free" }
[[materials]]
name = "block"
type = "linear_elastic"
youngs_modulus = 1.0e6
poisson_ratio = 0.3
[[bodies]]
min = [0.2, 0.0]
max = [0.4, 0.1]
material = "block"
density = 1000.0
velocity = [2.0, 0.0]
)";

struct Slide {
  double mass = 0, x0 = 0;
  std::unique_ptr<Solver<2>> s;
  explicit Slide(const std::vector<std::string>& sets) {
    const auto sc = talus::scene::Scene::parse(scene_schema(), kSlidingBlock, "sliding block", sets);
    s = build_solver_of<2>(sc);
    s->hooks.log = [](const std::string&) {};
    for (double m : s->points().mass) mass += m;
    x0 = centre();
  }
  double centre() const {
    double x = 0;
    for (std::size_t p = 0; p < s->points().size(); ++p) x += s->points().mass[p] * s->points().x(p)[0];
    return x / mass;
  }
  double speed() const { return s->momentum()[0] / mass; }
};
}  // namespace

TEST(Walls, FrictionBaseStopsASlidingBlockAtCoulombDistance) {
  const double v0 = 2.0, mu = 0.3, g = 9.81;
  const double stop_time = v0 / (mu * g), stop_distance = v0 * v0 / (2 * mu * g);  // 0.68 s, 0.68 m
  for (const char* scheme : {"musl", "usf", "usl"}) {
    for (const char* flip : {"0.99", "0.0"}) {
      Slide b({std::string("mpm.scheme=\"") + scheme + "\"", std::string("mpm.flip=") + flip});
      while (b.s->time() < 0.5 * stop_time) b.s->step();
      // Mid-slide: speed v0 - mu g t. 3 %: measured 0.2-1.8 % (the elastic block rocks on
      // the base, and the B-spline spreads the base traction over the first cells).
      EXPECT_NEAR(b.speed(), v0 - mu * g * b.s->time(), 0.03 * v0) << scheme << " flip " << flip;
      double stopped_at = 0;
      while (b.s->time() < 0.9) {
        b.s->step();
        if (stopped_at == 0 && b.s->time() > stop_time + 0.05) stopped_at = b.centre();
      }
      // At rest where Coulomb's law puts it (same 3 %: measured 1.0-1.3 %).
      EXPECT_NEAR(b.centre() - b.x0, stop_distance, 0.03 * stop_distance) << scheme << " flip " << flip;
      // Friction only opposes motion: once stopped, the block stays (it rocks elastically
      // on its stuck base by < 1 mm, but neither creeps on nor is pushed back).
      EXPECT_NEAR(b.centre(), stopped_at, 1e-3) << scheme << " flip " << flip;
    }
  }
}

// ---- Method of images at slip/fixed walls ----
#include "mpm/materials/linear_elastic.hpp"

TEST(Walls, ImagesFoldedIntoMirrorsKeepMassAndTangentialMomentumOnTheDomainNodes) {
  // Points everywhere up to the faces (B-splines reach the ghosts); slip walls on x,
  // fixed on y. After P2G the nodes of the closed domain hold the whole mass (ghost
  // shares folded in) and the momentum a slip wall leaves alone: the y-momentum (x walls
  // fold it with + sign; y walls are fixed and fold it with - sign, so only points clear
  // of the y walls' ghosts are given y-momentum here).
  Grid<2> grid(Eigen::Vector2d::Zero(), Eigen::Vector2d::Constant(0.25), {8, 8});
  MaterialTable mats;
  mats.push_back(std::make_unique<LinearElastic>(1e6, 0.3));
  MaterialPoints<2> pts;
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> ux(0.0, 2.0), uy(0.4, 1.6), m(0.5, 2.0), vel(-1, 1);
  double mass = 0, py = 0;
  for (int p = 0; p < 300; ++p) {
    MaterialPoints<2>::Init in;
    in.id = std::uint64_t(p);
    in.position << ux(rng), uy(rng);
    in.velocity << vel(rng), vel(rng);
    in.mass = m(rng);
    in.volume = 0.01;
    mass += in.mass;
    py += in.mass * in.velocity[1];
    pts.append(in, mats);
  }
  Walls<2> walls;
  walls[0].kind = walls[1].kind = Wall::Kind::slip;
  walls[2].kind = walls[3].kind = Wall::Kind::fixed;
  Solver<2> s(std::move(grid), std::move(pts), std::move(mats), make_shape_function("bspline2"), make_scheme<2>("usl"),
              walls, SolverSettings{});
  s.particles_to_grid(false);
  double mg = 0, pg = 0;
  int images = 0;
  for (std::size_t n = 0; n < s.grid().num_nodes(); ++n) {
    if (image_node<2>(walls, s.grid(), n)) {
      images += s.grid().mass()[n] > 0;
      continue;
    }
    mg += s.grid().mass()[n];
    pg += s.grid().momentum()[2 * n + 1];
  }
  EXPECT_GT(images, 0);                    // points did reach the ghosts
  EXPECT_NEAR(mg, mass, 1e-13 * mass);     // partition of unity with the images: round-off
  EXPECT_NEAR(pg, py, 1e-13 * mass);       // tangential momentum at slip walls: round-off
}
