// Ghost images of the evolutionary periodic boundary (EPB), paper Table 1.
// The cut-off layers are imaged face by face: z first (x, y re-wrapped), then
// y counting those ghosts (x re-wrapped), then x counting all ghosts so far;
// corners need no special case. Every image within r_c of the box results.
#pragma once

#include <cstdint>
#include <vector>

#include "dem/lattice.hpp"

namespace talus::dem {

// Ghosts as structure of arrays: position = x[owner] + Lr · image.
struct Ghosts {
  std::vector<std::uint32_t> owner;
  std::vector<Image> image;  // integer coordinates in the (reduced) imaging lattice
  std::vector<Vec3> x;       // m
  std::size_t size() const { return owner.size(); }
  void clear() {
    owner.clear();
    image.clear();
    x.clear();
  }
};

// Fills `out` (reusing its capacity) with the EPB ghosts of the particles at
// `x` (inside the box of Lr) for a cut-off `rc` (m). `Lr` upper triangular with
// Lxx, Lyy, Lzz >= 2 rc, so each particle has at most one ghost per face.
void build_epb_ghosts(const std::vector<Vec3>& x, const Mat3& Lr, double rc, Ghosts& out);

}  // namespace talus::dem
