// Sphere particles stored field by field (structure of arrays): the hot loops
// walk one field at a time and no particle is ever a heap object of its own.
#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Dense>  // Core + cross products + determinants

namespace talus::dem {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

struct Particles {
  std::vector<Vec3> x;       // position, m (inside the adaptive box after each step)
  // In an Rve (rve.hpp): v the peculiar velocity c' = Qᵀ(v − G x) and omega the
  // spin relative to the frame Qᵀω − w', both in RVE-frame components; elsewhere lab velocities.
  std::vector<Vec3> v;       // velocity, m/s
  std::vector<Vec3> omega;   // angular velocity, rad/s
  std::vector<Vec3> force;   // contact force of the current step, N
  std::vector<Vec3> torque;  // contact torque of the current step, N m
  std::vector<double> radius;   // m
  std::vector<double> mass;     // kg
  std::vector<double> inertia;  // moment of inertia (2/5 m r^2), kg m^2

  std::size_t size() const { return x.size(); }
  // Appends a sphere at rest with the given radius and solid density (kg/m^3).
  void add(const Vec3& position, double r, double density);
};

}  // namespace talus::dem
