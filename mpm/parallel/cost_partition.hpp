// Cost-weighted partition of material points across MPI ranks: sort every point by
// (space-filling-curve key of its cell, global id) and cut the cumulative cost into
// `ranks` equal parts. The sort key is total, so every rank computes the same cut
// and the result does not depend on how the points were distributed before.
//
// Scale: partition_by_cost gathers one (key, id, cost) triple per point on every
// rank (24 bytes/point, only when re-balancing). Fine to ~1e6 points; past that,
// replace the gather with a parallel sample sort or a histogram of keys.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <mpi.h>

namespace talus::mpm::parallel {

// Serial core: owner rank of each point (same order as the inputs). Owners are
// contiguous runs in (key, id) order with about equal cost; when there are at
// least `ranks` points every rank gets at least one (VTK drops empty pieces).
std::vector<int> assign_owners(std::span<const std::uint64_t> keys, std::span<const std::uint64_t> ids,
                               std::span<const double> costs, int ranks);

// Collective: owner rank of each of this rank's points, from all ranks' points.
std::vector<int> partition_by_cost(MPI_Comm comm, std::span<const std::uint64_t> keys,
                                   std::span<const std::uint64_t> ids, std::span<const double> costs);

// Largest rank cost divided by the mean rank cost (1 = perfect balance). Collective.
double imbalance(MPI_Comm comm, double local_cost);

}  // namespace talus::mpm::parallel
