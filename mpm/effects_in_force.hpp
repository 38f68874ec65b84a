// The MPM effects a run computes (design.md "Effects a scene declares"), named for
// summary.json: gravity (effects.gravity), wall friction (a face of type "friction"),
// volumetric smoothing (mpm.volumetric_smoothing = "nodal").
#pragma once

#include <string>
#include <vector>

#include "mpm/boundary.hpp"
#include "mpm/solver.hpp"

namespace talus::mpm {

template <int D>
std::vector<std::string> effects_in_force(const SolverSettings& s, const Walls<D>& walls) {
  std::vector<std::string> out;
  if (s.with_gravity) out.push_back("gravity");
  for (const Wall& w : walls)
    if (w.kind == Wall::Kind::friction) {
      out.push_back("wall_friction");
      break;
    }
  if (s.volumetric_smoothing == VolumetricSmoothing::nodal) out.push_back("volumetric_smoothing");
  return out;
}

}  // namespace talus::mpm
