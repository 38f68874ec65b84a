// Update Stress First (Bardenhagen 2002): stress from the velocity mapped at the start
// of the step, then forces from the new stress.
#pragma once

#include "mpm/solver.hpp"

namespace talus::mpm {

template <int D>
class UpdateStressFirst final : public Scheme<D> {
 public:
  std::string_view name() const override { return "usf"; }
  void advance(Solver<D>& s, double dt) const override {
    s.particles_to_grid(/*with_forces=*/false);
    s.update_stress(dt, /*updated=*/false);
    s.compute_grid_forces();
    s.grid_update(dt);
    s.grid_to_particles(dt);
  }
};

}  // namespace talus::mpm
