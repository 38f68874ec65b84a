// `[mpirun -np N] talus run SCENE.toml [--out DIR] [--set key=value]... [--restart FILE]`
//
// Order matters: every rank validates the scene (and reads the restart file)
// before anything is written, so bad input leaves no output directory; rank 0
// prints the error and all ranks exit non-zero together.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <variant>

#include <mpi.h>

#include "app/commands.hpp"
#include "app/continue_command.hpp"
#include "app/duration_text.hpp"
#include "app/output_directory.hpp"
#include "app/rve_memory.hpp"
#include "app/run_driver.hpp"
#include "coupling/dem_rve_keys.hpp"
#include "coupling/dem_rve_material.hpp"
#include "coupling/io/prepared_packing_hdf5.hpp"
#include "coupling/preparation_keys.hpp"
#include "mpm/build_solver.hpp"
#include "mpm/io/checkpoint.hpp"
#include "mpm/io/checkpoint_match.hpp"
#include "mpm/parallel/parallel_keys.hpp"
#include "mpm/scene_keys.hpp"
#include "mpm/time_reached.hpp"
#include "scene/budget.hpp"
#include "scene/number_text.hpp"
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

// The names talus run writes into its output directory (per-output piece folders
// points_NNNNN/ included): an entry with one of them that the manifest does not list
// blocks --overwrite (output_directory.hpp).
const OutputFiles kRunFiles{{"scene.toml", "summary.json", "scene.pvd", "grid.pvd"},
                            {{"points_", ""}, {"grid_", ".vtr"}, {"checkpoint_", ""}, {"rve_point_", ""}}};

// Keys that may change on a restart; every other key (grid, materials, bodies, walls,
// method, gravity) defines the physics of the points in the checkpoint.
const std::vector<std::string> kFreeOnRestart = {"time.", "output.", "parallel."};

// The points of a checkpoint only make sense with the physics they were computed with:
// the stored scene must agree with the current one in every key but kFreeOnRestart.
void check_restart_compatible(const scene::Scene& now, const mpm::io::CheckpointHeader& header, const std::string& file) {
  const std::string& stored_text = header.scene;
  std::optional<scene::Scene> stored;
  try {
    stored = scene::Scene::parse(run_schema(), stored_text, file + " (stored scene)");
  } catch (const scene::SceneError& e) {
    throw InputError("restart file " + file + " holds a scene this talus cannot read:\n" + e.what());
  }
  // The file numbers against the clock (the intervals may change on a restart).
  if (const std::string d = mpm::io::numbering_disagreement(header); !d.empty())
    throw InputError("restart file " + file + ": " + d + " (the file was edited or is corrupt)");
  const auto differences = now.differences(*stored, kFreeOnRestart);
  if (differences.empty()) return;
  const auto& d = differences.front();
  now.fail(d.path, "is " + d.here + " but the restart file " + file + " was written with " + d.there +
                       ": only time.*, output.* and parallel.* keys may change on a restart");
}

// Projected work of the run from its first time step (`cfl_dt` the smallest CFL step
// over all ranks), refused when it overflows or cannot finish (the rule of talus rve).
std::string project_work(const scene::Scene& sc, const mpm::SolverSettings& st, double cfl_dt, double points,
                         double start_time, std::uint64_t start_steps) {
  const double dt = std::min(st.dt_max, cfl_dt);
  const double steps = static_cast<double>(start_steps) + (st.duration - start_time) / dt;
  const std::string key = st.dt_max < cfl_dt ? "time.dt_max" : "time.duration";
  return scene::check_work(sc, key, steps, points, "point",
                           "time.duration / dt = " + scene::number_text(st.duration) + " s / " +
                               scene::number_text(dt) + " s, dt = min(time.dt_max, the CFL step " +
                               scene::number_text(cfl_dt) + " s of the fastest material wave)") +
         ", dt = " + scene::number_text(dt) + " s at the start (it follows the CFL limit)";
}

// RVE particle-steps of the run from its first step (the cost of a coupled run): per MPM
// step of dt each point of a dem_rve material takes n_sub = ceil(dt / (s dt_DEM)) substeps of
// its packing's particles. "" without such points; refused (naming the material's rve.dt)
// past what a run can count. `spread`: the points are spread over the ranks (a restart),
// else every rank holds them all.
template <int D>
std::string project_rve_work(const scene::Scene& sc, const mpm::Solver<D>& solver, double dt, double mpm_steps,
                             bool spread) {
  std::string text;
  const auto& materials = solver.materials();
  for (std::size_t m = 0; m < materials.size(); ++m) {
    const auto* rve = dynamic_cast<const coupling::DemRve*>(materials[m].get());
    if (!rve) continue;
    double points = static_cast<double>(std::count(solver.points().material.begin(), solver.points().material.end(),
                                                   static_cast<std::int32_t>(m)));
    if (spread) MPI_Allreduce(MPI_IN_PLACE, &points, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
    if (points == 0) continue;
    const std::string at = "materials." + std::to_string(m) + ".rve.";
    const std::string key = at + (sc.has(at + "dt") ? "dt" : "dt_fraction");
    double substeps = std::numeric_limits<double>::infinity();
    try {
      substeps = rve->substeps(dt);
    } catch (const std::runtime_error&) {  // more than an int: refused below with the figure
    }
    const double particles = static_cast<double>(rve->packing().state.particles.size());
    const coupling::DemRveSettings& st = rve->settings();
    const std::string work = scene::check_work(
        sc, key, mpm_steps * substeps, points * particles, "RVE particle",
        scene::number_text(mpm_steps, 4) + " MPM steps x " + scene::number_text(substeps, 4) +
            " DEM substeps of " + scene::number_text(st.dt_dem) + " s" +
            (st.time_scale > 1 ? " at time_scale " + scene::number_text(st.time_scale) : std::string()));
    // The cost model of DemRve::cost, Z the coordination.
    const double seconds =
        mpm_steps * substeps * points * particles * coupling::DemRve::particle_step_ns(rve->packing().coordination) * 1e-9;
    text += "\n  material '" + materials[m]->name() + "': " + scene::number_text(points) + " RVE points x " +
            scene::number_text(particles) + " spheres, " + scene::number_text(substeps, 4) +
            " DEM substeps per MPM step: " + work + ", about " + duration_text(seconds) + " of CPU time";
  }
  return text;
}

// Points of the checkpoint replace the generated ones (restart); every value is checked
// like scene input. Throws InputError naming the file.
template <int D>
void restore_points(mpm::Solver<D>& solver, const RunSetup& setup) {
  try {
    auto& pts = solver.points();
    pts.clear();
    const auto& images = setup.restart->images;
    for (std::size_t k = 0; k < images.size(); ++k) {
      std::span<const std::byte> in(images[k].data(), images[k].size());
      const std::size_t first = pts.size();
      pts.unpack(in, solver.materials());
      if (!in.empty()) throw std::runtime_error("trailing bytes after the packed points");
      mpm::io::check_points_match(pts, first, pts.size() - first, setup.restart->table, setup.restart->first_row[k],
                                  [&](const auto& x) { return solver.grid().contains(x); }, solver.materials());
    }
    for (std::size_t p = 0; p < pts.size(); ++p) {
      const std::string point = "point " + std::to_string(pts.id[p]);
      if (pts.material[p] < 0 || static_cast<std::size_t>(pts.material[p]) >= solver.materials().size())
        throw std::runtime_error(point + " uses material " + std::to_string(pts.material[p]) +
                                 " but the scene declares " + std::to_string(solver.materials().size()));
      if (!(pts.mass[p] > 0 && std::isfinite(pts.mass[p]) && pts.volume[p] > 0 && std::isfinite(pts.volume[p])))
        throw std::runtime_error(point + " has a mass or volume that is not a finite positive number");
      if (!pts.x(p).allFinite() || !pts.v(p).allFinite() || !pts.sigma(p).allFinite())
        throw std::runtime_error(point + " has a non-finite position, velocity or stress");
      if (!solver.grid().contains(pts.x(p))) throw std::runtime_error(point + " lies outside the scene's grid");
    }
  } catch (const std::exception& e) {
    throw InputError("restart file " + setup.restart_file + ": " + e.what());
  }
}

// Reads --restart on every rank and checks it against the scene: dimension, the
// physics keys, a run that is already finished, the points themselves.
void read_restart(const scene::Scene& scene, const std::string& file, mpm::AnySolver& solver, RunSetup& setup) {
  try {
    setup.restart = mpm::io::read_checkpoint(MPI_COMM_WORLD, file);
  } catch (const mpm::io::CheckpointError& e) {  // what() names the file
    throw InputError(std::string("--restart: ") + e.what());
  }
  setup.restart_file = file;
  const auto& h = setup.restart->header;
  const int dim = mpm::scene_dimension(scene);
  if (h.dimension != dim)
    throw InputError("restart file " + file + ": written by a " + std::to_string(h.dimension) +
                     "D scene, but grid.dimension = " + std::to_string(dim));
  // The clock first: a restart file past the run's end has nothing to continue, whatever else it holds.
  const double duration = scene.real("time.duration");
  if (mpm::time_reached(h.time, duration))
    scene.fail("time.duration", scene::number_text(duration) + " s does not extend past the time " +
                                    scene::number_text(h.time) + " s of the restart file " + file +
                                    ": nothing to continue (--set time.duration=... to extend the run)");
  check_restart_compatible(scene, h, file);
  std::visit([&](auto& s) { restore_points(*s, setup); }, solver);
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
  // A cached default file that an earlier version of the scene made (other RVE keys) is
  // prepared again, as a missing one; a file the scene names is the user's: checked, never replaced.
  if (rank == 0 && !missing)
    for (const coupling::RveMaterial& m : coupling::rve_materials(scene, stem)) {
      if (!scene.string(m.prefix + "packing_file").empty()) continue;
      if (const std::string why = coupling::io::packing_misfit(scene, m.prefix, m.packing_file); !why.empty()) {
        std::cerr << "talus run: the cached packing " << m.packing_file << " does not fit this scene: " << why
                  << "\ntalus run: preparing it again\n";
        missing = true;
      }
    }
  if (missing && rank == 0) {
    std::cerr << "talus run: preparing the RVE packing (kept for later runs of this scene)\n";
    code = prepare_scene(scene, stem, "");
  }
  MPI_Bcast(&code, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (code != 0) throw PreparationFailed{code};
  return sets;
}

// Before any packing is prepared or loaded (a dem_rve material does when built): the
// checks of build_solver that need no material, and the memory of every dem_rve
// material's RVEs, one per point (each rank builds every point before keeping its share).
void check_before_materials(const scene::Scene& scene, const std::string& stem, int ranks) {
  const std::map<std::string, std::size_t> points = mpm::check_scene_before_materials(scene);
  for (const coupling::RveMaterial& m : coupling::rve_materials(scene, stem)) {
    const double n = static_cast<double>(points.at(m.name));
    if (n == 0) continue;
    check_rves_fit(scene, m.prefix, n * ranks,
                   scene::number_text(n) + " material points of material '" + m.name + "'" +
                       (ranks > 1 ? " on each of " + std::to_string(ranks) + " ranks" : std::string()));
  }
}

// output.rve_points (ids) and output.rve_near (positions), checked like scene input.
void read_rve_point_selection(const scene::Scene& scene, RvePointSelection& out) {
  if (scene.has("output.rve_points"))
    for (double id : scene.reals("output.rve_points")) {
      if (id != std::floor(id)) scene.fail("output.rve_points", "holds a non-integer id");
      out.ids.push_back(static_cast<std::uint64_t>(id));
    }
  if (scene.has("output.rve_near")) {
    out.near = scene.reals("output.rve_near");
    if (out.near.size() % static_cast<std::size_t>(mpm::scene_dimension(scene)))
      scene.fail("output.rve_near", "needs grid.dimension values per position");
  }
}

// output.rve_near inside the grid, and every selected id an RVE-backed point
// (collective: the points may be spread over the ranks after a restart).
template <int D>
void check_rve_point_selection(const scene::Scene& scene, const mpm::Solver<D>& solver, const RvePointSelection& sel) {
  const auto& grid = solver.grid();
  for (std::size_t k = 0; k + D <= sel.near.size(); k += D)
    for (int d = 0; d < D; ++d) {
      const double x = sel.near[k + std::size_t(d)];
      if (!(x >= grid.origin()[d] && x <= grid.upper()[d]))
        scene.fail("output.rve_near", "position " + std::to_string(k / D) + " lies outside the grid (coordinate " +
                                          std::to_string(d) + " = " + scene::number_text(x) + " m, the grid spans " +
                                          scene::number_text(grid.origin()[d]) + " to " +
                                          scene::number_text(grid.upper()[d]) + " m)");
    }
  RvePointOutput<D> probe(sel);
  try {
    probe.resolve(solver.points(), MPI_COMM_WORLD);
  } catch (const RvePointSelectionError& e) {
    scene.fail(e.key, e.what());
  }
}

// Step 1 of run_command, on every rank, in phases that end in an agreement on errors
// (a rank that failed alone must not leave the others waiting in a collective call):
// the scene and solver; the restart; the projected work. Nothing is written.
class Validation {
 public:
  Validation(const CommandArgs& args, int rank, int size) : args_(args), rank_(rank), size_(size) {}

  // Runs `phase` unless an earlier one failed; then all ranks agree. False on failure.
  template <class Phase>
  bool run(const Phase& phase) {
    if (error_.empty()) {
      try {
        phase();
      } catch (const scene::SceneError& e) {
        fail(std::string("error in scene input:\n") + e.what(), 2);
      } catch (const InputError& e) {
        fail(std::string("error: ") + e.what(), 2);
      } catch (const PreparationFailed& e) {
        fail("the RVE packing could not be prepared (see above)", e.code);
      } catch (const std::exception& e) {
        fail(std::string("error: ") + e.what(), 1);
      }
    }
    error_ = first_error(MPI_COMM_WORLD, error_);
    MPI_Allreduce(MPI_IN_PLACE, &code_, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    return error_.empty();
  }
  // The exit status after a failed run(): 2 for bad input; rank 0 prints the message.
  int report() const {
    if (rank_ == 0) std::cerr << "talus run: " << error_ << "\n";
    return code_ == 0 ? 1 : code_;
  }

  void scene_and_solver() {
    auto load = [&](const std::vector<std::string>& sets) {
      return args_.scene.empty() ? scene::Scene::parse(run_schema(), args_.scene_text, "default scene", sets)
                                 : scene::Scene::load(run_schema(), args_.scene, sets);
    };
    scene = load(args_.sets);
    check_before_materials(*scene, scene_stem(args_), size_);
    // The output directory and the restart file before a packing is prepared (which may take long).
    std::error_code ec;
    if (!args_.restart.empty() && !fs::is_regular_file(args_.restart, ec))
      throw InputError("--restart " + args_.restart + ": no such file (a checkpoint_*.h5 of talus run)");
    // Without --out a restart continues in its checkpoint's own folder (as talus rve does).
    setup.out = !args_.out.empty()          ? fs::path(args_.out)
                : !args_.restart.empty() ? fs::absolute(args_.restart).parent_path()
                                         : fs::path("out") / scene_stem(args_);
    // A restart continues the files of its own directory; any other directory must be
    // free of earlier output like a fresh run's (its scene.pvd would mix two runs).
    clear_out = args_.restart.empty() || !fs::equivalent(fs::absolute(args_.restart).parent_path(), setup.out, ec);
    if (clear_out) check_fresh_output(setup.out, kRunFiles, args_.overwrite);
    std::vector<std::string> sets = args_.sets;
    for (std::string& s : packing_overrides(*scene, scene_stem(args_))) sets.push_back(std::move(s));
    if (sets.size() > args_.sets.size()) scene = load(sets);
    coupling::register_dem_rve();
    solver = mpm::build_solver(*scene);
    std::visit([&](auto& s) { points = s->points().size(); }, solver);
    if (points < static_cast<std::size_t>(size_))
      throw scene::SceneError("the scene has " + std::to_string(points) + " material points, fewer than the " +
                              std::to_string(size_) + " MPI ranks; use fewer ranks or more points per cell");
    setup.rebalance_every = scene->integer("parallel.rebalance_every");
    setup.rank_cpu = scene->boolean("parallel.rank_cpu");
    read_rve_point_selection(*scene, setup.rve_points);
  }
  void restart() {
    if (args_.restart.empty()) return;
    read_restart(*scene, args_.restart, solver, setup);
    // Continuing its own directory: the per-point series there must be the run's (issue 12).
    if (!clear_out)
      if (const std::string d = rve_point_series_disagreement(setup.out, setup.restart->header.time); !d.empty())
        throw InputError("--restart " + args_.restart + " into " + setup.out.string() + ": " + d +
                         "; continue into a new directory with --out");
  }
  void rve_points() {
    std::visit([&](auto& s) { check_rve_point_selection(*scene, *s, setup.rve_points); }, solver);
  }
  void work() {
    double cfl_dt = 0;
    std::visit([&](auto& s) { cfl_dt = s->stable_dt(); }, solver);
    MPI_Allreduce(MPI_IN_PLACE, &cfl_dt, 1, MPI_DOUBLE, MPI_MIN, MPI_COMM_WORLD);
    const auto h = setup.restart ? setup.restart->header : mpm::io::CheckpointHeader{};
    const double total = setup.restart ? static_cast<double>(h.points) : static_cast<double>(points);
    std::visit(
        [&](auto& s) {
          const auto& st = s->settings();
          setup.projection = project_work(*scene, st, cfl_dt, total, h.time, h.steps);
          const double dt = std::min(st.dt_max, cfl_dt);
          setup.projection += project_rve_work(*scene, *s, dt, (st.duration - h.time) / dt, setup.restart.has_value());
        },
        solver);
  }

  std::optional<scene::Scene> scene;
  mpm::AnySolver solver;
  RunSetup setup;
  std::size_t points = 0;
  bool clear_out = true;  // setup.out is not the directory of the run being continued

 private:
  void fail(const std::string& message, int code) { error_ = message, code_ = code; }
  const CommandArgs& args_;
  int rank_, size_;
  std::string error_;
  int code_ = 0;
};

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
  Validation v(args, rank, size);
  if (!v.run([&] { v.scene_and_solver(); }) || !v.run([&] { v.restart(); }) || !v.run([&] { v.rve_points(); }) ||
      !v.run([&] { v.work(); }))
    return v.report();
  RunSetup& setup = v.setup;
  const scene::Scene& scene = *v.scene;

  // 2. Output directory and the full scene beside the results.
  setup.scene_name = args.scene.empty() ? "default scene" : args.scene;
  setup.scene_toml = scene.to_toml();
  setup.restart_command =
      continue_command("run", args, setup.out.string(), (setup.out / "checkpoint_interrupted.h5").string());
  if (size > 1) setup.restart_command = "mpirun -np " + std::to_string(size) + " " + setup.restart_command;
  std::string io_error;
  if (rank == 0) {
    try {
      if (v.clear_out && args.overwrite) remove_owned(setup.out, kRunFiles);
      // Not an error (a continuation's first checkpoint may precede its first output), but said.
      for (const char* series : {"scene.pvd", "grid.pvd"})
        if (setup.restart && !fs::exists(setup.out / series))
          std::cerr << "talus run: note: " << (setup.out / series).string()
                    << " does not exist; it will list only the outputs after t = "
                    << scene::number_text(setup.restart->header.time) << " s\n";
      if (scene.string("mpm.motion") != "prescribed" && scene.real("geostatic.duration") > 0 &&
          mpm::time_reached(scene.real("geostatic.duration"), scene.real("time.duration")))
        std::cerr << "talus run: note: geostatic.duration = " << scene::number_text(scene.real("geostatic.duration"))
                  << " s is not shorter than time.duration = " << scene::number_text(scene.real("time.duration"))
                  << " s: the whole run is the geostatic stage, the body is never released\n";
      const auto manifest = std::make_shared<OutputManifest>(setup.out, kRunFiles);
      fs::create_directories(setup.out);
      std::ofstream(setup.out / "scene.toml") << setup.scene_toml;
      if (!fs::exists(setup.out / "scene.toml")) throw std::runtime_error("cannot write " + (setup.out / "scene.toml").string());
      manifest->record();
      setup.record_outputs = [manifest] { manifest->record(); };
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
    return std::visit([&](auto& s) { return run_distributed(*s, setup); }, v.solver);
  } catch (const std::exception& e) {
    std::cerr << "talus run: error on rank " << rank << ": " << e.what() << "\n";
    MPI_Abort(MPI_COMM_WORLD, 1);
    return 1;
  }
}

}  // namespace talus::app
