// `[mpirun -np N] talus run SCENE.toml [--out DIR] [--set key=value]... [--restart FILE]`
//
// Order matters: every rank validates the scene (and reads the restart file)
// before anything is written, so bad input leaves no output directory; rank 0
// prints the error and all ranks exit non-zero together.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <variant>

#include <mpi.h>

#include "app/commands.hpp"
#include "app/run_driver.hpp"
#include "coupling/dem_rve_keys.hpp"
#include "coupling/dem_rve_material.hpp"
#include "coupling/preparation_keys.hpp"
#include "mpm/build_solver.hpp"
#include "mpm/io/checkpoint.hpp"
#include "mpm/parallel/parallel_keys.hpp"
#include "mpm/scene_keys.hpp"
#include "scene/scene.hpp"

namespace talus::app {

namespace fs = std::filesystem;

const scene::Schema& run_schema() {
  static const scene::Schema schema = [] {
    scene::Schema s("MPM scenes (`talus run`)");
    mpm::add_scene_keys(s);
    mpm::parallel::add_parallel_keys(s);
    coupling::add_dem_rve_keys(s);
    return s;
  }();
  return schema;
}

namespace {

// MPI_Init .. MPI_Finalize for the lifetime of the command.
struct MpiSession {
  MpiSession(int argc, char** argv) {
    int initialized = 0;
    MPI_Initialized(&initialized);
    if (!initialized) {
      MPI_Init(&argc, &argv);
      owner = true;
    }
  }
  ~MpiSession() {
    if (owner) MPI_Finalize();
  }
  bool owner = false;
};

// The points of a checkpoint only make sense on the grid and materials they were
// computed with; time, output and parallel keys may change on restart.
void check_restart_compatible(const scene::Scene& now, const std::string& stored_text, const std::string& file) {
  std::optional<scene::Scene> stored;
  try {
    stored = scene::Scene::parse(run_schema(), stored_text, file + " (stored scene)");
  } catch (const scene::SceneError&) {
    return;  // written under other scene keys: nothing to compare against
  }
  auto differ = [&](const std::string& key, const std::string& was) {
    throw mpm::io::CheckpointError("restart file " + file + " was written with " + key + " = " + was +
                                   ", but the scene (" + now.origin(key) + ") changes it");
  };
  auto list = [](const std::vector<double>& v) {
    std::ostringstream s;
    s << "[";
    for (std::size_t i = 0; i < v.size(); ++i) s << (i ? ", " : "") << v[i];
    s << "]";
    return s.str();
  };
  for (const char* key : {"grid.origin", "grid.spacing", "grid.cells"})
    if (stored->reals(key) != now.reals(key)) differ(key, list(stored->reals(key)));
  if (stored->count("materials") != now.count("materials"))
    differ("materials", std::to_string(stored->count("materials")) + " entries");
  for (std::size_t m = 0; m < now.count("materials"); ++m) {
    const std::string key = "materials." + std::to_string(m) + ".type";
    if (stored->string(key) != now.string(key)) differ(key, stored->string(key));
  }
}

// A preparation that did not converge: it has said why; the run exits with `code`.
struct PreparationFailed {
  int code;
};

// The packing file of every dem_rve material, as overrides that name it, so every
// rank reads the same file. A missing default file is prepared first by rank 0:
// the automatic, cached preparation stage (talus prepare makes the same file). A
// file the scene names must exist. Collective.
std::vector<std::string> packing_overrides(const scene::Scene& scene, const std::string& stem) {
  std::vector<std::string> sets;
  bool missing = false;
  for (const coupling::RveMaterial& m : coupling::rve_materials(scene, stem)) {
    const bool named = !scene.string(m.prefix + "packing_file").empty();
    if (named && !fs::exists(m.packing_file))
      scene.fail(m.prefix + "packing_file", "'" + m.packing_file +
                                                "' does not exist (make it with talus prepare SCENE, or set it to \"\" "
                                                "to have talus run prepare out/<scene>/packing_<material>.h5)");
    missing = missing || !fs::exists(m.packing_file);
    std::string quoted = "\"";
    for (char c : m.packing_file) quoted += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
    sets.push_back(m.prefix + "packing_file=" + quoted + "\"");
  }
  int rank = 0, code = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (missing && rank == 0) {
    std::cerr << "talus run: preparing the RVE packing (kept for later runs of this scene)\n";
    code = prepare_scene(scene, stem, "");
  }
  MPI_Bcast(&code, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (code != 0) throw PreparationFailed{code};
  return sets;
}

template <int D>
int run_solver(mpm::Solver<D>& solver, RunSetup& setup, const int rank) {
  // Points of the checkpoint replace the generated ones (restart).
  std::string error;
  if (setup.restart) {
    try {
      auto& pts = solver.points();
      pts.clear();
      for (const auto& image : setup.restart->images) {
        std::span<const std::byte> in(image.data(), image.size());
        pts.unpack(in, solver.materials());
        if (!in.empty()) throw std::runtime_error("trailing bytes after the packed points");
      }
      for (std::size_t p = 0; p < pts.size(); ++p) {
        if (pts.material[p] < 0 || static_cast<std::size_t>(pts.material[p]) >= solver.materials().size())
          throw std::runtime_error("point " + std::to_string(pts.id[p]) + " uses material " +
                                   std::to_string(pts.material[p]) + " but the scene declares " +
                                   std::to_string(solver.materials().size()));
        if (!solver.grid().contains(pts.x(p)))
          throw std::runtime_error("point " + std::to_string(pts.id[p]) + " lies outside the scene's grid");
      }
    } catch (const std::exception& e) {
      error = "restart file " + setup.restart_file + ": " + e.what();
    }
  }
  error = first_error(MPI_COMM_WORLD, error);
  if (!error.empty()) {
    if (rank == 0) std::cerr << "talus run: error: " << error << "\n";
    return 1;
  }
  return run_distributed<D>(solver, setup);
}

}  // namespace

std::string scene_stem(const CommandArgs& args) {
  return args.scene.empty() ? "default" : fs::path(args.scene).stem().string();
}

int run_command(const CommandArgs& args) {
  MpiSession mpi(args.argc, args.argv);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);

  // 1. Validate everything on every rank; nothing is written yet.
  std::string error;
  int code = 0;
  std::optional<scene::Scene> scene;
  mpm::AnySolver solver;
  RunSetup setup;
  try {
    auto load = [&](const std::vector<std::string>& sets) {
      return args.scene.empty() ? scene::Scene::parse(run_schema(), args.scene_text, "default scene", sets)
                                : scene::Scene::load(run_schema(), args.scene, sets);
    };
    scene = load(args.sets);
    std::vector<std::string> sets = args.sets;
    for (std::string& s : packing_overrides(*scene, scene_stem(args))) sets.push_back(std::move(s));
    if (sets.size() > args.sets.size()) scene = load(sets);
    coupling::register_dem_rve();
    solver = mpm::build_solver(*scene);
    std::size_t points = 0;
    std::visit([&](auto& s) { points = s->points().size(); }, solver);
    if (points < static_cast<std::size_t>(size))
      throw scene::SceneError("the scene has " + std::to_string(points) + " material points, fewer than the " +
                              std::to_string(size) + " MPI ranks; use fewer ranks or more points per cell");
    setup.rebalance_every = scene->integer("parallel.rebalance_every");
    if (scene->has("output.rve_points"))
      for (double id : scene->reals("output.rve_points")) {
        if (id != std::floor(id)) scene->fail("output.rve_points", "holds a non-integer id");
        setup.rve_points.ids.push_back(static_cast<std::uint64_t>(id));
      }
    if (scene->has("output.rve_near")) {
      setup.rve_points.near = scene->reals("output.rve_near");
      if (setup.rve_points.near.size() % static_cast<std::size_t>(mpm::scene_dimension(*scene)))
        scene->fail("output.rve_near", "needs grid.dimension values per position");
    }
  } catch (const scene::SceneError& e) {
    error = std::string("error in scene input:\n") + e.what();
    code = 2;
  } catch (const PreparationFailed& e) {
    error = "the RVE packing could not be prepared (see above)";
    code = e.code;
  } catch (const std::exception& e) {
    error = std::string("error: ") + e.what();
    code = 1;
  }
  if (error.empty() && !args.restart.empty()) {
    try {
      setup.restart = mpm::io::read_checkpoint(MPI_COMM_WORLD, args.restart);
      setup.restart_file = args.restart;
      const int dim = mpm::scene_dimension(*scene);
      if (setup.restart->header.dimension != dim)
        throw mpm::io::CheckpointError("restart file " + args.restart + ": written by a " +
                                       std::to_string(setup.restart->header.dimension) +
                                       "D scene, but grid.dimension = " + std::to_string(dim));
      check_restart_compatible(*scene, setup.restart->header.scene, args.restart);
    } catch (const std::exception& e) {
      error = std::string("error: --restart: ") + e.what();
      code = 1;
    }
  }
  error = first_error(MPI_COMM_WORLD, error);
  if (!error.empty()) {
    int worst = code;
    MPI_Allreduce(&code, &worst, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    if (rank == 0) std::cerr << "talus run: " << error << "\n";
    return worst == 0 ? 1 : worst;
  }

  // 2. Output directory and the full scene beside the results.
  const std::string stem = scene_stem(args);
  setup.out = args.out.empty() ? fs::path("out") / stem : fs::path(args.out);
  setup.scene_name = args.scene.empty() ? "default scene" : args.scene;
  setup.scene_toml = scene->to_toml();
  std::string io_error;
  if (rank == 0) {
    try {
      fs::create_directories(setup.out);
      std::ofstream(setup.out / "scene.toml") << setup.scene_toml;
      if (!fs::exists(setup.out / "scene.toml")) throw std::runtime_error("cannot write " + (setup.out / "scene.toml").string());
    } catch (const std::exception& e) {
      io_error = std::string("output directory ") + setup.out.string() + ": " + e.what();
    }
  }
  io_error = first_error(MPI_COMM_WORLD, io_error);
  if (!io_error.empty()) {
    if (rank == 0) std::cerr << "talus run: error: " << io_error << "\n";
    return 1;
  }

  // 3. Run. An unexpected error on one rank would leave the others blocked: abort all.
  try {
    return std::visit([&](auto& s) { return run_solver(*s, setup, rank); }, solver);
  } catch (const std::exception& e) {
    std::cerr << "talus run: error on rank " << rank << ": " << e.what() << "\n";
    MPI_Abort(MPI_COMM_WORLD, 1);
    return 1;
  }
}

}  // namespace talus::app
