#include "coupling/prepared_packing.hpp"

namespace talus::coupling {

double PreparedPacking::mean_diameter() const {
  const auto& r = state.particles.radius;
  double sum = 0.0;
  for (double x : r) sum += 2.0 * x;
  return r.empty() ? 0.0 : sum / static_cast<double>(r.size());
}

}  // namespace talus::coupling
