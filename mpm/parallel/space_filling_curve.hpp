// Space-filling-curve keys of grid cells: points sorted by the key of their cell
// and cut into contiguous runs get compact, well-separated rank territories, so the
// grid nodes a rank touches stay few (a cheap stand-in for a spatial decomposition).
#pragma once

#include <cstdint>
#include <span>

namespace talus::mpm::parallel {

// Morton (Z-order) key of a cell with non-negative indices `cell` (2 or 3 entries):
// the bits of the indices interleaved, x in the lowest bit. 2D uses 32 bits per
// axis, 3D 21 bits per axis; larger indices are clamped.
std::uint64_t morton_key(std::span<const int> cell);

}  // namespace talus::mpm::parallel
