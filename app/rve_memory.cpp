#include "app/rve_memory.hpp"

#include <cmath>

#include "scene/budget.hpp"
#include "scene/number_text.hpp"

namespace talus::app {

void check_rves_fit(const scene::Scene& s, const std::string& prefix, double rves, const std::string& whose) {
  const auto key = [&](const std::string& k) { return prefix + k; };
  const bool fcc = s.string(key("packing.type")) == "fcc";
  const double box = s.real(key("packing.box"));
  const double d_max = fcc ? s.real(key("packing.diameter")) : s.real(key("packing.diameter_max"));
  const double count = fcc ? 4.0 * std::pow(static_cast<double>(s.integer(key("packing.cells"))), 3)
                           : static_cast<double>(s.integer(key("packing.count")));
  // random: the generator's placement grid holds one empty list (24 bytes) per cell of side d_max.
  const double grid_bytes = fcc ? 0.0 : 24.0 * std::pow(std::floor(box / d_max), 3);
  const double rve_bytes = count * kRveBytesPerParticle;
  const std::string driver = fcc                          ? "packing.cells"
                             : grid_bytes > rves * rve_bytes ? "packing.diameter_max"
                                                             : "packing.count";
  std::string what = (rves == 1 ? "an RVE" : scene::number_text(rves) + " RVEs") + " of " +
                     scene::number_text(count) + " spheres";
  if (!whose.empty()) what += " (" + whose + ")";
  if (!fcc)
    what += ", placed on a grid of " + scene::number_text(std::pow(std::floor(box / d_max), 3)) + " cells of " +
            key("packing.diameter_max");
  scene::check_memory(s, key(driver), rves * rve_bytes + grid_bytes, what);
}

}  // namespace talus::app
