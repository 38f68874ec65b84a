// The scene keys of an RVE preparation (target pressure, compaction friction,
// tolerances, DEM step, time budget), declared once under a key prefix, and the
// record of the keys a prepared packing was made with, which a run must match.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "coupling/prepared_packing.hpp"
#include "coupling/rve_keys.hpp"
#include "coupling/rve_preparation.hpp"
#include "scene/scene.hpp"

namespace talus::coupling {

// Declares preparation.{pressure, friction, inertial_number, unbalanced_ratio, pressure_tolerance,
// dt, dt_fraction, max_time, probe_strain} under `scope` (like add_rve_keys).
void add_preparation_keys(scene::Schema& schema, const KeyScope& scope);

// Reads them with the concrete prefix ("" or "materials.0.rve.").
PreparationSettings read_preparation(const scene::Scene& scene, const std::string& prefix);

// Every key of add_rve_keys and add_preparation_keys, relative to `prefix`
// ("contact.kn"), with its value in the scene as TOML text (scene::value_text).
std::vector<std::pair<std::string, std::string>> packing_keys(const scene::Scene& scene, const std::string& prefix);

// A material of type dem_rve in a run scene.
struct RveMaterial {
  std::size_t index = 0;     // materials.<index>
  std::string name;          // materials.<index>.name
  std::string prefix;        // "materials.<index>.rve."
  std::string packing_file;  // where its prepared packing lives (packing_file())
};

// Every material of type "dem_rve" of `scene`, in order (empty when none).
std::vector<RveMaterial> rve_materials(const scene::Scene& scene, const std::string& scene_stem);

// The prepared packing of material `index`: its rve.packing_file key, or when
// that is "" (or not declared) out/<scene_stem>/packing_<material name>.h5.
// talus prepare writes it there and the run reads it from there.
std::string packing_file(const scene::Scene& scene, std::size_t index, const std::string& scene_stem);

// Throws scene::SceneError (scene.fail) naming the first key under `prefix`
// whose value differs from the one `packing` was prepared with, or that only
// one of them has; `file` is the packing file, for the message.
void check_packing_matches(const PreparedPacking& packing, const scene::Scene& scene, const std::string& prefix,
                           const std::string& file);

}  // namespace talus::coupling
