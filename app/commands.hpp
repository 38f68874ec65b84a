// The talus sub-commands. main.cpp parses the command line; each command
// validates its scene completely before it writes anything.
#pragma once

#include <string>
#include <vector>

#include "scene/schema.hpp"

namespace talus::app {

struct CommandArgs {
  std::string scene;                 // scene file path ("" = embedded default)
  std::string scene_text;            // embedded scene text, used when scene is empty
  std::string out;                   // output directory ("" = out/<scene stem>)
  std::vector<std::string> sets;     // --set key=value overrides
  std::string restart;               // --restart FILE: a checkpoint to continue from
  int argc = 0;                      // for MPI_Init (talus run)
  char** argv = nullptr;
};

// `talus rve SCENE`: one RVE alone. Returns the process exit code.
int rve_command(const CommandArgs& args);
// `[mpirun -np N] talus run SCENE`: an MPM scene. Returns the process exit code.
int run_command(const CommandArgs& args);

// Schemas of the two scene types (the single declaration of every scene key).
const scene::Schema& rve_schema();
const scene::Schema& run_schema();

}  // namespace talus::app
