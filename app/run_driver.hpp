// The distributed run loop of `talus run`: partition, step, re-balance, ParaView
// output, checkpoints, progress, summary. run_command.cpp validates the input and
// sets up MPI; this file only runs what has been validated.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include <mpi.h>

#include "app/rve_point_output.hpp"
#include "mpm/io/checkpoint.hpp"
#include "mpm/solver.hpp"
#include "scene/scene.hpp"

namespace talus::app {

struct RunSetup {
  std::filesystem::path out;            // output directory (exists when run() starts)
  std::string scene_name;               // for messages
  std::string scene_toml;               // Scene::to_toml, stored in checkpoints
  long rebalance_every = 100;           // steps, 0 = never
  bool rank_cpu = false;                // parallel.rank_cpu: time each rank's CPU seconds (load balance)
  std::optional<mpm::io::RestartImages> restart;  // from --restart, already read
  std::string restart_file;
  RvePointSelection rve_points;         // output.rve_points / output.rve_near
  std::string projection;               // steps x points = point-steps, printed at the start
  std::string restart_command;          // continues checkpoint_interrupted.h5; printed when interrupted
  std::function<void()> record_outputs; // rank 0: lists what the run wrote in `out` (its manifest); else empty
};

// Exit codes of the run loop.
inline constexpr int kExitOk = 0;
inline constexpr int kExitTrouble = 3;  // numerical trouble: checkpoint written, run stopped
// SIGINT / SIGTERM: checkpoint_interrupted.h5 written, 128 + signal (130, 143).

// Every rank calls this with the full point set built from the scene (or the
// restart images in setup). Collective on MPI_COMM_WORLD.
template <int D>
int run_distributed(mpm::Solver<D>& solver, const RunSetup& setup);

// Collective: the first non-empty `local_error` over ranks (lowest rank wins), or
// "" when every rank passed "". Lets all ranks stop together on bad input.
std::string first_error(MPI_Comm comm, const std::string& local_error);

}  // namespace talus::app
