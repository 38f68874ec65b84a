// Partition, migration and grid reduction, run under 1, 2 and 3 ranks. Each
// parallel result is checked against a brute-force serial reference computed in
// the test (every rank can build the whole problem).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <numeric>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <mpi.h>

#include "mpm/build_solver.hpp"
#include "mpm/parallel/cost_partition.hpp"
#include "mpm/parallel/grid_reduction.hpp"
#include "mpm/parallel/point_distribution.hpp"
#include "mpm/parallel/space_filling_curve.hpp"
#include "mpm/parallel/step_sync.hpp"
#include "mpm/scene_keys.hpp"
#include "tests/mpm_parallel/mpi_world.hpp"

namespace {

using namespace talus;


std::uint64_t parallel_key_2d(int x, int y) {
  const int c[2] = {x, y};
  return mpm::parallel::morton_key(c);
}

// A small elastic block: 8 x 8 cells of a 12 x 12 grid, 2 x 2 points per cell = 256 points.
std::unique_ptr<mpm::Solver<2>> small_solver() {
  const char* text = R"(
[grid]
dimension = 2
origin = [0.0, 0.0]
spacing = [0.1]
cells = [12, 12]
[[materials]]
name = "rock"
type = "linear_elastic"
youngs_modulus = 1.0e7
poisson_ratio = 0.25
[[bodies]]
min = [0.2, 0.2]
max = [1.0, 1.0]
material = "rock"
density = 2000.0
points_per_cell = 2
)";
  return mpm::build_solver_of<2>(scene::Scene::parse(mpm::scene_schema(), text, "test block"));
}

TEST(MortonKey, InterleavesBitsAndOrdersQuadrants) {
  // Exact: bit interleaving of small integers, worked by hand.
  EXPECT_EQ(parallel_key_2d(0, 0), 0u);
  EXPECT_EQ(parallel_key_2d(1, 0), 1u);
  EXPECT_EQ(parallel_key_2d(0, 1), 2u);
  EXPECT_EQ(parallel_key_2d(3, 3), 15u);
  EXPECT_EQ(parallel_key_2d(2, 0), 4u);
  const int c3[3] = {1, 1, 1};
  EXPECT_EQ(mpm::parallel::morton_key(c3), 7u);
}

TEST(AssignOwners, ContiguousBalancedAndNonEmpty) {
  // 1000 points with random costs in [1, 10]: each part's cost is within one
  // point's cost (<= 10) of the ideal share, parts are contiguous in key order.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(1.0, 10.0);
  const std::size_t n = 1000;
  std::vector<std::uint64_t> keys(n), ids(n);
  std::vector<double> costs(n);
  for (std::size_t i = 0; i < n; ++i) {
    keys[i] = rng() % 5000;
    ids[i] = n - i;
    costs[i] = u(rng);
  }
  for (int ranks : {1, 2, 3, 7}) {
    const auto owner = mpm::parallel::assign_owners(keys, ids, costs, ranks);
    std::vector<double> part(static_cast<std::size_t>(ranks), 0.0);
    for (std::size_t i = 0; i < n; ++i) part[static_cast<std::size_t>(owner[i])] += costs[i];
    const double total = std::accumulate(costs.begin(), costs.end(), 0.0);
    for (double c : part) EXPECT_NEAR(c, total / ranks, 10.0) << ranks << " ranks";
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](auto a, auto b) { return keys[a] != keys[b] ? keys[a] < keys[b] : ids[a] < ids[b]; });
    for (std::size_t j = 1; j < n; ++j) EXPECT_LE(owner[order[j - 1]], owner[order[j]]);
  }
}

TEST(AssignOwners, OneHeavyPointStillLeavesNoRankEmpty) {
  // A point costing 1000x the others would take a whole share; every rank must still own a point.
  std::vector<std::uint64_t> keys{0, 1, 2, 3, 4, 5}, ids{0, 1, 2, 3, 4, 5};
  std::vector<double> costs{1000, 1, 1, 1, 1, 1};
  const auto owner = mpm::parallel::assign_owners(keys, ids, costs, 4);
  std::vector<int> count(4, 0);
  for (int o : owner) ++count[static_cast<std::size_t>(o)];
  for (int c : count) EXPECT_GE(c, 1);
  EXPECT_EQ(owner[0], 0);
}

TEST(PointDistribution, RebalanceMovesEveryPointWholeToItsOwner) {
  auto solver = small_solver();
  auto& pts = solver->points();
  // Reference: every field of every point, keyed by id, before distribution.
  std::map<std::uint64_t, std::vector<double>> reference;
  for (std::size_t p = 0; p < pts.size(); ++p) {
    pts.sigma(p)(0, 1) = pts.sigma(p)(1, 0) = 1e3 * static_cast<double>(pts.id[p]);  // distinct per point
    pts.v(p)[0] = 0.01 * static_cast<double>(pts.id[p]);
    reference[pts.id[p]] = {pts.mass[p], pts.volume[p], pts.x(p)[0], pts.x(p)[1], pts.v(p)[0], pts.sigma(p)(0, 1)};
  }
  const std::size_t total = pts.size();
  mpm::parallel::PointDistribution<2> dist(MPI_COMM_WORLD, solver->grid());
  dist.keep_initial_share(pts);
  // Shift the points so that the partition changes, then re-balance.
  for (std::size_t p = 0; p < pts.size(); ++p) pts.x(p)[0] = 1.15 - pts.x(p)[0] * 0.9;
  for (auto& [id, f] : reference) f[2] = 1.15 - f[2] * 0.9;
  dist.rebalance(pts, solver->materials());

  std::uint64_t local = pts.size(), all = 0;
  MPI_Allreduce(&local, &all, 1, MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
  EXPECT_EQ(all, total);
  EXPECT_GE(local, 1u);
  for (std::size_t p = 0; p < pts.size(); ++p) {
    const auto& f = reference.at(pts.id[p]);
    // Exact: migration copies bytes.
    EXPECT_EQ(pts.mass[p], f[0]);
    EXPECT_EQ(pts.volume[p], f[1]);
    EXPECT_EQ(pts.x(p)[0], f[2]);
    EXPECT_EQ(pts.x(p)[1], f[3]);
    EXPECT_EQ(pts.v(p)[0], f[4]);
    EXPECT_EQ(pts.sigma(p)(0, 1), f[5]);
  }
  // The owners after re-balancing are those of the serial partition of all points.
  std::vector<std::uint64_t> keys;
  dist.cell_keys(pts, keys);
  const auto owner = mpm::parallel::partition_by_cost(MPI_COMM_WORLD, keys, pts.id, pts.cost);
  for (int o : owner) EXPECT_EQ(o, world_rank());
}

TEST(ActiveNodeReducer, EqualsFullSumAndIsIdenticalOnEveryRank) {
  // Layout of Grid<2>::transfer_block with 50 nodes: mass 1, momentum 2, force 2.
  const std::size_t nodes = 50;
  mpm::parallel::ActiveNodeReducer reducer(MPI_COMM_WORLD, nodes, {{0, 1}, {nodes, 2}, {3 * nodes, 2}});
  std::vector<double> values(5 * nodes, 0.0);
  std::mt19937_64 rng(100 + static_cast<unsigned>(world_rank()));
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // Each rank touches a different window of nodes (some overlap, some untouched by all).
  const std::size_t lo = 5 * static_cast<std::size_t>(world_rank()), hi = lo + 20;
  for (std::size_t n = lo; n < hi && n < nodes; ++n) {
    values[n] = std::abs(u(rng));
    for (int c = 0; c < 2; ++c) values[nodes + 2 * n + c] = u(rng), values[3 * nodes + 2 * n + c] = u(rng);
  }
  std::vector<double> full(values.size());
  MPI_Allreduce(values.data(), full.data(), static_cast<int>(values.size()), MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  reducer.sum(values);
  for (std::size_t i = 0; i < values.size(); ++i)
    EXPECT_DOUBLE_EQ(values[i], full[i]) << i;  // same sum; reordering across ranks may change the last bit
  // Bitwise identical on all ranks: min and max over ranks coincide.
  std::vector<double> lo_v(values.size()), hi_v(values.size());
  MPI_Allreduce(values.data(), lo_v.data(), static_cast<int>(values.size()), MPI_DOUBLE, MPI_MIN, MPI_COMM_WORLD);
  MPI_Allreduce(values.data(), hi_v.data(), static_cast<int>(values.size()), MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  EXPECT_EQ(lo_v, hi_v);
  // Partial run: the momentum block alone (MUSL re-map).
  std::vector<double> mom(values.begin() + nodes, values.begin() + 3 * nodes);
  std::vector<double> mom_full(mom.size());
  MPI_Allreduce(mom.data(), mom_full.data(), static_cast<int>(mom.size()), MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  reducer.sum(mom, nodes);
  for (std::size_t i = 0; i < mom.size(); ++i) EXPECT_DOUBLE_EQ(mom[i], mom_full[i]);
}

TEST(StepSync, OneFailingRankStopsAllAtTheNextCollectivePoint) {
  // The last rank fails between two collective points; the others must see RemoteTrouble there.
  mpm::parallel::StepSync sync(MPI_COMM_WORLD);
  const bool i_fail = world_rank() == world_size() - 1;
  bool remote = false;
  try {
    EXPECT_EQ(sync.min(1.0 + world_rank()), 1.0);
    if (i_fail) throw std::runtime_error("boom");
    sync.check();
  } catch (const mpm::parallel::RemoteTrouble&) {
    remote = true;
  } catch (const std::runtime_error&) {
    sync.report_trouble();
  }
  EXPECT_EQ(remote, !i_fail);
  // Afterwards the ranks are in step again: a plain collective works.
  int one = 1, sum = 0;
  MPI_Allreduce(&one, &sum, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
  EXPECT_EQ(sum, world_size());
}

}  // namespace
