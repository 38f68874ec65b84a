// Reading material parameters from a [[materials]] entry: missing keys are errors
// naming the key (the schema cannot know which keys a given type needs).
#pragma once

#include <string>

#include "scene/scene.hpp"

namespace talus::mpm {

inline double required_real(const scene::Scene& scene, const std::string& path, const std::string& key) {
  const std::string full = path + "." + key;
  if (!scene.has(full))
    scene.fail(path + ".type", "material type '" + scene.string(path + ".type") + "' needs key '" + full + "'");
  return scene.real(full);
}

}  // namespace talus::mpm
