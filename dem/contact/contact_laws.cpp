#include "dem/contact/contact_laws.hpp"

#include <stdexcept>
#include <string_view>
#include <utility>

namespace talus::dem::contact {
namespace {

constexpr std::pair<std::string_view, NormalLaw> normal_laws[] = {
    {"hertz", NormalLaw::hertz},    // normal_hertz.hpp
    {"linear", NormalLaw::linear},  // normal_linear.hpp
};
constexpr std::pair<std::string_view, TangentialLaw> tangential_laws[] = {
    {"history", TangentialLaw::history},  // tangential_history.hpp
    {"none", TangentialLaw::none},        // tangential_none.hpp
};
constexpr std::pair<std::string_view, RollingLaw> rolling_laws[] = {
    {"none", RollingLaw::none},                        // NoRolling, rolling_resistance.hpp
    {"elastic_plastic", RollingLaw::elastic_plastic},  // RollingSpring, rolling_resistance.hpp
};

template <class Law, std::size_t N>
Law find(const std::pair<std::string_view, Law> (&table)[N], const std::string& name, const char* slot) {
  std::string known;
  for (const auto& [key, law] : table) {
    if (key == name) return law;
    known += (known.empty() ? "" : ", ") + std::string(key);
  }
  throw std::invalid_argument(std::string("unknown ") + slot + " contact law \"" + name + "\" (known: " + known + ")");
}

}  // namespace

NormalLaw normal_law(const std::string& name) { return find(normal_laws, name, "normal"); }
TangentialLaw tangential_law(const std::string& name) { return find(tangential_laws, name, "tangential"); }
RollingLaw rolling_law(const std::string& name) { return find(rolling_laws, name, "rolling"); }

}  // namespace talus::dem::contact
