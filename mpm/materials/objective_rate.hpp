// Objective (Jaumann) stress rate, integrated with the Hughes-Winget (1980) rotation:
// over a step the stress co-rotates with the spin W = skew(grad v) by
// R = (I - W dt/2)^-1 (I + W dt/2), an exact rotation, so a rigid spin leaves the
// stress invariants unchanged to round-off.
#pragma once

#include <Eigen/Dense>

namespace talus::mpm {

// Stress `sigma` (Pa) rotated by the spin of `grad_v` (1/s) over dt (s).
inline Eigen::Matrix3d jaumann_rotate(const Eigen::Matrix3d& sigma, const Eigen::Matrix3d& grad_v, double dt) {
  const Eigen::Matrix3d W = 0.5 * (grad_v - grad_v.transpose());
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d R = (I - 0.5 * dt * W).inverse() * (I + 0.5 * dt * W);
  return R * sigma * R.transpose();
}

// Strain increment: symmetric part of grad v times dt.
inline Eigen::Matrix3d strain_increment(const Eigen::Matrix3d& grad_v, double dt) {
  return 0.5 * dt * (grad_v + grad_v.transpose());
}

// Isotropic linear elastic stress increment (Pa) for strain increment `de`; K bulk, G shear modulus (Pa).
inline Eigen::Matrix3d elastic_increment(const Eigen::Matrix3d& de, double K, double G) {
  const double tr = de.trace();
  return (K - 2.0 * G / 3.0) * tr * Eigen::Matrix3d::Identity() + 2.0 * G * de;
}

}  // namespace talus::mpm
