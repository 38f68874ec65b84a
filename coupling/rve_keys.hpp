// The scene keys that define a DEM RVE (packing, solid density, contact law,
// global damping, neighbour skin), declared once and read with a key prefix:
// `talus rve` reads them at the top level ("contact.kn"), the dem_rve material
// under its table ("materials.0.rve.contact.kn"). Same declaration, same reader.
#pragma once

#include <string>
#include <vector>

#include "dem/packing.hpp"
#include "dem/rve.hpp"
#include "scene/scene.hpp"

namespace talus::coupling {

// Where the keys live: `prefix` in schema form ("" or "materials[].rve."); for a
// per-type table, the element's type key and the types that have these keys.
struct KeyScope {
  std::string prefix;
  std::string type_key;
  std::vector<std::string> for_types;
};

// Declares packing.*, material.density, contact.*, damping.*, neighbour.skin under `scope`.
void add_rve_keys(scene::Schema& schema, const KeyScope& scope);

// Readers take the concrete prefix ("" or "materials.0.rve.").
dem::RveParams read_rve_params(const scene::Scene& scene, const std::string& prefix);
// The initial packing of the scene; generator errors name the key that caused them.
dem::Packing read_packing(const scene::Scene& scene, const std::string& prefix);

// The first RVE parameter in which `stored` (a checkpoint's, a prepared packing's)
// differs from `scene_made` (read_rve_params of the scene), named by its scene key:
// "contact.friction: the checkpoint was made with 0.3, the scene says 0.5" (with
// `made_by` = "the checkpoint", keys under `prefix`); "" when they agree, bit for
// bit (the same scene value gives the same double). One place for every restart path.
std::string rve_params_difference(const dem::RveParams& stored, const dem::RveParams& scene_made,
                                  const std::string& prefix, const std::string& made_by);

// True for the keys (relative to the prefix) that define the RVE's particles and
// laws: a restart or a prepared packing must agree with the scene on them.
bool defines_the_rve(const std::string& relative_path);

}  // namespace talus::coupling
