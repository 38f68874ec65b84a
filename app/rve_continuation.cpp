#include "app/rve_continuation.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <fstream>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "app/rve_stress_csv.hpp"
#include "coupling/rve_keys.hpp"
#include "dem/state_check.hpp"
#include "scene/budget.hpp"
#include "scene/number_text.hpp"

namespace talus::app {

namespace fs = std::filesystem;
using dem::Rve;

namespace {

// The particles of a checkpoint must be those the scene's packing makes (count, radius,
// mass): a file whose datasets were cut or edited is refused.
void check_stored_particles(const dem::Particles& stored, const dem::Particles& made, const std::string& file) {
  if (stored.size() != made.size())
    throw InputError("restart file '" + file + "' holds " + std::to_string(stored.size()) +
                     " particles, but the scene's packing (packing.*) makes " + std::to_string(made.size()) +
                     ": the file was cut or edited");
  for (std::size_t i = 0; i < made.size(); ++i)
    if (stored.radius[i] != made.radius[i] || stored.mass[i] != made.mass[i] || stored.inertia[i] != made.inertia[i])
      throw InputError("restart file '" + file + "': particle " + std::to_string(i) +
                       " has another radius, mass or inertia than the scene's packing (packing.*, material.density) "
                       "gives it: the file was edited");
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read '" + file.string() + "'");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

Rve restored_rve(const RveScene& rs, const std::string& file, Continuation& cont) {
  const scene::Scene& scene = rs.scene;
  dem::io::RveCheckpoint ckpt;
  try {
    ckpt = dem::io::read_rve_checkpoint(file);
  } catch (const dem::io::RveStateError& e) {
    throw InputError(std::string("--restart: ") + e.what());
  }
  std::optional<scene::Scene> before;
  try {
    before = scene::Scene::parse(rve_schema(), ckpt.run.scene_toml, "scene stored in '" + file + "'");
  } catch (const scene::SceneError& e) {
    throw InputError("restart file '" + file + "' holds a scene this talus cannot read:\n" + e.what());
  }
  const auto differences = scene.differences(*before, {"loading.", "output."});
  if (!differences.empty()) {
    const auto& d = differences.front();
    scene.fail(d.path, "is " + d.here + " but " + d.there + " in the run being continued ('" + file +
                           "'): every key but loading.* and output.* must match it");
  }
  if (const std::string d = coupling::rve_params_difference(ckpt.rve.params, coupling::read_rve_params(scene, ""), "",
                                                            "the checkpoint");
      !d.empty())
    throw InputError("restart file '" + file + "': " + d + " (the file was edited or is corrupt)");
  try {  // the rates the run that wrote it (its own loading.dt) could have reached
    dem::check_state_rates(ckpt.rve.state, before->real("loading.dt"));
    // |U' l| <= 2 |G|_F |l| (U' = the upper part of Q^T G Q + its transpose's).
    dem::check_state_springs(ckpt.rve.state, ckpt.rve.params, before->real("loading.dt"),
                             2.0 * velocity_gradient(*before).norm());
  } catch (const std::invalid_argument& e) {
    throw InputError("restart file '" + file + "': dataset " + e.what());
  }
  check_stored_particles(ckpt.rve.state.particles, initial_particles(rs), file);
  cont.record = std::move(ckpt.run);
  try {
    ckpt.rve.params.energy_ledger = true;  // summary.json reports it (not a stored parameter)
    Rve rve = Rve::restore(std::move(ckpt.rve.params), ckpt.rve.state);
    // The schedule origin is a round time within half a step of a state the run went through.
    if (cont.record.schedule_time > rve.time() + before->real("loading.dt"))
      throw InputError("restart file '" + file + "': its output schedule starts at t = " +
                       scene::number_text(cont.record.schedule_time) + " s, after the state's time " +
                       scene::number_text(rve.time()) + " s: the file is corrupt");
    // Same dt: the original schedule goes on (bitwise the uninterrupted run);
    // a new dt counts its outputs (and checkpoints) from the checkpoint time.
    if (before->real("loading.dt") != scene.real("loading.dt")) {
      // At an output the schedule goes on from the round time it aimed at, not
      // that time rounded to the old steps; inside an interval (a box-too-thin stop) from the state's time.
      const bool at_output = cont.record.last_row_time >= 0 ? rve.time() == cont.record.last_row_time
                                                            : rve.steps() == cont.record.schedule_step;
      cont.record.schedule_step = rve.steps();
      cont.record.schedule_time = at_output ? cont.record.scheduled_time : rve.time();
      cont.record.scheduled_time = cont.record.schedule_time;
    }
    return rve;
  } catch (const std::invalid_argument& e) {
    throw InputError("restart file '" + file + "' holds an invalid RVE state: " + e.what());
  }
}

Schedule plan_schedule(const scene::Scene& scene, const Rve& rve, const Continuation& cont, const std::string& restart,
                       double critical_dt) {
  const double dt = scene.real("loading.dt"), duration = scene.real("loading.duration");
  const double every = scene.real("output.every");
  Schedule plan;
  plan.step0 = cont.record.schedule_step;
  plan.time0 = cont.record.schedule_time;
  plan.dt = dt;
  const double remaining = std::round((duration - plan.time0) / dt);
  // A step far below the critical one is the likelier mistake than a long duration.
  scene::check_work(scene, dt < 1e-3 * critical_dt ? "loading.dt" : "loading.duration",
                    static_cast<double>(plan.step0) + std::max(1.0, remaining),
                    static_cast<double>(rve.particles().size()), "particle",
                    "loading.duration / loading.dt = " + scene::number_text(duration) + " s / " +
                        scene::number_text(dt) + " s");
  plan.total = plan.step0 + static_cast<std::uint64_t>(std::max(1.0, remaining));
  if (!restart.empty() && (remaining < 1.0 || plan.total <= rve.steps()))
    scene.fail("loading.duration", scene::number_text(duration) + " s does not extend past the checkpoint time " +
                                       scene::number_text(rve.time()) + " s of '" + restart +
                                       "': nothing to continue (--set loading.duration=... to extend the run)");
  // Each output interval is one advance() call of int steps.
  if (std::min(static_cast<double>(plan.total - rve.steps()), every / dt + 1.0) + 1.0 >
      static_cast<double>(std::numeric_limits<int>::max()))
    scene.fail("output.every", "spans " + scene::number_text(std::round(every / dt)) +
                                   " DEM steps of loading.dt, more than " +
                                   std::to_string(std::numeric_limits<int>::max() - 1) +
                                   " per output; use a shorter interval");
  return plan;
}

void read_earlier_output(const fs::path& dir, const Rve& rve, bool vtk, bool own_directory, const std::string& restart,
                         Continuation& cont) {
  const std::string t_ckpt = rve_csv_number(rve.time());
  const std::string t_last = cont.record.last_row_time >= 0 ? rve_csv_number(cont.record.last_row_time) : "";
  const double t_ckpt_row = std::stod(t_ckpt);  // what a row at the checkpoint reads back as
  const fs::path file = dir / "stress.csv";
  if (fs::exists(file)) {
    std::istringstream in(read_text(file));
    std::string line, last_kept_t;
    if (!std::getline(in, line) || line != kRveStressHeader)
      throw InputError("'" + file.string() + "' does not start with the stress.csv header of talus rve, so it does not "
                       "belong to the run of --restart '" + restart + "'; continue into a new directory with --out");
    cont.csv_kept = line + "\n";
    while (std::getline(in, line)) {
      if (in.eof()) break;  // no newline: a row cut short by a kill, necessarily after the checkpoint
      const std::string t = line.substr(0, line.find(','));
      double value = 0.0;
      try {
        value = std::stod(t);
      } catch (const std::exception&) {
        throw InputError("'" + file.string() + "' has a row without a time: '" + line + "' (continuing --restart '" +
                         restart + "')");
      }
      if (value > t_ckpt_row) break;  // rows are in time order
      cont.csv_kept += line + "\n";
      last_kept_t = t;
    }
    if (last_kept_t != t_last && (own_directory || !last_kept_t.empty()))
      throw InputError("'" + file.string() + "' does not belong to the run of '" + restart +
                       "' (its last row up to the checkpoint time " + t_ckpt + " s is " +
                       (last_kept_t.empty() ? std::string("none") : "t = " + last_kept_t + " s") + ", the run's is " +
                       (t_last.empty() ? std::string("none") : "t = " + t_last + " s") +
                       "); continue into a new directory with --out");
  } else if (!t_last.empty()) {
    if (own_directory)
      throw InputError("'" + file.string() + "' is missing, but the run of '" + restart + "' wrote rows up to t = " +
                       t_last + " s there: continue into a new directory with --out (its stress.csv then starts at "
                       "the checkpoint)");
    std::cerr << "talus rve: " << file.string() << " starts at the checkpoint (t = " << t_ckpt
              << " s); the rows before it are in the directory of " << restart << "\n";
  }
  if (!vtk) return;
  auto keep = [&](const fs::path& pvd, dem::io::RveVtkWriter::Entries& kept) {
    if (!fs::exists(pvd)) return;
    for (auto& e : dem::io::RveVtkWriter::read_collection(pvd.string())) {
      if (e.first <= rve.time()) kept.push_back(std::move(e));
      else cont.dropped_files.push_back(dir / e.second);
    }
  };
  keep(dir / "rve.pvd", cont.particle_files);
  keep(dir / "box.pvd", cont.box_files);
  if (cont.particle_files.size() != cont.box_files.size()) {
    cont.particle_files.clear(), cont.box_files.clear();  // inconsistent pair: start both afresh
  }
}

}  // namespace talus::app
