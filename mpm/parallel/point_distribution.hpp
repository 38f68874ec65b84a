// Distribution of material points across MPI ranks: the initial share, and
// periodic cost-based re-balancing with point migration (MaterialPoints::pack /
// unpack carry every field and the material state, so a point arrives whole).
#pragma once

#include <cstdint>
#include <vector>

#include <mpi.h>

#include "mpm/grid.hpp"
#include "mpm/material.hpp"
#include "mpm/material_points.hpp"

namespace talus::mpm::parallel {

template <int D>
class PointDistribution {
 public:
  PointDistribution(MPI_Comm comm, const Grid<D>& grid);

  // Every rank built the same full point set: keep only this rank's share of the
  // cost partition (no communication: every rank computes the same owners).
  void keep_initial_share(MaterialPoints<D>& points) const;
  // Re-partitions all ranks' points by cost and migrates them. Collective. Points
  // kept keep their order; arrivals are appended in source-rank order, so the
  // result is deterministic. Returns the number of points that moved (all ranks).
  std::uint64_t rebalance(MaterialPoints<D>& points, const MaterialTable& materials);
  // Sends each local point to owner[slot] (same rules as rebalance). Collective.
  std::uint64_t migrate(MaterialPoints<D>& points, const MaterialTable& materials, const std::vector<int>& owner);

  // Morton key of the grid cell holding each point.
  void cell_keys(const MaterialPoints<D>& points, std::vector<std::uint64_t>& keys) const;

 private:
  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  typename Grid<D>::Vec origin_, spacing_;
  typename Grid<D>::Index cells_{};
  std::vector<std::uint64_t> keys_;
  std::vector<std::byte> send_, recv_;
};

extern template class PointDistribution<2>;
extern template class PointDistribution<3>;

}  // namespace talus::mpm::parallel
