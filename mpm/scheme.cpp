#include "mpm/scheme.hpp"

#include <stdexcept>

#include "mpm/schemes/musl.hpp"
#include "mpm/schemes/usf.hpp"
#include "mpm/schemes/usl.hpp"

namespace talus::mpm {

namespace {
const char* const kNames[] = {"usf", "usl", "musl"};  // the registration table, with make_scheme below
}

template <int D>
std::unique_ptr<Scheme<D>> make_scheme(const std::string& name) {
  if (name == "usf") return std::make_unique<UpdateStressFirst<D>>();
  if (name == "usl") return std::make_unique<UpdateStressLast<D>>();
  if (name == "musl") return std::make_unique<ModifiedUpdateStressLast<D>>();
  throw std::invalid_argument("unknown update scheme '" + name + "' (known: usf, usl, musl)");
}

std::vector<std::string> scheme_names() { return {std::begin(kNames), std::end(kNames)}; }

template std::unique_ptr<Scheme<2>> make_scheme<2>(const std::string&);
template std::unique_ptr<Scheme<3>> make_scheme<3>(const std::string&);

}  // namespace talus::mpm
