// Structured Cartesian background grid: origin, spacing and cell counts per
// direction, node fields as flat arrays. One layer of ghost nodes surrounds the
// domain so that wide shape functions (B-spline, uGIMP) keep partition of unity next
// to walls; boundary conditions act on the wall node layer and the ghosts behind it.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Dense>

namespace talus::mpm {

template <int D>
class Grid {
 public:
  static_assert(D == 2 || D == 3);
  using Vec = Eigen::Matrix<double, D, 1>;
  using Index = std::array<int, D>;
  static constexpr int kGhost = 1;  // ghost node layers on each side

  // origin (m): the domain's lower corner; spacing (m) per direction; cells per direction.
  Grid(const Vec& origin, const Vec& spacing, const Index& cells);

  const Vec& origin() const { return origin_; }
  const Vec& spacing() const { return spacing_; }
  const Index& cells() const { return cells_; }
  Vec upper() const;  // m, domain's upper corner = origin + cells * spacing
  // True when x lies in the closed domain [origin, upper].
  bool contains(const Vec& x) const;

  // Nodes are numbered lexicographically (x fastest) over logical indices
  // i = -kGhost .. cells+kGhost in each direction; node i sits at origin + i*spacing.
  const Index& nodes_per_dim() const { return nodes_; }
  std::size_t num_nodes() const { return num_nodes_; }
  std::size_t node(const Index& logical) const;
  Index logical(std::size_t node) const;
  Vec node_position(std::size_t node) const;
  // Node number step of a unit step of the logical index along d.
  std::size_t node_stride(int d) const {
    std::size_t stride = 1;
    for (int e = 0; e < d; ++e) stride *= std::size_t(nodes_[e]);
    return stride;
  }
  // Calls f(node) for every node whose logical index along `d` is `i`, ascending: a layer
  // of nodes (a wall's ghosts) at the cost of its own nodes, not of the grid's.
  template <class F>
  void for_each_in_layer(int d, int i, F&& f) const {
    const std::size_t stride = node_stride(d);
    const std::size_t slab = stride * std::size_t(nodes_[d]), offset = stride * std::size_t(i + kGhost);
    for (std::size_t outer = 0; outer < num_nodes_; outer += slab)
      for (std::size_t a = 0; a < stride; ++a) f(outer + offset + a);
  }

  // P2G results, one contiguous block [mass (N) | momentum (D*N) | force (D*N)] so a
  // single in-place sum across ranks reduces all of them (Solver::Hooks::sum_grid).
  std::span<double> transfer_block() { return transfer_; }
  std::span<double> mass() { return {transfer_.data(), num_nodes_}; }
  std::span<double> momentum() { return {transfer_.data() + num_nodes_, D * num_nodes_}; }
  std::span<double> force() { return {transfer_.data() + (1 + D) * num_nodes_, D * num_nodes_}; }
  std::span<const double> mass() const { return {transfer_.data(), num_nodes_}; }
  std::span<const double> momentum() const { return {transfer_.data() + num_nodes_, D * num_nodes_}; }
  std::span<const double> force() const { return {transfer_.data() + (1 + D) * num_nodes_, D * num_nodes_}; }
  // Velocity at the start of the step (momentum / mass) and after the update, m/s, D per node.
  std::span<double> velocity() { return velocity_; }
  std::span<double> velocity_new() { return velocity_new_; }
  std::span<const double> velocity() const { return velocity_; }
  std::span<const double> velocity_new() const { return velocity_new_; }

  // Nodes with mass after the (reduced) P2G, ascending.
  const std::vector<std::uint32_t>& active() const { return active_; }
  // Rebuilds active() from mass > 0.
  void rebuild_active();
  // Zeroes mass, momentum and force on the nodes touched last step (or all nodes).
  void clear_transfer();

 private:
  Vec origin_, spacing_;
  Index cells_{}, nodes_{};
  std::size_t num_nodes_ = 0;
  std::vector<double> transfer_;
  std::vector<double> velocity_, velocity_new_;
  std::vector<std::uint32_t> active_;
};

extern template class Grid<2>;
extern template class Grid<3>;

}  // namespace talus::mpm
