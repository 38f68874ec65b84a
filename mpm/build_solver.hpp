// From a validated scene to a ready solver: grid, walls, materials, points from the
// [[bodies]] geometry, shape function, scheme, settings. Plus a small serial driver.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <memory>
#include <variant>

#include "mpm/solver.hpp"
#include "scene/scene.hpp"

namespace talus::mpm {

using AnySolver = std::variant<std::unique_ptr<Solver<2>>, std::unique_ptr<Solver<3>>>;

// Builds the solver of grid.dimension. Every rank builds the same points (ids are
// assigned in generation order, 0, 1, ...); a distributed run then keeps its share.
// Throws scene::SceneError naming the key for inconsistent input (gravity length,
// a body outside the grid, an unknown material name, ...).
AnySolver build_solver(const scene::Scene& scene);
template <int D>
std::unique_ptr<Solver<D>> build_solver_of(const scene::Scene& scene);

// Every check of build_solver that needs no built material (grid, material names,
// bodies and their points, settings, the gate, motion stages): talus prepare and
// the budgets of talus run make them before a dem_rve material prepares or loads
// its packing. Returns the material points of each material name.
std::map<std::string, std::size_t> check_scene_before_materials(const scene::Scene& scene);

// Dimension of the scene (grid.dimension).
int scene_dimension(const scene::Scene& scene);

// Serial driver (tests, quick runs): steps until time >= until (s) or max_steps.
// Returns the number of steps taken.
template <int D>
std::uint64_t run_serial(Solver<D>& solver, double until, std::uint64_t max_steps = UINT64_MAX);

}  // namespace talus::mpm
