// Isotropic linear elasticity in rate form with the Jaumann rate (hypoelastic):
// sigma_dot = lambda tr(D) I + 2 G D + W sigma - sigma W.
#pragma once

#include <string>

#include "mpm/material.hpp"

namespace talus::mpm {

class LinearElastic final : public Material {
 public:
  // youngs_modulus E (Pa) > 0, poisson_ratio nu in (-1, 0.5).
  LinearElastic(double youngs_modulus, double poisson_ratio);
  static std::unique_ptr<Material> from_scene(const scene::Scene& scene, const std::string& path);

  std::string_view type() const override { return "linear_elastic"; }
  Matrix3d update(const Matrix3d& grad_v, double dt, const Matrix3d& stress, StateRef state) const override;
  // P-wave speed sqrt((K + 4G/3) / rho), m/s.
  double wave_speed(double density, const StateRef& state) const override;

  double bulk_modulus() const { return K_; }
  double shear_modulus() const { return G_; }

 private:
  double K_, G_;
};

}  // namespace talus::mpm
