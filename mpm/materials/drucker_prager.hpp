// Drucker-Prager elasto-plasticity, perfectly plastic, non-associated flow, Jaumann
// rate, tension cutoff with apex return. Tension-positive stress; sigma_m = tr(sigma)/3,
// s = dev(sigma), tau = sqrt(J2) = sqrt(s:s / 2).
//   yield      f = tau + eta * sigma_m - xi * c            (de Souza Neto et al. 2008, Eq. 6.121)
//   potential  g = tau + eta_bar * sigma_m                  (Eq. 6.147; eta_bar from the dilatancy angle)
//   tension    sigma_m <= min(tension_cutoff, xi c / eta)   (the cone's apex)
// Return mapping to the cone (Box 8.9): dgamma = f_trial / (G + K eta eta_bar),
// s = s_trial (1 - G dgamma / tau_trial), sigma_m = sigma_m_trial - K eta_bar dgamma.
#pragma once

#include <limits>
#include <string>

#include "mpm/material.hpp"

namespace talus::mpm {

class DruckerPrager final : public Material {
 public:
  // How the cone is fitted to Mohr-Coulomb (de Souza Neto Eqs. 6.121-6.124).
  enum class Match { plane_strain, compression, extension };
  struct Parameters {
    double youngs_modulus = 0;   // Pa
    double poisson_ratio = 0;    // -
    double friction_angle = 30;  // deg
    double dilatancy_angle = 0;  // deg, <= friction_angle
    double cohesion = 0;         // Pa
    double tension_cutoff = std::numeric_limits<double>::infinity();  // Pa, max mean stress
    Match match = Match::plane_strain;
  };
  // Inline state written by update(): values[0] accumulated plastic multiplier
  // (equivalent plastic shear strain, -), values[1] plastic volumetric strain (-,
  // dilation positive), values[2] last return: 0 elastic, 1 cone, 2 apex / tension cutoff.
  enum StateSlot { kPlasticShear = 0, kPlasticVolume = 1, kReturn = 2 };

  explicit DruckerPrager(const Parameters& p);
  static std::unique_ptr<Material> from_scene(const scene::Scene& scene, const std::string& path);

  std::string_view type() const override { return "drucker_prager"; }
  Matrix3d update(const Matrix3d& grad_v, double dt, const Matrix3d& stress, StateRef state) const override;
  double wave_speed(double density, const StateRef& state) const override;
  // plastic_shear_strain, plastic_volumetric_strain, plastic_return (the StateSlot values).
  std::vector<OutputField> output_fields() const override;
  void output_values(const StateRef& state, std::span<double> out) const override;

  // Yield function value f (Pa) of a stress; <= 0 inside.
  double yield(const Matrix3d& stress) const;
  // Plastic return of a trial stress (no rotation, no elastic step); returns the
  // plastic multiplier increment and which return was taken.
  Matrix3d return_map(const Matrix3d& trial, double& dgamma, int& kind) const;

  double eta() const { return eta_; }
  double xi() const { return xi_; }
  double eta_bar() const { return eta_bar_; }
  double bulk_modulus() const { return K_; }
  double shear_modulus() const { return G_; }
  double apex() const { return apex_; }  // Pa, largest admissible mean stress

 private:
  Parameters p_;
  double K_, G_, eta_, xi_, eta_bar_, apex_;
};

}  // namespace talus::mpm
