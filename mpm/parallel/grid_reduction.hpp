// Sum of the replicated MPM grid across ranks, over active nodes only.
//
// Each rank maps its own points to a full copy of the grid; before the grid update
// the node arrays must hold the sum over all ranks. Only nodes that some rank
// touched carry data, so we (1) OR a one-bit-per-node mask across ranks, (2) pack
// the active nodes' values of every field into one buffer, (3) MPI_Allreduce it,
// (4) unpack. A column collapse touches a few percent of its grid, so this moves
// far less than reducing the whole arrays, and it is exact: a node outside the
// union is zero on every rank.
//
// Scale (design.md): a replicated grid costs O(nodes) memory, mask traffic and node work
// on every rank per step; docs/benchmarks.md ("Coupled scaling") models it: within 5 % of
// the RVE work to ~64-100 ranks of 64 RVE points each. Past that, decompose the grid: each rank owns
// a box of cells (the same space-filling-curve territories the points already
// follow), keeps a halo of one stencil width, and exchanges halo node sums with its
// neighbours only (the CB-Geo/ExaMPM design); points then migrate when they leave
// the box instead of at re-balancing only.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <mpi.h>

namespace talus::mpm::parallel {

// One block of node data inside a contiguous array: `components` doubles per node,
// node-major, starting at `offset` (in doubles) from the array start.
struct NodeBlock {
  std::size_t offset = 0;
  int components = 1;
};

class ActiveNodeReducer {
 public:
  // `nodes`: nodes per block; `layout`: the blocks of the largest array that will
  // be reduced (e.g. Grid::transfer_block(): mass 1, momentum D, force D).
  ActiveNodeReducer(MPI_Comm comm, std::size_t nodes, std::vector<NodeBlock> layout);

  // In place: values (a contiguous run of whole blocks of the layout, starting at
  // block-array offset `first`) becomes the sum over ranks. Collective.
  void sum(std::span<double> values, std::size_t first = 0);

  // Nodes active in the last sum (union over ranks), ascending.
  const std::vector<std::uint32_t>& active() const { return active_; }
  std::size_t nodes() const { return nodes_; }

 private:
  MPI_Comm comm_;
  std::size_t nodes_;
  std::vector<NodeBlock> layout_;
  // Buffers reused every step (no allocation in the time loop once grown).
  std::vector<std::uint64_t> mask_, mask_sum_;
  std::vector<std::uint32_t> active_;
  std::vector<double> packed_;
};

}  // namespace talus::mpm::parallel
