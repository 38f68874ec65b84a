// Verlet pair list of the RVE, found with a cell list over particles + EPB
// ghosts. A pair is stored once, as owner indices i < j and the image n of j
// it meets (x_j + Lr n - x_i is the branch vector at build). Sorted by i, so
// i is implicit: the pairs of i are [first[i], first[i+1]).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "dem/epb_ghosts.hpp"

namespace talus::dem {

// A pair's image n, 3 bytes: a ghost lies within r_c of the box, |n_k| <= 5.
using PairImage = std::array<std::int8_t, 3>;
inline Image to_image(const PairImage& n) { return Image(n[0], n[1], n[2]); }

struct PairList {
  std::vector<std::uint32_t> j;      // partner j > i of each pair
  std::vector<PairImage> image;
  std::vector<Vec3> spring;          // tangential history: force on i from j, N
  std::vector<Vec3> rolling;         // rolling history M_r, torque on i, N m (empty without rolling resistance)
  std::vector<std::uint32_t> first;  // pairs of particle i: [first[i], first[i+1])
  Image largest_image = Image::Zero();  // max |n_k| over all ghosts (>= 1), for the rebuild test
  std::size_t size() const { return j.size(); }
};

// Reusable buffers of the search (ghosts and the cell grid): no allocation once warm.
struct NeighbourSearch {
  Ghosts ghosts;
  std::vector<std::uint32_t> cell_start, cell_items, item_cell;

  // Builds `out` (reusing capacity; springs zeroed) with every pair whose
  // separation is below r_i + r_j + skin. `x` inside the box of `Lr`;
  // rc >= 2 max radius + skin; Lxx, Lyy, Lzz >= 2 rc.
  void build(const std::vector<Vec3>& x, const std::vector<double>& radius, const Mat3& Lr, double rc,
             double skin, PairList& out);
};

}  // namespace talus::dem
