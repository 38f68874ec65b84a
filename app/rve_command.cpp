// `talus rve SCENE.toml [--out DIR] [--set key=value]...`: one periodic DEM RVE
// alone under a fixed velocity gradient. The scene is validated completely
// (keys, packing, time step) before the output directory is created.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "app/commands.hpp"
#include "app/continue_command.hpp"
#include "app/duration_text.hpp"
#include "app/interrupt.hpp"
#include "app/json_text.hpp"
#include "app/output_directory.hpp"
#include "app/rve_continuation.hpp"
#include "app/rve_memory.hpp"
#include "app/rve_scene.hpp"
#include "app/rve_stress_csv.hpp"
#include "coupling/rve_effects.hpp"
#include "coupling/rve_keys.hpp"
#include "dem/contact_cutoff.hpp"
#include "dem/io/rve_hdf5.hpp"
#include "dem/io/rve_vtk.hpp"
#include "dem/packing.hpp"
#include "dem/rve.hpp"
#include "scene/budget.hpp"
#include "scene/number_text.hpp"
#include "scene/scene.hpp"

namespace talus::app {

using scene::Kind;

const scene::Schema& rve_schema() {
  static const scene::Schema schema = [] {
    scene::Schema s("RVE scenes (`talus rve`)");
    // packing
    coupling::add_rve_keys(s, {});
    s.add({.path = "packing_file", .kind = Kind::string,
           .help = "prepared packing (talus prepare, or the cache out/<scene>/packing_<material>.h5 of talus run) to "
                   "start from instead of packing.*: the keys it was prepared with (packing.*, material.density, "
                   "contact.*, damping.*, neighbour.skin) become this scene's, a scene that sets one otherwise is "
                   "refused, and its grains start as prepared (at rest relative to the imposed flow, as in a "
                   "dem_rve material point)",
           .default_value = "\"\""});
    // loading
    s.add({.path = "loading.velocity_gradient", .kind = Kind::matrix3, .unit = "1/s",
           .help = "imposed lab-frame velocity gradient, row i holds dv_i/dx_j",
           .default_value = "[[0.0, 0.0, 0.5], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]"});
    s.add({.path = "loading.duration", .kind = Kind::real, .unit = "s", .help = "simulated time",
           .default_value = "20.0", .min = 0.0, .min_exclusive = true});
    s.add({.path = "loading.dt", .kind = Kind::real, .unit = "s",
           .help = "DEM time step (checked against the critical step at start)", .default_value = "3.688e-5",
           .min = 0.0, .min_exclusive = true});
    // output
    s.add({.path = "output.every", .kind = Kind::real, .unit = "s",
           .help = "output interval: one stress.csv row (averaged over the interval) and one .vtu",
           .default_value = "0.1", .min = 0.0, .min_exclusive = true});
    s.add({.path = "output.vtk", .kind = Kind::boolean, .help = "write ParaView files (rve.pvd, box.pvd, .vtu)",
           .default_value = "true"});
    s.add({.path = "output.checkpoint_every", .kind = Kind::real, .unit = "s",
           .help = "simulated time between checkpoints DIR/checkpoint.h5, taken at the first output at or after each "
                   "multiple (0 = only at the end and when the run stops on trouble); continue a run with "
                   "talus rve SCENE --restart DIR/checkpoint.h5",
           .default_value = "1.0", .min = 0.0});
    return s;
  }();
  return schema;
}

namespace {

namespace fs = std::filesystem;
using dem::Mat3;
using dem::Rve;
using dem::StressAverage;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct RunTotals {
  std::uint64_t steps = 0;  // DEM steps of this invocation (a restart counts from the checkpoint)
  double dem_seconds = 0.0;
  double output_seconds = 0.0;  // stress.csv rows, ParaView files, checkpoints
  double wall_seconds = 0.0;
  int outputs = 0;          // stress.csv rows of this invocation
  std::optional<StressAverage> last;
  double largest_flow_step = 0.0;  // m, largest |v - U x| dt of this invocation (high-rate guard margin)
  std::string restarted_from;   // --restart FILE, "" for a run from the start
  double checkpoint_time = -1;  // simulated time of the last checkpoint written, s (< 0: none)
};

// The energy balance since the run started (dem::EnergyLedger, J): work of the imposed
// deformation = change of kinetic and stored energy + what friction, dashpots and the
// global damping dissipated; the residual closes it (round-off and O(dt^2)).
std::string energy_json(const dem::EnergyLedger& e) {
  return "  \"energy\": {\"imposed_work\": " + json_number(e.imposed_work) + ", \"kinetic_change\": " +
         json_number(e.kinetic - e.kinetic0) + ", \"stored_change\": " + json_number(e.stored - e.stored0) +
         ", \"friction\": " + json_number(e.friction) + ", \"dashpot\": " + json_number(e.dashpot) +
         ", \"damping\": " + json_number(e.damping) + ", \"rolling\": " + json_number(e.rolling) +
         ", \"residual\": " + json_number(e.residual()) +
         ", \"unit\": \"J\"},\n";
}

void write_summary(const fs::path& file, const Rve& rve, const RunTotals& run, double dt, double critical_dt,
                   const std::string& status) {
  const double n = static_cast<double>(rve.particles().size());
  const double rate = run.dem_seconds > 0 ? n * static_cast<double>(run.steps) / run.dem_seconds : 0.0;
  std::ostringstream j;
  j << "{\n"
    << "  \"status\": " << json_string(status) << ",\n"
    << "  \"particles\": " << rve.particles().size() << ",\n"
    << "  \"steps\": " << rve.steps() << ",\n"
    << "  \"steps_this_run\": " << run.steps << ",\n"
    << "  \"outputs_this_run\": " << run.outputs << ",\n"
    << "  \"time\": " << json_number(rve.time()) << ",\n"
    << "  \"dt\": " << json_number(dt) << ",\n"
    << "  \"critical_dt\": " << json_number(critical_dt) << ",\n"
    << "  \"wall_seconds\": " << json_number(run.wall_seconds) << ",\n"
    << "  \"dem_seconds\": " << json_number(run.dem_seconds) << ",\n"
    << "  \"effects\": " << coupling::json_name_list(coupling::rve_effects_in_force(rve.params())) << ",\n"
    << "  \"phase_seconds\": {\"rve_stepping\": " << json_number(run.dem_seconds)
    << ", \"neighbour_search\": " << json_number(rve.neighbour_seconds()) << ", \"output\": "
    << json_number(run.output_seconds) << "},\n"
    << "  \"phase_note\": \"wall seconds of this invocation; rve_stepping (Rve::advance) includes neighbour_search\",\n"
    << "  \"particle_steps_per_second\": " << json_number(rate) << ",\n"
    << "  \"memory_bytes\": " << rve.memory_bytes() << ",\n"
    << "  \"lattice\": " << json_matrix(rve.lattice()) << ",\n"
    << "  \"deformation_gradient\": " << json_matrix(rve.deformation_gradient()) << ",\n"
    << "  \"rebases\": " << rve.rebases() << ",\n"
    << "  \"porosity\": " << json_number(rve.porosity()) << ",\n"
    << "  \"coordination\": " << json_number(rve.coordination()) << ",\n";
  double r_min = std::numeric_limits<double>::infinity();
  for (double r : rve.particles().radius) r_min = std::min(r_min, r);
  j << "  \"largest_flow_step\": " << json_number(run.largest_flow_step) << ",\n"
    << "  \"largest_flow_step_over_r_min\": " << json_number(run.largest_flow_step / r_min) << ",\n"
    << energy_json(rve.energy())
    << "  \"flow_step_limit_over_r_min\": " << json_number(Rve::flow_step_limit) << ",\n";
  if (!run.restarted_from.empty()) j << "  \"restarted_from\": " << json_string(run.restarted_from) << ",\n";
  if (run.checkpoint_time >= 0) j << "  \"checkpoint_time\": " << json_number(run.checkpoint_time) << ",\n";
  if (run.last) {
    const StressAverage& a = *run.last;
    j << "  \"contacts\": " << a.contacts << ",\n"
      << "  \"final_contact_stress\": " << json_matrix(a.contact) << ",\n"
      << "  \"final_reynolds_stress\": " << json_matrix(a.reynolds) << ",\n"
      << "  \"final_pressure\": " << json_number(-(a.contact.trace() + a.reynolds.trace()) / 3.0) << ",\n"
      << "  \"final_kinetic_energy\": " << json_number(a.kinetic_energy) << ",\n";
  }
  j << "  \"stress_note\": \"Pa, tension positive, lab frame, averaged over the last output interval\"\n}\n";
  std::ofstream(file) << j.str();
}

// "  checkpoint t = 3 s" for the progress line ("" before the first one).
std::string checkpoint_note(double t) { return t < 0 ? "" : "  checkpoint t = " + scene::number_text(t, 4) + " s"; }

// The names talus rve writes into its output directory: an entry with one of them that
// the manifest does not list blocks --overwrite (output_directory.hpp).
const OutputFiles kRveFiles{{"scene.toml", "stress.csv", "stress.csv.tmp", "summary.json", "checkpoint.h5",
                             "checkpoint.h5.tmp", "rve.pvd", "box.pvd"},
                            {{"rve_", ".vtu"}, {"box_", ".vtu"}}};

// Refuses a packing that cannot fit in memory or whose contact cut-off r_c = 2 r_max +
// skin leaves a box thinner than 2 r_c, naming the key before anything is built.
void check_packing_fits(const scene::Scene& s) {
  const bool fcc = s.string("packing.type") == "fcc";
  const double box = s.real("packing.box");
  const double d_min = fcc ? s.real("packing.diameter") : s.real("packing.diameter_min");
  const double d_max = fcc ? s.real("packing.diameter") : s.real("packing.diameter_max");
  check_rves_fit(s, "", 1, "");
  const double skin = dem::verlet_skin(s.real("neighbour.skin"), 0.5 * d_min);
  const double skin_limit = 0.5 * box - dem::contact_cutoff(0.5 * d_max, 0.0);  // box >= 2 r_c
  if (skin_limit <= 0)
    s.fail(fcc ? "packing.diameter" : "packing.diameter_max",
           "spheres of " + scene::number_text(d_max) + " m leave no room for a contact cut-off in a box of " +
               scene::number_text(box) + " m (packing.box must exceed 2 diameters)");
  if (skin > skin_limit)
    s.fail("neighbour.skin", scene::number_text(skin) + " m makes the contact cut-off r_c = d_max + skin wider than " +
                                 "half the box (packing.box = " + scene::number_text(box) +
                                 " m): use at most " + scene::upper_limit_text(skin_limit) + " m");
}

// A fresh RVE: the prepared packing as it is, or the scene's packing (validated to fit
// first) at rest in the lab.
Rve fresh_rve(const RveScene& rs) {
  const scene::Scene& scene = rs.scene;
  if (rs.prepared) {
    try {
      return Rve::restore(run_params(scene), rs.prepared->state);
    } catch (const std::invalid_argument& e) {
      scene.fail("packing_file", e.what());
    }
  }
  check_packing_fits(scene);
  dem::Packing packing = coupling::read_packing(scene, "");
  try {
    Rve rve(run_params(scene), std::move(packing.particles), packing.lattice);
    rve.set_at_rest_in_lab(velocity_gradient(scene));  // the packing starts at rest in the lab (the state is c = v − G x)
    return rve;
  } catch (const std::invalid_argument& e) {
    scene.fail("contact.normal", e.what());
  }
}

// The directory with scene.toml and stress.csv: the rows kept of a restart, or the header.
void start_files(const fs::path& dir, const scene::Scene& scene, const Rve& rve, const std::string& restart,
                 const std::string& csv_kept) {
  fs::create_directories(dir);
  {
    std::ofstream toml(dir / "scene.toml");
    toml << "# Full scene as run by talus rve, defaults included\n";
    if (!restart.empty()) toml << "# continued from " << restart << " at t = " << rve_csv_number(rve.time()) << " s\n";
    toml << scene.to_toml();
  }
  if (!restart.empty() && !csv_kept.empty()) {
    const fs::path tmp = dir / "stress.csv.tmp";
    std::ofstream(tmp) << csv_kept;
    fs::rename(tmp, dir / "stress.csv");
  } else {
    std::ofstream(dir / "stress.csv") << kRveStressHeader << "\n";
  }
}

std::string progress_line(const Rve& rve, const RunTotals& run, std::uint64_t total, double elapsed) {
  const double rate = static_cast<double>(rve.particles().size()) * static_cast<double>(run.steps) / run.dem_seconds;
  const double eta = elapsed / static_cast<double>(run.steps) * static_cast<double>(total - rve.steps());
  char line[240];
  std::snprintf(line, sizeof line, "talus rve: step %llu/%llu (%.1f%%)  t = %.4g s  %.3g particle-steps/s  ETA %s%s\n",
                static_cast<unsigned long long>(rve.steps()), static_cast<unsigned long long>(total),
                100.0 * static_cast<double>(rve.steps()) / static_cast<double>(total), rve.time(), rate,
                duration_text(eta).c_str(), checkpoint_note(run.checkpoint_time).c_str());
  return line;
}

// 1. Everything a run needs, validated before anything is written.
struct RvePlan {
  RveScene rs;
  Continuation cont;
  Rve rve;
  Mat3 G;
  double dt, duration, every, checkpoint_every, critical_dt;
  Schedule schedule;
  fs::path dir;
  bool vtk;
};

RvePlan plan_run(const CommandArgs& args) {
  const bool restart = !args.restart.empty();
  RveScene rs = load_rve_scene(args);
  const scene::Scene& scene = rs.scene;
  const double dt = scene.real("loading.dt");
  const double every = scene.real("output.every");
  if (every < dt) scene.fail("output.every", "is shorter than loading.dt (" + scene::number_text(dt) + " s)");
  Continuation cont;
  Rve rve = restart ? restored_rve(rs, args.restart, cont) : fresh_rve(rs);
  const double critical_dt = rve.critical_time_step();
  if (!(dt <= critical_dt))
    scene.fail("loading.dt", scene::number_text(dt) + " s exceeds the critical time step " +
                                 scene::number_text(critical_dt) +
                                 " s of the stiffest contact (contact.kn, smallest sphere); use at most " +
                                 scene::upper_limit_text(critical_dt));
  const Schedule schedule = plan_schedule(scene, rve, cont, args.restart, critical_dt);
  const fs::path checkpoint_dir = restart ? fs::absolute(fs::path(args.restart)).parent_path() : fs::path();
  const fs::path dir = !args.out.empty()     ? fs::path(args.out)
                       : restart             ? checkpoint_dir
                       : args.scene.empty()  ? fs::path("out/default")
                                             : fs::path("out") / fs::path(args.scene).stem();
  const bool vtk = scene.boolean("output.vtk");
  if (restart) {
    std::error_code ec;
    const bool own = fs::equivalent(dir, checkpoint_dir, ec);
    read_earlier_output(dir, rve, vtk, own, args.restart, cont);
  } else {
    check_fresh_output(dir, kRveFiles, args.overwrite);
  }
  const Mat3 G = velocity_gradient(scene);
  const double duration = scene.real("loading.duration"), checkpoint_every = scene.real("output.checkpoint_every");
  return RvePlan{std::move(rs), std::move(cont), std::move(rve), G, dt, duration, every, checkpoint_every,
                 critical_dt, schedule, dir, vtk};
}

// 2. and 3. The outputs and the time loop: one advance() per output interval;
// SIGINT/SIGTERM cancel the current one (rolled back) and checkpoint the last output.
class RveLoop {
 public:
  RveLoop(RvePlan& p, const CommandArgs& args) : p_(p), args_(args), vtk_writer_(p.dir.string()) {
    run_.restarted_from = args.restart;
    record_ = p.cont.record;
    record_.scene_toml = p.rs.scene.to_toml();
    ckpt_file_ = p.dir / "checkpoint.h5";
  }

  void open_outputs() {
    if (args_.restart.empty() && args_.overwrite) remove_owned(p_.dir, kRveFiles);
    manifest_.emplace(p_.dir, kRveFiles);
    start_files(p_.dir, p_.rs.scene, p_.rve, args_.restart, p_.cont.csv_kept);
    manifest_->record();
    csv_.open(p_.dir / "stress.csv", std::ios::app);
    if (!p_.vtk) return;
    for (const fs::path& f : p_.cont.dropped_files) fs::remove(f);
    const bool at_checkpoint = !p_.cont.particle_files.empty() && p_.cont.particle_files.back().first == p_.rve.time();
    vtk_writer_.resume(std::move(p_.cont.particle_files), std::move(p_.cont.box_files));
    if (!at_checkpoint) vtk_writer_.write(p_.rve);  // the starting state: t = 0 or the checkpoint
  }

  void print_plan() const {
    const Rve& rve = p_.rve;
    const std::size_t n = rve.particles().size();
    if (!args_.restart.empty())
      std::cerr << "talus rve: continuing " << args_.restart << " from t = " << scene::number_text(rve.time())
                << " s (step " << rve.steps() << ")\n";
    std::cerr << "talus rve: " << n << " particles, " << p_.schedule.total << " steps of " << scene::number_text(p_.dt)
              << " s (critical " << scene::number_text(p_.critical_dt) << " s), "
              << scene::number_text(static_cast<double>(n) * static_cast<double>(p_.schedule.total - rve.steps()), 4)
              << " particle-steps, about " << scene::bytes_text(static_cast<double>(rve.memory_bytes()))
              << " of memory, output every " << scene::number_text(std::round(p_.every / p_.dt)) << " steps ("
              << scene::number_text(p_.every) << " s), checkpoint "
              << (p_.checkpoint_every > 0 ? "every " + scene::number_text(p_.checkpoint_every) + " s"
                                          : std::string("at the end"))
              << " -> " << p_.dir.string() << "\n";
  }

  // Returns the exit code.
  int run() {
    const InterruptGuard interrupts;
    const Schedule& plan = p_.schedule;
    Rve& rve = p_.rve;
    std::uint64_t next_output = plan.first_after(p_.every, rve.steps());
    std::uint64_t next_checkpoint = p_.checkpoint_every > 0 ? plan.first_after(p_.checkpoint_every, rve.steps()) : 0;
    auto last_progress = Clock::now();
    t_loop_ = Clock::now();
    while (rve.steps() < plan.total) {
      const auto chunk = static_cast<int>(std::min(plan.total, plan.step_of(next_output, p_.every)) - rve.steps());
      const auto t0 = Clock::now();
      StressAverage avg;
      try {
        avg = rve.advance(p_.G, p_.dt, chunk);
      } catch (const dem::RveError& e) {
        run_.dem_seconds += seconds_since(t0);
        return failed(e);
      } catch (const dem::RveCancelled&) {  // the interval is rolled back: the last output is the last good state
        run_.dem_seconds += seconds_since(t0);
        return interrupted(InterruptGuard::signal_received());
      }
      run_.dem_seconds += seconds_since(t0);
      const auto t_out = Clock::now();
      output(avg, chunk, next_output);
      run_.output_seconds += seconds_since(t_out);
      next_output = plan.first_after(p_.every, rve.steps());
      if (const int signal = InterruptGuard::signal_received(); signal != 0 && rve.steps() < plan.total)
        return interrupted(signal);
      if (p_.checkpoint_every > 0 && rve.steps() >= plan.step_of(next_checkpoint, p_.checkpoint_every)) {
        if (rve.steps() < plan.total) write_checkpoint();  // the end writes its own
        next_checkpoint = plan.first_after(p_.checkpoint_every, rve.steps());
      }
      if (seconds_since(last_progress) >= 2.0 || rve.steps() == plan.total) {
        last_progress = Clock::now();
        std::cerr << progress_line(rve, run_, plan.total, seconds_since(t_loop_));
      }
    }
    write_checkpoint();
    run_.wall_seconds = seconds_since(t_loop_);
    write_summary("completed");
    return 0;
  }

  const RunTotals& totals() const { return run_; }
  const fs::path& checkpoint_file() const { return ckpt_file_; }

 private:
  void write_checkpoint() {
    const auto t_out = Clock::now();
    dem::io::write_rve_checkpoint(ckpt_file_.string(), p_.rve.params(), p_.rve.state(), record_);
    run_.checkpoint_time = p_.rve.time();
    manifest_->record();
    run_.output_seconds += seconds_since(t_out);
  }
  void write_summary(const std::string& status) {
    talus::app::write_summary(p_.dir / "summary.json", p_.rve, run_, p_.dt, p_.critical_dt, status);
    manifest_->record();
  }

  // One stress.csv row (and .vtu) for the interval that just ended.
  void output(const StressAverage& avg, int chunk, std::uint64_t output_index) {
    const Rve& rve = p_.rve;
    run_.steps += static_cast<std::uint64_t>(chunk);
    run_.last = avg;
    run_.largest_flow_step = std::max(run_.largest_flow_step, avg.largest_flow_step);
    ++run_.outputs;
    ++record_.outputs;
    record_.last_row_time = rve.time();
    record_.scheduled_time = rve.steps() == p_.schedule.total
                                 ? p_.duration
                                 : p_.schedule.time0 + static_cast<double>(output_index) * p_.every;
    csv_ << rve_stress_row(rve.time(), rve, avg) << std::flush;
    if (p_.vtk) vtk_writer_.write(rve);
  }

  // advance() left the RVE at the start of this interval: the last good state.
  int failed(const dem::RveError& e) {
    run_.wall_seconds = seconds_since(t_loop_);
    write_checkpoint();
    write_summary("failed");
    std::cerr << "talus rve: stopped at t = " << scene::number_text(p_.rve.time()) << " s (step " << p_.rve.steps()
              << "): " << e.what() << "\n"
              << "talus rve: last good state written to " << ckpt_file_.string() << "; results so far in "
              << p_.dir.string() << "\n";
    return 3;
  }

  int interrupted(int signal) {
    run_.wall_seconds = seconds_since(t_loop_);
    write_checkpoint();
    write_summary("interrupted");
    std::cerr << "talus rve: interrupted by " << InterruptGuard::name(signal) << " at t = "
              << scene::number_text(p_.rve.time()) << " s (step " << p_.rve.steps() << "); state written to "
              << ckpt_file_.string() << "\ntalus rve: continue with "
              << continue_command("rve", args_, p_.dir.string(), ckpt_file_.string()) << "\n";
    return InterruptGuard::exit_code(signal);
  }

  RvePlan& p_;
  const CommandArgs& args_;
  std::ofstream csv_;
  dem::io::RveVtkWriter vtk_writer_;
  RunTotals run_;
  dem::io::RveRunRecord record_;
  fs::path ckpt_file_;
  std::optional<OutputManifest> manifest_;  // what this run wrote into p_.dir
  Clock::time_point t_loop_;
};

}  // namespace

int rve_command(const CommandArgs& args) {
  const auto t_start = Clock::now();
  RvePlan plan = plan_run(args);
  RveLoop loop(plan, args);
  loop.open_outputs();
  loop.print_plan();
  if (const int code = loop.run(); code != 0) return code;
  const RunTotals& run = loop.totals();
  std::cout << "talus rve: " << run.steps << " steps of " << plan.rve.particles().size() << " particles in "
            << scene::number_text(run.wall_seconds, 4) << " s (" << scene::number_text(seconds_since(t_start), 4)
            << " s in all)\n"
            << "talus rve: results written to " << plan.dir.string() << "/ (stress.csv, summary.json, scene.toml, "
            << "checkpoint.h5" << (plan.vtk ? ", rve.pvd + box.pvd for ParaView" : "") << ")\n"
            << "talus rve: continue with --restart " << loop.checkpoint_file().string()
            << " --set loading.duration=<longer>\n";
  return 0;
}

}  // namespace talus::app
