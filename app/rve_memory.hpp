// The memory an RVE of a scene's packing keys needs, checked before any packing is
// generated, prepared or copied into material points: a packing that cannot fit is
// refused with the figure and the key, instead of std::bad_alloc half-way or a
// preparation that swaps for ever.
#pragma once

#include <string>

#include "scene/scene.hpp"

namespace talus::app {

// Heap bytes of an RVE per particle: 2.30 MB measured for the dense 1372-sphere RVE
// after 1 s of shear (particles, pairs, old pairs, search scratch, rollback copy).
inline constexpr double kRveBytesPerParticle = 2.30e6 / 1372;

// Throws SceneError when `rves` RVEs of the packing declared under `prefix` ("" for
// talus rve, "materials.N.rve." for a dem_rve material), plus the generator's
// placement grid of one random packing, exceed the available memory; names
// packing.count (packing.cells for fcc, packing.diameter_max when the grid
// dominates). `whose` says whose RVEs they are ("the preparation", "64 material points").
void check_rves_fit(const scene::Scene& s, const std::string& prefix, double rves, const std::string& whose);

}  // namespace talus::app
