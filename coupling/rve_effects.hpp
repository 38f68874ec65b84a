// The effects an RVE computes (design.md "Effects a scene declares"), named for
// summary.json and the README: what the scene declared, after its defaults.
#pragma once

#include <string>
#include <vector>

#include "dem/rve.hpp"

namespace talus::coupling {

// In a fixed order: rotation, tangential_friction, rolling_resistance, normal_dashpot,
// tangential_dashpot, global_damping, reynolds_stress (each only when in force).
std::vector<std::string> rve_effects_in_force(const dem::RveParams& params);

// ["a", "b"]: a JSON array of the names (plain identifiers, nothing to escape).
std::string json_name_list(const std::vector<std::string>& names);

}  // namespace talus::coupling
