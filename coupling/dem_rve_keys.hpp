// Scene keys of the dem_rve material (one [materials.rve] table per material,
// per-type: only a material of type "dem_rve" has them) and of the RVE output
// of `talus run`. Declared once here; `talus keys` documents them.
#pragma once

#include "scene/schema.hpp"

namespace talus::coupling {

// The schema-form prefix of a dem_rve material's keys.
inline constexpr const char* kDemRvePrefix = "materials[].rve.";

void add_dem_rve_keys(scene::Schema& schema);

}  // namespace talus::coupling
