// The stress.csv format of an RVE: one row per output with the lattice, the
// averaged contact and Reynolds stresses, pressure, porosity, coordination, their
// scatter and the deformation gradient. `talus rve` writes it for its RVE, `talus
// run` for each RVE-backed point it looks inside (rve_point_<id>/stress.csv), so a
// point and an RVE driven alone can be compared column by column.
#pragma once

#include <string>

#include "dem/rve.hpp"

namespace talus::app {

// The header line (no newline).
extern const char* const kRveStressHeader;

// A value as stress.csv writes it (15 significant digits): a restart compares its
// checkpoint's time with the rows by this text.
std::string rve_csv_number(double v);

// One row (with newline) for `rve` at time `t` (s), `a` averaged over the interval
// that ends there. Values with 15 significant digits.
std::string rve_stress_row(double t, const dem::Rve& rve, const dem::StressAverage& a);

}  // namespace talus::app
