#include "mpm/materials/drucker_prager.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "mpm/materials/material_parameters.hpp"
#include "mpm/materials/objective_rate.hpp"

namespace talus::mpm {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

// (eta, xi) of de Souza Neto Eqs. 6.121-6.124 for angle phi (rad).
void cone_fit(DruckerPrager::Match m, double phi, double& eta, double& xi) {
  const double s = std::sin(phi), c = std::cos(phi), t = std::tan(phi);
  switch (m) {
    case DruckerPrager::Match::plane_strain: {
      const double r = std::sqrt(9.0 + 12.0 * t * t);
      eta = 3.0 * t / r;
      xi = 3.0 / r;
      return;
    }
    case DruckerPrager::Match::compression:  // outer cone: triaxial compression edges
      eta = 6.0 * s / (std::sqrt(3.0) * (3.0 - s));
      xi = 6.0 * c / (std::sqrt(3.0) * (3.0 - s));
      return;
    case DruckerPrager::Match::extension:  // inner cone
      eta = 6.0 * s / (std::sqrt(3.0) * (3.0 + s));
      xi = 6.0 * c / (std::sqrt(3.0) * (3.0 + s));
      return;
  }
}
}  // namespace

DruckerPrager::DruckerPrager(const Parameters& p) : p_(p) {
  if (!(p.youngs_modulus > 0) || !(p.poisson_ratio > -1.0 && p.poisson_ratio < 0.5))
    throw std::invalid_argument("drucker_prager: need E > 0 and -1 < nu < 0.5");
  if (!(p.friction_angle >= 0 && p.friction_angle < 90) || !(p.dilatancy_angle >= 0) ||
      p.dilatancy_angle > p.friction_angle || !(p.cohesion >= 0))
    throw std::invalid_argument("drucker_prager: need 0 <= dilatancy <= friction < 90 deg and cohesion >= 0");
  K_ = p.youngs_modulus / (3.0 * (1.0 - 2.0 * p.poisson_ratio));
  G_ = p.youngs_modulus / (2.0 * (1.0 + p.poisson_ratio));
  cone_fit(p.match, p.friction_angle * kDeg, eta_, xi_);
  double xi_bar = 0;
  cone_fit(p.match, p.dilatancy_angle * kDeg, eta_bar_, xi_bar);
  const double cone_apex = eta_ > 0 ? xi_ * p.cohesion / eta_ : std::numeric_limits<double>::infinity();
  apex_ = std::min(cone_apex, p.tension_cutoff);
  if (!std::isfinite(apex_))
    throw std::invalid_argument("drucker_prager: zero friction angle needs a finite tension_cutoff");
}

std::unique_ptr<Material> DruckerPrager::from_scene(const scene::Scene& scene, const std::string& path) {
  Parameters p;
  p.youngs_modulus = required_real(scene, path, "youngs_modulus");
  p.poisson_ratio = required_real(scene, path, "poisson_ratio");
  p.friction_angle = required_real(scene, path, "friction_angle");
  p.dilatancy_angle = scene.has(path + ".dilatancy_angle") ? scene.real(path + ".dilatancy_angle") : 0.0;
  p.cohesion = scene.has(path + ".cohesion") ? scene.real(path + ".cohesion") : 0.0;
  if (scene.has(path + ".tension_cutoff")) p.tension_cutoff = scene.real(path + ".tension_cutoff");
  if (p.dilatancy_angle > p.friction_angle)
    scene.fail(path + ".dilatancy_angle", "must not exceed friction_angle");
  if (p.friction_angle == 0 && !scene.has(path + ".tension_cutoff"))
    scene.fail(path + ".friction_angle", "a zero friction angle needs tension_cutoff");
  const std::string m = scene.has(path + ".cone") ? scene.string(path + ".cone") : "plane_strain";
  p.match = m == "compression" ? Match::compression : m == "extension" ? Match::extension : Match::plane_strain;
  return std::make_unique<DruckerPrager>(p);
}

double DruckerPrager::yield(const Matrix3d& s) const {
  const double m = s.trace() / 3.0;
  const Matrix3d dev = s - m * Matrix3d::Identity();
  return std::sqrt(0.5 * dev.squaredNorm()) + eta_ * m - xi_ * p_.cohesion;
}

Matrix3d DruckerPrager::return_map(const Matrix3d& trial, double& dgamma, int& kind) const {
  const Matrix3d I = Matrix3d::Identity();
  const double m_tr = trial.trace() / 3.0;
  const Matrix3d s_tr = trial - m_tr * I;
  const double tau_tr = std::sqrt(0.5 * s_tr.squaredNorm());
  const double f_tr = tau_tr + eta_ * m_tr - xi_ * p_.cohesion;
  dgamma = 0;
  kind = 0;
  if (f_tr <= 0 && m_tr <= apex_) return trial;
  if (f_tr > 0) {
    const double dg = f_tr / (G_ + K_ * eta_ * eta_bar_);
    const double tau = tau_tr - G_ * dg;
    const double m = m_tr - K_ * eta_bar_ * dg;
    if (tau >= 0 && m <= apex_) {
      dgamma = dg;
      kind = 1;
      return (tau_tr > 0 ? (tau / tau_tr) * s_tr : Matrix3d::Zero().eval()) + m * I;
    }
  }
  // Apex / tension cutoff: mean stress onto the cap, shear limited to the cone there.
  kind = 2;
  const double tau_cap = std::max(0.0, xi_ * p_.cohesion - eta_ * apex_);
  const double tau = std::min(tau_tr, tau_cap);
  dgamma = (tau_tr - tau) / G_;
  return (tau_tr > 0 ? (tau / tau_tr) * s_tr : Matrix3d::Zero().eval()) + apex_ * I;
}

Matrix3d DruckerPrager::update(const Matrix3d& grad_v, double dt, const Matrix3d& stress, StateRef state) const {
  const Matrix3d trial =
      jaumann_rotate(stress, grad_v, dt) + elastic_increment(strain_increment(grad_v, dt), K_, G_);
  double dgamma = 0;
  int kind = 0;
  const Matrix3d out = return_map(trial, dgamma, kind);
  if (kind != 0) {
    state.values[kPlasticShear] += dgamma;
    state.values[kPlasticVolume] += (trial.trace() - out.trace()) / (3.0 * K_);
  }
  state.values[kReturn] = kind;
  return out;
}

double DruckerPrager::wave_speed(double density, const StateRef&) const {
  return std::sqrt((K_ + 4.0 * G_ / 3.0) / density);
}

std::vector<OutputField> DruckerPrager::output_fields() const {
  return {{"plastic_shear_strain", 1}, {"plastic_volumetric_strain", 1}, {"plastic_return", 1}};
}

void DruckerPrager::output_values(const StateRef& state, std::span<double> out) const {
  out[0] = state.values[kPlasticShear];
  out[1] = state.values[kPlasticVolume];
  out[2] = state.values[kReturn];
}

}  // namespace talus::mpm
