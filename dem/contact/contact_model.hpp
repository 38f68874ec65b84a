// The contact laws of a material as types: one std::variant per slot, chosen
// once from the scene's names (contact_laws.hpp's registry). The force loop is
// instantiated for the alternatives held (contact_forces.hpp, one std::visit
// per call), so no scene option is tested inside the pair loop.
#pragma once

#include <variant>

#include "dem/contact/contact_params.hpp"
#include "dem/contact/normal_hertz.hpp"
#include "dem/contact/normal_linear.hpp"
#include "dem/contact/rolling_resistance.hpp"
#include "dem/contact/tangential_history.hpp"
#include "dem/contact/tangential_none.hpp"

namespace talus::dem::contact {

// Normal dashpot slot (the tangential dashpot is part of HistoryTangential).
struct NoDashpot {
  static constexpr bool active = false;
  double force(double /*vn*/) const { return 0.0; }
};
struct NormalDashpot {
  static constexpr bool active = true;
  double gamma_n;  // N s/m
  double force(double vn) const { return normal_dashpot(gamma_n, vn); }
};

using NormalSlot = std::variant<HertzNormal, LinearNormal>;
using TangentialSlot = std::variant<HistoryTangential, NoTangential>;
using DashpotSlot = std::variant<NoDashpot, NormalDashpot>;
using RollingSlot = std::variant<NoRolling, RollingSpring>;  // rolling_resistance.hpp

struct ContactModel {
  NormalSlot normal = HertzNormal{2.0e7};
  TangentialSlot tangential = NoTangential{};
  DashpotSlot dashpot = NoDashpot{};
  RollingSlot rolling = NoRolling{};
};

// The laws `c` names, with their coefficients; throws std::invalid_argument on
// an unknown name (naming the known ones). A zero dashpot is no dashpot.
ContactModel contact_model(const ContactParams& c);

// Normal tangent stiffness df_n/dδ at overlap `delta` (m), N/m.
inline double normal_stiffness(const ContactModel& m, double delta) {
  return std::visit([delta](const auto& n) { return n.stiffness(delta); }, m.normal);
}
// Whether the normal spring is Hertz's (it stiffens with overlap and pressure).
inline bool hertz_normal(const ContactModel& m) { return std::holds_alternative<HertzNormal>(m.normal); }
inline bool has_tangential(const ContactModel& m) { return std::holds_alternative<HistoryTangential>(m.tangential); }
inline bool has_rolling(const ContactModel& m) { return std::holds_alternative<RollingSpring>(m.rolling); }

}  // namespace talus::dem::contact
