#include "app/inertial_number_warning.hpp"

#include <algorithm>  // before coupling/rve_statistics.hpp, which uses std::clamp without it
#include <sstream>

#include "coupling/rve_statistics.hpp"
#include "text/number_text.hpp"

namespace talus::app {

std::string inertial_number_warning(double p95, double largest, double p95_phys, double largest_phys) {
  constexpr double kQuasiStatic = coupling::kQuasiStaticInertialNumber;
  auto g = [](double v) { return text::number_text(v, 3); };
  std::ostringstream w;
  // The flow's own inertia first: no time scale is to blame, so none is to be lowered.
  if (p95_phys > kQuasiStatic)
    w << "talus run: warning: the flow itself is inertial: the 95th-percentile physical inertial number "
      << "(without time_scale) is " << g(p95_phys) << " (largest " << g(largest_phys)
      << "), past 1e-2, so the RVEs are not quasi-static whatever the time scale (RVE I " << g(p95) << ")\n";
  else if (p95 > kQuasiStatic)
    w << "talus run: warning: materials.*.rve.time_scale moves the RVEs into another regime: their "
      << "95th-percentile inertial number is " << g(p95) << " (largest " << g(largest)
      << "), past 1e-2, while the flow's own (without time_scale) is " << g(p95_phys)
      << "; lower materials.*.rve.time_scale towards 1 (measured on the default column with the fixed "
         "coupling, README \"Study 2 with the fixed coupling\": time_scale 2 left the run-out (L_inf - L0)/L0 "
         "at time_scale 1's 2.62, time_scale 4 shortened it by one point spacing to 2.50 (-5 %; with 200 "
         "spheres 2.50, 2.38, 2.38), while the RVEs' I p95 went 0.10, 0.16, 0.25; "
         "cases/studies/column_reference.toml)\n";
  return w.str();
}

}  // namespace talus::app
