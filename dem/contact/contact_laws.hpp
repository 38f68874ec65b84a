// The one table of contact laws, selected by plain name (normal, tangential and rolling slots).
#pragma once

#include <string>

namespace talus::dem::contact {

enum class NormalLaw { hertz, linear };
enum class TangentialLaw { history, none };
enum class RollingLaw { none, elastic_plastic };

// Throw std::invalid_argument naming the unknown law and the known ones.
NormalLaw normal_law(const std::string& name);
TangentialLaw tangential_law(const std::string& name);
RollingLaw rolling_law(const std::string& name);

}  // namespace talus::dem::contact
