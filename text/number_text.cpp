#include "text/number_text.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace talus::text {

std::string number_text(double value, int digits) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, value);
  return buf;
}

std::string exact_number_text(double value) {
  for (int digits = 6; digits < 17; ++digits) {
    std::string text = number_text(value, digits);
    if (std::strtod(text.c_str(), nullptr) == value) return text;
  }
  return number_text(value, 17);
}

namespace {
// The `digits`-digit decimal nearest `limit` on the side `down` asks for. Printing
// rounds to nearest; stepping one unit in the last place fixes a rounding the wrong way.
std::string rounded_limit(double limit, int digits, bool down) {
  if (!std::isfinite(limit) || limit == 0) return number_text(limit, digits);
  std::string text = number_text(limit, digits);
  for (int i = 0; i < 4; ++i) {
    const double printed = std::strtod(text.c_str(), nullptr);
    if (down ? printed <= limit : printed >= limit) return text;
    const double ulp = std::pow(10.0, std::floor(std::log10(std::fabs(printed))) - (digits - 1));
    text = number_text(down ? printed - ulp : printed + ulp, digits);
  }
  return text;
}
}  // namespace

std::string upper_limit_text(double limit, int digits) { return rounded_limit(limit, digits, true); }
std::string lower_limit_text(double limit, int digits) { return rounded_limit(limit, digits, false); }

}  // namespace talus::text
