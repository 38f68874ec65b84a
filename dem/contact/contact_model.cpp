#include "dem/contact/contact_model.hpp"

#include "dem/contact/contact_laws.hpp"

namespace talus::dem::contact {

ContactModel contact_model(const ContactParams& c) {
  ContactModel m;
  if (normal_law(c.normal) == NormalLaw::hertz) m.normal = HertzNormal{c.kn};
  else m.normal = LinearNormal{c.kn};
  if (tangential_law(c.tangential) == TangentialLaw::history)
    m.tangential = HistoryTangential{c.kt, c.friction, c.tangential_damping};
  else m.tangential = NoTangential{};
  if (c.normal_damping > 0) m.dashpot = NormalDashpot{c.normal_damping};
  else m.dashpot = NoDashpot{};
  if (rolling_law(c.rolling) == RollingLaw::elastic_plastic) m.rolling = RollingSpring{c.rolling_friction, c.rolling_damping};
  else m.rolling = NoRolling{};
  return m;
}

}  // namespace talus::dem::contact
