#include "app/default_scene.hpp"

#include <iostream>

#include "app/commands.hpp"

namespace talus::app {

// Until the coupled MPM x DEM collapse exists, the default is a shortened
// version of the seed's 864-particle simple shear RVE.
int default_command(int, char**) {
  CommandArgs args;
  args.scene_text = R"(# talus default scene: seed simple shear, 864 spheres, shortened
)";
  args.out = "out/default";
  return rve_command(args);
}

}  // namespace talus::app
