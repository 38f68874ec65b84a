// Verlet pair list of the RVE, found with a cell list over particles + EPB
// ghosts. A pair is stored once, as owner indices i < j and the image n of j
// it meets (x_j + Lr n - x_i is the branch vector at build), n as its code in
// the list's ImageCode. Sorted by i, so i is implicit: the pairs of i are [first[i], first[i+1]).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "dem/epb_ghosts.hpp"

namespace talus::dem {

// An image n with |n_k| <= m_k as one index (the force loop's row of its table of
// Lr n), fixed at the neighbour build by the list's largest_image m.
struct ImageCode {
  int s1, s2, base;  // strides of n1 and n0; code of n = 0
  explicit ImageCode(const Image& m)
      : s1(2 * m[2] + 1), s2((2 * m[1] + 1) * s1), base(m[0] * s2 + m[1] * s1 + m[2]), m_(m) {}
  std::size_t size() const { return static_cast<std::size_t>((2 * m_[0] + 1) * s2); }
  int operator()(const Image& n) const { return n[0] * s2 + n[1] * s1 + n[2] + base; }
  Image image(int code) const {  // the code's digits are n + m, each in [0, 2m]
    return Image(code / s2 - m_[0], code % s2 / s1 - m_[1], code % s1 - m_[2]);
  }
  const Image& half_widths() const { return m_; }

 private:
  Image m_;
};
// A pair's image code: a ghost lies within r_c of the box, |n_k| <= 5, at most 11³ codes.
using PairImage = std::uint16_t;

struct PairList {
  std::vector<std::uint32_t> j;      // partner j > i of each pair
  std::vector<PairImage> image;      // ImageCode(largest_image) of the image n of j
  std::vector<Vec3> spring;          // tangential history: force on i from j, N
  std::vector<Vec3> rolling;         // rolling history M_r, torque on i, N m (empty without rolling resistance)
  std::vector<std::uint32_t> first;  // pairs of particle i: [first[i], first[i+1])
  Image largest_image = Image::Zero();  // max |n_k| over all ghosts (>= 1): the rebuild test, the image codes
  Image image_of(std::size_t q) const { return ImageCode(largest_image).image(image[q]); }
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
