// Sphere particles stored field by field (structure of arrays): the hot loops
// walk one field at a time and no particle is ever a heap object of its own.
#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Dense>  // Core + cross products + determinants

namespace talus::dem {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

// U l for an upper-triangular U: the same sums as the full product, less the
// products with its exact zeros (they only add ±0).
inline Vec3 upper_times(const Mat3& U, const Vec3& l) {
  return Vec3(U(0, 0) * l[0] + U(0, 1) * l[1] + U(0, 2) * l[2], U(1, 1) * l[1] + U(1, 2) * l[2], U(2, 2) * l[2]);
}

// Eigen's dot and cross, written out component by component for the hot
// loops, in Eigen's order of operations (so the same round-off): GCC keeps these
// in registers, where Eigen's 2+1 packet splitting of a Vec3 shuffles and spills.
inline double dot3(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline Vec3 cross3(const Vec3& a, const Vec3& b) {
  return Vec3(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]);
}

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
