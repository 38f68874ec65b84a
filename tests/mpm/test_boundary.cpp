// Grid walls: ghost nodes as reflections of the nodes in front of the walls (also at
// edges and corners where two or three walls meet).
#include <gtest/gtest.h>

#include <random>

#include "mpm/boundary.hpp"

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
