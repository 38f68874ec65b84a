// Modified USL (Sulsky et al. 1995; Nairn 2003): after moving the points, their new
// momentum is mapped back to the grid and the stress is updated from that velocity,
// which removes the small-mass-node velocity blow-up of USL.
#pragma once

#include "mpm/solver.hpp"

namespace talus::mpm {

template <int D>
class ModifiedUpdateStressLast final : public Scheme<D> {
 public:
  std::string_view name() const override { return "musl"; }
  void advance(Solver<D>& s, double dt) const override {
    s.particles_to_grid(/*with_forces=*/true);
    s.grid_update(dt);
    s.grid_to_particles(dt);
    s.remap_momentum();
    s.update_stress(dt, /*updated=*/true);
  }
};

}  // namespace talus::mpm
