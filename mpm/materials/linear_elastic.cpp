#include "mpm/materials/linear_elastic.hpp"

#include <cmath>
#include <stdexcept>

#include "mpm/materials/material_parameters.hpp"
#include "mpm/materials/objective_rate.hpp"

namespace talus::mpm {

LinearElastic::LinearElastic(double E, double nu) {
  if (!(E > 0) || !(nu > -1.0 && nu < 0.5))
    throw std::invalid_argument("linear_elastic: need E > 0 and -1 < nu < 0.5");
  K_ = E / (3.0 * (1.0 - 2.0 * nu));
  G_ = E / (2.0 * (1.0 + nu));
}

std::unique_ptr<Material> LinearElastic::from_scene(const scene::Scene& scene, const std::string& path) {
  return std::make_unique<LinearElastic>(required_real(scene, path, "youngs_modulus"),
                                         required_real(scene, path, "poisson_ratio"));
}

Matrix3d LinearElastic::update(const Matrix3d& grad_v, double dt, const Matrix3d& stress, StateRef) const {
  return jaumann_rotate(stress, grad_v, dt) + elastic_increment(strain_increment(grad_v, dt), K_, G_);
}

double LinearElastic::wave_speed(double density, const StateRef&) const {
  return std::sqrt((K_ + 4.0 * G_ / 3.0) / density);
}

}  // namespace talus::mpm
