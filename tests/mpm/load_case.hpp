// Loads a scene of cases/ (path relative to the source tree) against the MPM schema.
#pragma once

#include <string>
#include <vector>

#include "mpm/scene_keys.hpp"
#include "scene/scene.hpp"

inline talus::scene::Scene load_case(const std::string& rel, const std::vector<std::string>& sets = {}) {
  return talus::scene::Scene::load(talus::mpm::scene_schema(), std::string(TALUS_SOURCE_DIR) + "/" + rel, sets);
}
