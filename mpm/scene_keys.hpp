// The MPM scene schema (`talus run`): every key declared once with unit, range,
// default and help. `talus keys` and docs/scene-keys.md are generated from it.
#pragma once

#include "scene/schema.hpp"

namespace talus::mpm {

// Adds every MPM key to `schema` (coupling/ may add its own material keys after).
void add_scene_keys(scene::Schema& schema);
// The MPM schema alone, built once.
const scene::Schema& scene_schema();

}  // namespace talus::mpm
