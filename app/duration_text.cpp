#include "app/duration_text.hpp"

#include <cmath>
#include <cstdio>

#include "scene/number_text.hpp"

namespace talus::app {

std::string duration_text(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  constexpr double kYear = 365.25 * 86400;
  if (seconds >= kYear) return scene::number_text(seconds / kYear, 3) + " years";  // no 300-digit hours
  const long s = std::lround(seconds);
  char buf[32];
  if (s >= 86400) std::snprintf(buf, sizeof buf, "%ldd%02ldh", s / 86400, (s / 3600) % 24);
  else if (s >= 3600) std::snprintf(buf, sizeof buf, "%ldh%02ldm", s / 3600, (s / 60) % 60);
  else if (s >= 60) std::snprintf(buf, sizeof buf, "%ldm%02lds", s / 60, s % 60);
  else std::snprintf(buf, sizeof buf, "%lds", s);
  return buf;
}

}  // namespace talus::app
