// The scene keys of an MPM scene with RVE-backed materials (mpm's keys plus dem_rve's), for
// coupling tests that load a scene file without the talus executable (app's run_schema).
#pragma once

#include "coupling/dem_rve_keys.hpp"
#include "mpm/scene_keys.hpp"
#include "scene/scene.hpp"

namespace talus::test {

inline const scene::Schema& coupled_scene_schema() {
  static const scene::Schema schema = [] {
    scene::Schema s("test");
    mpm::add_scene_keys(s);
    coupling::add_dem_rve_keys(s);
    return s;
  }();
  return schema;
}

}  // namespace talus::test
