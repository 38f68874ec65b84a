// Scenes and solvers for the MPM tests: a scene from TOML text, and the solver of a
// scene with its log silenced (the tests check results, not progress lines).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "mpm/build_solver.hpp"
#include "mpm/scene_keys.hpp"
#include "scene/scene.hpp"
#include "tests/mpm/load_case.hpp"

// `text` parsed against the MPM schema; `name` stands for the file in its messages.
inline talus::scene::Scene scene_of_text(const std::string& text, const std::string& name,
                                         const std::vector<std::string>& sets = {}) {
  return talus::scene::Scene::parse(talus::mpm::scene_schema(), text, name, sets);
}

template <int D>
std::unique_ptr<talus::mpm::Solver<D>> quiet_solver(const talus::scene::Scene& sc) {
  auto s = talus::mpm::build_solver_of<D>(sc);
  s->hooks.log = [](const std::string&) {};
  return s;
}
