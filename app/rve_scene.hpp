// The scene of a `talus rve` run and what it makes: with packing_file set, the keys the
// packing was prepared with become the scene's; the RVE parameters, the starting
// particles and the imposed velocity gradient read from it. Shared by the command and
// the restart checks (app/rve_continuation.hpp).
#pragma once

#include <optional>

#include "app/commands.hpp"
#include "coupling/prepared_packing.hpp"
#include "dem/rve.hpp"
#include "scene/scene.hpp"

namespace talus::app {

// The scene of a run. With packing_file set, the keys the packing was prepared with
// become the scene's (placed before the user's --set values, which may not contradict
// them): a restart, scene.toml and every check then see the packing's values.
struct RveScene {
  scene::Scene scene;
  std::optional<coupling::PreparedPacking> prepared;
};

// The scene of `args` (file or embedded text, --set applied, packing_file's keys merged).
RveScene load_rve_scene(const CommandArgs& args);

// The particles the run starts with (what a checkpoint's particles must be).
dem::Particles initial_particles(const RveScene& rs);

// The RVE parameters of the scene, with the energy ledger on: summary.json reports it.
dem::RveParams run_params(const scene::Scene& scene);

// loading.velocity_gradient as a matrix (row i holds dv_i/dx_j).
dem::Mat3 velocity_gradient(const scene::Scene& s);

}  // namespace talus::app
