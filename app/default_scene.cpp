#include "app/default_scene.hpp"

#include "app/commands.hpp"

namespace talus::app {

// Until the coupled MPM x DEM collapse exists, `talus` with no arguments runs
// the seed's 864-sphere simple shear RVE (cases/rve/simple_shear_864.toml)
// shortened to 1 s (shear strain 0.5): about 2.3e7 particle-steps, seconds on one core.
int default_command(int, char**) {
  CommandArgs args;
  args.scene_text = R"(# talus default scene: cases/rve/simple_shear_864.toml shortened to 1 s
[packing]
type = "fcc"
cells = 6
box = 2.0
diameter = 0.2
[material]
density = 2650.0
[contact]
normal = "hertz"
kn = 2.0e7
tangential = "history"
kt = 2.0e6
friction = 0.3
[damping]
coefficient = 20.0
reference = "mean_flow"
[loading]
velocity_gradient = [[0.0, 0.0, 0.5], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
duration = 1.0
dt = 3.688e-5
[output]
every = 0.05
vtk = true
)";
  args.out = "out/default";
  args.overwrite = true;  // the demo replaces its own earlier output
  return rve_command(args);
}

}  // namespace talus::app
