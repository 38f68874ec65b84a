// A prepared packing in HDF5, one per file (written by `talus prepare`, read by
// the dem_rve material). Layout:
//   attribute format = "talus.prepared_packing", attribute version = 1
//   rve/        the relaxed RVE and the run's parameters (dem/io/rve_hdf5.hpp layout)
//   measured/{solid_density, pressure, porosity, coordination, unbalanced_ratio,
//             constrained_modulus, dt} (scalars, SI)
//   keys        the scene keys it was prepared with, one "path = TOML value" a line
#pragma once

#include <stdexcept>
#include <string>

#include "coupling/prepared_packing.hpp"

namespace talus::scene {
class Scene;
}

namespace talus::coupling::io {

// A missing, corrupt, truncated or inconsistent packing file; what() names the
// file and the dataset.
class PreparedPackingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Overwrites `path` atomically (written to path + ".tmp", then renamed).
void write_prepared_packing(const std::string& path, const PreparedPacking& packing);
// Reads and validates everything (the RVE state restores, the measured values
// are physical, the key record parses).
PreparedPacking read_prepared_packing(const std::string& path);
// Why the dem_rve material at `prefix` would refuse the packing file `path` (it does not read,
// or its keys or parameters are not the scene's), "" when it fits: a cache talus run keeps for
// a scene is prepared again when an earlier version of the scene made it.
std::string packing_misfit(const scene::Scene& scene, const std::string& prefix, const std::string& path);

}  // namespace talus::coupling::io
