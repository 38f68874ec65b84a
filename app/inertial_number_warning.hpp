// The inertial-number warning of `talus run` (design.md "Time scaling and the inertial
// number"): it tells the flow's own inertia (I_phys) from the regime change a time scale
// makes (I_RVE = time_scale * I_phys past 1e-2 where I_phys is below it).
#pragma once

#include <string>

namespace talus::app {

// The warning line (ending in a newline) for the run's 95th-percentile and largest I_RVE
// and I_phys; empty when the RVEs stayed quasi-static.
std::string inertial_number_warning(double p95, double largest, double p95_phys, double largest_phys);

}  // namespace talus::app
