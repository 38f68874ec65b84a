// The RVE part of `talus run`'s summary.json: what the RVEs of every dem_rve
// material cost and reached, summed over ranks. Empty for a scene without RVEs.
#pragma once

#include <string>

#include <mpi.h>

#include "mpm/material.hpp"
#include "mpm/material_points.hpp"

namespace talus::app {

// Collective. JSON members (each line `  "key": value,`) for rank 0; wall_seconds
// of this invocation. Also prints the inertial-number warning (design.md: past 1e-2).
template <int D>
std::string rve_summary_json(const mpm::MaterialTable& materials, const mpm::MaterialPoints<D>& points,
                             double wall_seconds, MPI_Comm comm);

}  // namespace talus::app
