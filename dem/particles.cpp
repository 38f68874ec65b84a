#include "dem/particles.hpp"

#include <numbers>

namespace talus::dem {

void Particles::add(const Vec3& position, double r, double density) {
  const double m = density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  x.push_back(position);
  v.push_back(Vec3::Zero());
  omega.push_back(Vec3::Zero());
  force.push_back(Vec3::Zero());
  torque.push_back(Vec3::Zero());
  radius.push_back(r);
  mass.push_back(m);
  inertia.push_back(0.4 * m * r * r);
}

}  // namespace talus::dem
