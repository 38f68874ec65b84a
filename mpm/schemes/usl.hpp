// Update Stress Last (Sulsky et al. 1994): stress from the updated grid velocity.
#pragma once

#include "mpm/solver.hpp"

namespace talus::mpm {

template <int D>
class UpdateStressLast final : public Scheme<D> {
 public:
  std::string_view name() const override { return "usl"; }
  void advance(Solver<D>& s, double dt) const override {
    s.particles_to_grid(/*with_forces=*/true);
    s.grid_update(dt);
    s.grid_to_particles(dt);
    s.update_stress(dt, /*updated=*/true);
  }
};

}  // namespace talus::mpm
