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

bool Particles::share_constants(const Particles& other) {
  const bool r = radius.share_if_equal(other.radius), m = mass.share_if_equal(other.mass);
  return inertia.share_if_equal(other.inertia) && r && m;
}

}  // namespace talus::dem
