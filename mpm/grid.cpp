#include "mpm/grid.hpp"

#include <algorithm>
#include <stdexcept>

namespace talus::mpm {

template <int D>
Grid<D>::Grid(const Vec& origin, const Vec& spacing, const Index& cells)
    : origin_(origin), spacing_(spacing), cells_(cells) {
  num_nodes_ = 1;
  for (int d = 0; d < D; ++d) {
    if (!(spacing_[d] > 0)) throw std::invalid_argument("grid spacing must be positive");
    if (cells_[d] < 1) throw std::invalid_argument("grid needs at least one cell per direction");
    nodes_[d] = cells_[d] + 1 + 2 * kGhost;
    num_nodes_ *= std::size_t(nodes_[d]);
  }
  transfer_.assign((1 + 2 * D) * num_nodes_, 0.0);
  velocity_.assign(D * num_nodes_, 0.0);
  velocity_new_.assign(D * num_nodes_, 0.0);
  active_.reserve(num_nodes_);
}

template <int D>
typename Grid<D>::Vec Grid<D>::upper() const {
  Vec u;
  for (int d = 0; d < D; ++d) u[d] = origin_[d] + cells_[d] * spacing_[d];
  return u;
}

template <int D>
bool Grid<D>::contains(const Vec& x) const {
  const Vec u = upper();
  for (int d = 0; d < D; ++d)
    if (!(x[d] >= origin_[d] && x[d] <= u[d])) return false;  // NaN fails too
  return true;
}

template <int D>
std::size_t Grid<D>::node(const Index& logical) const {
  std::size_t n = 0;
  for (int d = D - 1; d >= 0; --d) n = n * std::size_t(nodes_[d]) + std::size_t(logical[d] + kGhost);
  return n;
}

template <int D>
typename Grid<D>::Index Grid<D>::logical(std::size_t n) const {
  Index ijk{};
  for (int d = 0; d < D; ++d) {
    ijk[d] = int(n % std::size_t(nodes_[d])) - kGhost;
    n /= std::size_t(nodes_[d]);
  }
  return ijk;
}

template <int D>
typename Grid<D>::Vec Grid<D>::node_position(std::size_t n) const {
  const Index ijk = logical(n);
  Vec x;
  for (int d = 0; d < D; ++d) x[d] = origin_[d] + ijk[d] * spacing_[d];
  return x;
}

template <int D>
void Grid<D>::rebuild_active() {
  active_.clear();
  for (std::size_t n = 0; n < num_nodes_; ++n)
    if (transfer_[n] > 0) active_.push_back(std::uint32_t(n));
}

template <int D>
void Grid<D>::clear_transfer() {
  // All nodes: after a cross-rank sum any node may hold data, and ranks must add zeros
  // where they have no points.
  std::fill(transfer_.begin(), transfer_.end(), 0.0);
}

template class Grid<2>;
template class Grid<3>;

}  // namespace talus::mpm
