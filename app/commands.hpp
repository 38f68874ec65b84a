// The talus sub-commands. main.cpp parses the command line; each command
// validates its scene completely before it writes anything.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "scene/schema.hpp"

namespace talus::scene {
class Scene;
}

namespace talus::app {

// Bad input that is not a scene key (a used output directory, a restart file that
// does not fit the scene): exit status 2 like a scene error.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
struct CommandArgs;
// The name of a run: the scene file's stem, "default" for the embedded scene
// (out/<stem>/ is the default output directory and holds the prepared packings).
std::string scene_stem(const CommandArgs& args);

struct CommandArgs {
  std::string scene;                 // scene file path ("" = embedded default)
  std::string scene_text;            // embedded scene text, used when scene is empty
  std::string out;                   // output directory ("" = out/<scene stem>)
  std::vector<std::string> sets;     // --set key=value overrides
  std::string restart;               // --restart FILE: a checkpoint to continue from
  bool overwrite = false;            // --overwrite: a fresh run may clear an earlier run's files from `out`
  int argc = 0;                      // for MPI_Init (talus run)
  char** argv = nullptr;
};

// `talus rve SCENE`: one RVE alone. Returns the process exit code.
int rve_command(const CommandArgs& args);
// `[mpirun -np N] talus run SCENE`: an MPM scene. Returns the process exit code.
int run_command(const CommandArgs& args);

// `talus study STUDY.toml [--out DIR] [--resume]` / `talus study --extract RUN_DIR`.
struct StudyArgs {
  std::string study, out, extract;
  bool resume = false;
  bool plan = false;              // --plan: print the runs and their projected work, run nothing
  std::vector<std::string> only;  // --only: run just these runs (a second lane beside a running study)
};
int study_command(const StudyArgs& args);

// `talus prepare SCENE`: the prepared packing of every dem_rve material of a
// run scene. Returns the process exit code (3: a preparation did not converge).
int prepare_command(const CommandArgs& args);
// Its work on a loaded scene (`scene_stem` names the default packing files;
// `out` overrides the file of a scene with one dem_rve material), so that a
// run could prepare what it lacks.
int prepare_scene(const scene::Scene& scene, const std::string& scene_stem, const std::string& out);

// Schemas of the two scene types (the single declaration of every scene key).
const scene::Schema& rve_schema();
const scene::Schema& run_schema();

}  // namespace talus::app
