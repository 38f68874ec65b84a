// Initial packings for an RVE: where the spheres start, and the lattice L0
// of the cubic box that holds them (centred on the origin, see design.md).
#pragma once

#include <cstddef>
#include <cstdint>

#include "dem/particles.hpp"

namespace talus::dem {

struct Packing {
  Particles particles;
  Mat3 lattice;  // L0 = diag(box, box, box), m
};

// Face-centred cubic lattice of cells^3 unit cells (4 spheres each) in a cubic
// box of side `box` (m) centred on the origin; spheres of `diameter` (m) and
// solid `density` (kg/m^3), at rest. The basis is offset by a quarter cell so no
// sphere sits on a face. Throws std::invalid_argument if the spheres overlap
// (diameter > box / cells / sqrt 2) or an argument is not positive.
// `jitter` > 0 (m) displaces every sphere by a uniform random vector in the cube
// [-jitter, jitter]^3 (seeded by `seed`, wrapped into the box): a perfect lattice's
// long-time state is chaotic in the step, so repeats of a study need distinct lattices.
// Throws if the jitter could make neighbours overlap (2 sqrt 3 jitter >= the gap).
Packing fcc_packing(int cells, double box, double diameter, double density, double jitter = 0.0,
                    std::uint64_t seed = 1);

// `count` spheres with diameters uniform in [d_min, d_max] (m) at random
// positions in a cubic box of side `box` (m), with no overlaps (also through
// the periodic images), at rest. Deterministic for a given `seed`. Throws
// std::invalid_argument if the arguments are not sensible or the spheres
// cannot be placed without overlap.
Packing random_packing(std::size_t count, double box, double d_min, double d_max, double density,
                       std::uint64_t seed);

}  // namespace talus::dem
