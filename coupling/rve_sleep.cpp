#include "coupling/rve_sleep.hpp"

#include <cmath>
#include <limits>

namespace talus::coupling {

double strain_increment(const dem::Mat3& grad_v, double dt) { return grad_v.norm() * dt; }

double kinetic_energy_ratio(double kinetic_energy, double pressure, double volume) {
  if (!(pressure > 0)) return std::numeric_limits<double>::quiet_NaN();
  return kinetic_energy / (pressure * volume);
}

bool may_fall_asleep(const SleepTolerances& tol, double strain, double unbalanced, double kinetic) {
  // NaN (a measure undefined) compares false: such an RVE stays awake.
  return strain <= tol.strain_increment && unbalanced <= tol.unbalanced_force && kinetic <= tol.kinetic_energy;
}

}  // namespace talus::coupling
