// Grid walls: ghost nodes as reflections of the nodes in front of the walls (also at
// edges and corners where two or three walls meet).
#include <gtest/gtest.h>

#include <cstdio>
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
#include "tests/mpm/scene_fixture.hpp"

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
    const auto sc = scene_of_text(kSlidingBlock, "sliding block", sets);
    s = quiet_solver<2>(sc);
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
      // Mid-slide: speed v0 - mu g t. 0.5 % of v0: measured 0.00-0.22 % (FLIP: the elastic
      // block rocks on the base). Before the Coulomb limit counted the normal support that
      // comes through the ghosts, 0.35-0.6 %; with ghosts tied only in contact and not
      // counted, 2-6 %.
      EXPECT_NEAR(b.speed(), v0 - mu * g * b.s->time(), 0.005 * v0) << scheme << " flip " << flip;
      std::printf("sliding block %s flip %s: mid-slide speed %+.2f %% of v0 off v0 - mu g t\n", scheme, flip,
                  100 * (b.speed() - (v0 - mu * g * b.s->time())) / v0);
      double stopped_at = 0;
      while (b.s->time() < 0.9) {
        b.s->step();
        if (stopped_at == 0 && b.s->time() > stop_time + 0.05) stopped_at = b.centre();
      }
      // At rest where Coulomb's law puts it. 0.5 %: measured 0.11-0.13 % (before the whole
      // normal impulse was counted: 1.0-1.3 %, so this fails then).
      EXPECT_NEAR(b.centre() - b.x0, stop_distance, 0.005 * stop_distance) << scheme << " flip " << flip;
      std::printf("sliding block %s flip %s: stop distance %+.2f %% of v0^2/2 mu g\n", scheme, flip,
                  100 * (b.centre() - b.x0 - stop_distance) / stop_distance);
      // Friction only opposes motion: once stopped, the block stays (it rocks elastically
      // on its stuck base by < 1 mm, but neither creeps on nor is pushed back).
      EXPECT_NEAR(b.centre(), stopped_at, 1e-3) << scheme << " flip " << flip;
    }
  }
}

TEST(Walls, FrictionBaseLetsALiftingBlockGo) {
  // Gravity reversed: the block sliding at v0 on the friction base accelerates away from
  // it at g. The wall must neither hold it back (no normal constraint on separating
  // nodes) nor brake it (no friction without normal load): with a uniform velocity field
  // and zero stress P2G/G2P are exact, so the block falls upward as a rigid body.
  // (Before: ghosts mirrored regardless of contact; the block rose 1.7-3.0 mm of the 12.5 mm
  // in 0.05 s and lost 0.08-0.22 % of its horizontal momentum.)
  const double v0 = 2.0, g = 9.81;
  for (const char* scheme : {"musl", "usf", "usl"}) {
    for (const char* flip : {"0.99", "0.0"}) {
      Slide b({std::string("mpm.scheme=\"") + scheme + "\"", std::string("mpm.flip=") + flip, "mpm.gravity=[0.0, 9.81]"});
      const double y0 = [&] {
        double y = 0;
        for (std::size_t p = 0; p < b.s->points().size(); ++p) y += b.s->points().mass[p] * b.s->points().x(p)[1];
        return y / b.mass;
      }();
      double rise = 0;  // the points' own integration x += dt v_new of a free fall (dt follows the CFL limit)
      while (b.s->time() < 0.05) {
        b.s->step();
        rise += b.s->dt() * g * b.s->time();
      }
      const double t = b.s->time();
      double y = 0;
      for (std::size_t p = 0; p < b.s->points().size(); ++p) y += b.s->points().mass[p] * b.s->points().x(p)[1];
      y /= b.mass;
      const std::string what = std::string(scheme) + " flip " + flip;
      // Round-off only: ~80 steps of sums over ~30 nodes per point (1e-12 relative).
      EXPECT_NEAR(b.speed(), v0, 1e-12 * v0) << what;
      EXPECT_NEAR(b.s->momentum()[1] / b.mass, g * t, 1e-12 * g * t) << what;
      // The centre rises 1/2 g t^2 = 12.3 mm (+0.3 mm from the explicit position update):
      // round-off of positions ~0.1 m only.
      EXPECT_NEAR(y - y0, rise, 1e-12) << what;
      EXPECT_NEAR(rise, 0.5 * g * t * t, 0.05 * 0.5 * g * t * t) << what;  // the update is O(dt) off 1/2 g t^2
    }
  }
}

namespace {
// 3D: a 0.2 m cube-ish block (0.2 x 0.2 x 0.1 m) launched at v0 = 2 m/s along (0.6, 0.8)
// on a friction base z_min (mu = 0.3); the other faces free, the grid wide enough.
const char* kSlidingBlock3D = R"(
[time]
duration = 0.9
[grid]
dimension = 3
origin = [0.0, 0.0, 0.0]
spacing = [0.05]
cells = [16, 20, 4]
[mpm]
shape_function = "bspline2"
scheme = "musl"
[boundary]
x_min = { type = "free" }
x_max = { type = "free" }
y_min = { type = "free" }
y_max = { type = "free" }
z_min = { type = "friction", friction = 0.3 }
z_max = { type = "free" }
[[materials]]
name = "block"
type = "linear_elastic"
youngs_modulus = 1.0e6
poisson_ratio = 0.3
[[bodies]]
min = [0.1, 0.1, 0.0]
max = [0.3, 0.3, 0.1]
material = "block"
density = 1000.0
velocity = [1.2, 1.6, 0.0]
)";

struct Slide3D {
  double mass = 0;
  std::unique_ptr<Solver<3>> s;
  explicit Slide3D(const std::vector<std::string>& sets) {
    const auto sc = scene_of_text(kSlidingBlock3D, "sliding block 3D", sets);
    s = quiet_solver<3>(sc);
    for (double m : s->points().mass) mass += m;
  }
  Eigen::Vector3d centre() const {
    Eigen::Vector3d x = Eigen::Vector3d::Zero();
    for (std::size_t p = 0; p < s->points().size(); ++p) x += s->points().mass[p] * s->points().x(p);
    return x / mass;
  }
};
}  // namespace

TEST(Walls, FrictionBase3DStopsAnObliqueSlideAndLetsALiftingBlockGo) {
  const double v0 = 2.0, mu = 0.3, g = 9.81;
  const Eigen::Vector3d dir(0.6, 0.8, 0.0);
  {
    Slide3D b({});
    const Eigen::Vector3d x0 = b.centre();
    Eigen::Vector3d stopped_at = Eigen::Vector3d::Zero();
    while (b.s->time() < 0.9) {
      b.s->step();
      if (stopped_at.isZero() && b.s->time() > v0 / (mu * g) + 0.05) stopped_at = b.centre();
    }
    const Eigen::Vector3d moved = b.centre() - x0;
    const double stop_distance = v0 * v0 / (2 * mu * g);
    std::printf("sliding block 3D: stop distance %+.2f %% of v0^2/2 mu g, %.2e m off the launch line\n",
                100 * (moved.dot(dir) - stop_distance) / stop_distance, (moved - moved.dot(dir) * dir).head<2>().norm());
    // As in 2D (0.5 %, measured 0.1 %): the Coulomb cap acts on the tangential speed, whatever its direction ...
    EXPECT_NEAR(moved.dot(dir), stop_distance, 0.005 * stop_distance);
    // ... and keeps that direction: the block stops on its launch line. 1 mm: measured 0.06 mm
    // (the square footprint is not symmetric about the oblique line on the grid); a cap per
    // component would stop the x motion first and end 65 mm off the line.
    EXPECT_LT((moved - moved.dot(dir) * dir).head<2>().norm(), 1e-3);
    // No creep once stopped (as in 2D: < 1 mm of elastic rocking).
    EXPECT_LT((b.centre() - stopped_at).norm(), 1e-3);
  }
  {
    Slide3D b({"mpm.gravity=[0.0, 0.0, 9.81]", "time.duration=0.05"});
    const Eigen::Vector3d p0 = b.s->momentum();
    double rise = 0;  // free fall upward, integrated as the points do (x += dt v_new)
    const double z0 = b.centre()[2];
    while (b.s->time() < 0.05) {
      b.s->step();
      rise += b.s->dt() * g * b.s->time();
    }
    // Rigid-body free fall to round-off (~80 steps of 27-node sums).
    EXPECT_LT((b.s->momentum() - p0).head<2>().norm(), 1e-12 * p0.norm());
    EXPECT_NEAR(b.s->momentum()[2], b.mass * g * b.s->time(), 1e-12 * b.mass * g * b.s->time());
    EXPECT_NEAR(b.centre()[2] - z0, rise, 1e-12);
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
