#include "mpm/parallel/cost_partition.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace talus::mpm::parallel {

std::vector<int> assign_owners(std::span<const std::uint64_t> keys, std::span<const std::uint64_t> ids,
                               std::span<const double> costs, int ranks) {
  const std::size_t n = keys.size();
  if (ids.size() != n || costs.size() != n) throw std::invalid_argument("assign_owners: array sizes differ");
  if (ranks < 1) throw std::invalid_argument("assign_owners: ranks < 1");
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return keys[a] != keys[b] ? keys[a] < keys[b] : ids[a] < ids[b];
  });
  // Cumulative cost in sorted order (a fixed order, so identical on every rank).
  double total = 0;
  for (std::size_t k : order) total += std::max(costs[k], 0.0);
  std::vector<int> owner(n, 0);
  double before = 0;
  int previous = -1;
  const long long r = ranks;
  for (std::size_t j = 0; j < n; ++j) {
    const std::size_t k = order[j];
    const double c = std::max(costs[k], 0.0);
    // A point belongs to the part that holds the midpoint of its cost interval.
    long long o = total > 0 ? static_cast<long long>(std::floor((before + 0.5 * c) / total * static_cast<double>(r)))
                            : static_cast<long long>(j) * r / static_cast<long long>(n);
    before += c;
    o = std::clamp<long long>(o, 0, r - 1);
    if (static_cast<long long>(n) >= r) {
      // Leave enough points for the remaining ranks, and skip no rank (monotone, no gaps).
      const long long lowest = r - static_cast<long long>(n - j);
      o = std::max(o, lowest);
      o = std::min<long long>(o, previous + 1);
    }
    previous = static_cast<int>(std::max<long long>(o, previous));
    owner[k] = static_cast<int>(o);
  }
  return owner;
}

std::vector<int> partition_by_cost(MPI_Comm comm, std::span<const std::uint64_t> keys,
                                   std::span<const std::uint64_t> ids, std::span<const double> costs) {
  int size = 1, rank = 0;
  MPI_Comm_size(comm, &size);
  MPI_Comm_rank(comm, &rank);
  const int local = static_cast<int>(keys.size());
  std::vector<int> counts(size), displs(size, 0);
  MPI_Allgather(&local, 1, MPI_INT, counts.data(), 1, MPI_INT, comm);
  for (int i = 1; i < size; ++i) displs[i] = displs[i - 1] + counts[i - 1];
  const std::size_t total = static_cast<std::size_t>(displs[size - 1]) + counts[size - 1];
  std::vector<std::uint64_t> all_keys(total), all_ids(total);
  std::vector<double> all_costs(total);
  MPI_Allgatherv(keys.data(), local, MPI_UINT64_T, all_keys.data(), counts.data(), displs.data(), MPI_UINT64_T, comm);
  MPI_Allgatherv(ids.data(), local, MPI_UINT64_T, all_ids.data(), counts.data(), displs.data(), MPI_UINT64_T, comm);
  MPI_Allgatherv(costs.data(), local, MPI_DOUBLE, all_costs.data(), counts.data(), displs.data(), MPI_DOUBLE, comm);
  const std::vector<int> all_owner = assign_owners(all_keys, all_ids, all_costs, size);
  return {all_owner.begin() + displs[rank], all_owner.begin() + displs[rank] + local};
}

double imbalance(MPI_Comm comm, double local_cost) {
  int size = 1;
  MPI_Comm_size(comm, &size);
  double max_cost = 0, sum_cost = 0;
  MPI_Allreduce(&local_cost, &max_cost, 1, MPI_DOUBLE, MPI_MAX, comm);
  MPI_Allreduce(&local_cost, &sum_cost, 1, MPI_DOUBLE, MPI_SUM, comm);
  return sum_cost > 0 ? max_cost * size / sum_cost : 1.0;
}

}  // namespace talus::mpm::parallel
