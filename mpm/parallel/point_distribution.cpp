#include "mpm/parallel/point_distribution.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "mpm/parallel/cost_partition.hpp"
#include "mpm/parallel/space_filling_curve.hpp"

namespace talus::mpm::parallel {

template <int D>
PointDistribution<D>::PointDistribution(MPI_Comm comm, const Grid<D>& grid)
    : comm_(comm), origin_(grid.origin()), spacing_(grid.spacing()), cells_(grid.cells()) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
}

template <int D>
void PointDistribution<D>::cell_keys(const MaterialPoints<D>& points, std::vector<std::uint64_t>& keys) const {
  keys.resize(points.size());
  std::array<int, D> cell{};
  for (std::size_t p = 0; p < points.size(); ++p) {
    const auto x = points.x(p);
    for (int d = 0; d < D; ++d) {
      const double c = std::floor((x[d] - origin_[d]) / spacing_[d]);
      cell[d] = std::isfinite(c) ? static_cast<int>(std::clamp(c, 0.0, static_cast<double>(cells_[d] - 1))) : 0;
    }
    keys[p] = morton_key(cell);
  }
}

template <int D>
void PointDistribution<D>::keep_initial_share(MaterialPoints<D>& points) const {
  std::vector<std::uint64_t> keys;
  cell_keys(points, keys);
  const std::vector<int> owner = assign_owners(keys, points.id, points.cost, size_);
  std::vector<bool> keep(points.size());
  for (std::size_t p = 0; p < points.size(); ++p) keep[p] = owner[p] == rank_;
  points.keep_if(keep);
}

template <int D>
std::uint64_t PointDistribution<D>::rebalance(MaterialPoints<D>& points, const MaterialTable& materials) {
  if (size_ == 1) return 0;
  cell_keys(points, keys_);
  const std::vector<int> owner = partition_by_cost(comm_, keys_, points.id, points.cost);
  return migrate(points, materials, owner);
}

template <int D>
std::uint64_t PointDistribution<D>::migrate(MaterialPoints<D>& points, const MaterialTable& materials,
                                            const std::vector<int>& owner) {
  if (owner.size() != points.size()) throw std::invalid_argument("migrate: one owner per point");
  // Pack the leaving points, grouped by destination rank.
  std::vector<std::vector<std::size_t>> leaving(static_cast<std::size_t>(size_));
  for (std::size_t p = 0; p < points.size(); ++p)
    if (owner[p] != rank_) leaving.at(static_cast<std::size_t>(owner[p])).push_back(p);
  send_.clear();
  std::vector<int> send_counts(size_, 0), send_displs(size_, 0), recv_counts(size_, 0), recv_displs(size_, 0);
  std::uint64_t moved = 0;
  for (int r = 0; r < size_; ++r) {
    const std::size_t before = send_.size();
    if (!leaving[r].empty()) points.pack(leaving[r], send_);
    moved += leaving[r].size();
    if (send_.size() - before > static_cast<std::size_t>(std::numeric_limits<int>::max()))
      throw std::runtime_error("migrate: more than 2 GB of points to one rank");
    send_counts[r] = static_cast<int>(send_.size() - before);
    send_displs[r] = static_cast<int>(before);
  }
  MPI_Alltoall(send_counts.data(), 1, MPI_INT, recv_counts.data(), 1, MPI_INT, comm_);
  std::size_t recv_total = 0;
  for (int r = 0; r < size_; ++r) {
    recv_displs[r] = static_cast<int>(recv_total);
    recv_total += static_cast<std::size_t>(recv_counts[r]);
  }
  recv_.resize(recv_total);
  MPI_Alltoallv(send_.data(), send_counts.data(), send_displs.data(), MPI_BYTE, recv_.data(), recv_counts.data(),
                recv_displs.data(), MPI_BYTE, comm_);
  // Drop the leavers, then append the arrivals in source-rank order.
  std::vector<bool> keep(points.size());
  for (std::size_t p = 0; p < points.size(); ++p) keep[p] = owner[p] == rank_;
  points.keep_if(keep);
  for (int r = 0; r < size_; ++r) {
    if (recv_counts[r] == 0) continue;
    std::span<const std::byte> in(recv_.data() + recv_displs[r], static_cast<std::size_t>(recv_counts[r]));
    points.unpack(in, materials);
    if (!in.empty()) throw std::runtime_error("migrate: trailing bytes after unpacking points from rank " + std::to_string(r));
  }
  std::uint64_t moved_all = 0;
  MPI_Allreduce(&moved, &moved_all, 1, MPI_UINT64_T, MPI_SUM, comm_);
  return moved_all;
}

template class PointDistribution<2>;
template class PointDistribution<3>;

}  // namespace talus::mpm::parallel
