#include "coupling/rve_effects.hpp"

namespace talus::coupling {

std::vector<std::string> rve_effects_in_force(const dem::RveParams& p) {
  const dem::ContactParams& c = p.contact;
  const bool friction = c.tangential == "history";
  std::vector<std::string> out;
  if (p.rotation) out.push_back("rotation");
  if (friction) out.push_back("tangential_friction");
  if (c.rolling != "none") out.push_back("rolling_resistance");
  if (c.normal_damping > 0) out.push_back("normal_dashpot");
  if (friction && c.tangential_damping > 0) out.push_back("tangential_dashpot");
  if (p.damping > 0) out.push_back("global_damping");
  if (p.reynolds_stress) out.push_back("reynolds_stress");
  return out;
}

std::string json_name_list(const std::vector<std::string>& names) {
  std::string out = "[";
  for (const auto& n : names) out += (out.size() > 1 ? ", \"" : "\"") + n + "\"";
  return out + "]";
}

}  // namespace talus::coupling
