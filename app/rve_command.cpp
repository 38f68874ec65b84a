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
#include "dem/io/rve_hdf5.hpp"
#include "dem/io/rve_vtk.hpp"
#include "dem/packing.hpp"
#include "dem/rve.hpp"
#include "scene/scene.hpp"

namespace talus::app {

using scene::Kind;

const scene::Schema& rve_schema() {
  static const scene::Schema schema = [] {
    scene::Schema s("RVE scenes (`talus rve`)");
    // packing
    s.add({.path = "packing.type", .kind = Kind::string, .help = "initial packing: FCC lattice or random polydisperse",
           .default_value = "\"fcc\"", .choices = {"fcc", "random"}});
    s.add({.path = "packing.box", .kind = Kind::real, .unit = "m", .help = "side of the initial cubic box",
           .default_value = "2.0", .min = 0.0, .min_exclusive = true});
    s.add({.path = "packing.cells", .kind = Kind::integer, .help = "fcc: unit cells per side (4 spheres each)",
           .default_value = "6", .min = 1, .max = 100});
    s.add({.path = "packing.diameter", .kind = Kind::real, .unit = "m", .help = "fcc: sphere diameter",
           .default_value = "0.2", .min = 0.0, .min_exclusive = true});
    s.add({.path = "packing.count", .kind = Kind::integer, .help = "random: number of spheres",
           .default_value = "463", .min = 1, .max = 10000000});
    s.add({.path = "packing.diameter_min", .kind = Kind::real, .unit = "m",
           .help = "random: smallest diameter (uniform in [min, max])", .default_value = "0.19", .min = 0.0,
           .min_exclusive = true});
    s.add({.path = "packing.diameter_max", .kind = Kind::real, .unit = "m", .help = "random: largest diameter",
           .default_value = "0.28", .min = 0.0, .min_exclusive = true});
    s.add({.path = "packing.seed", .kind = Kind::integer, .help = "random: generator seed (same seed, same packing)",
           .default_value = "1", .min = 0});
    // material
    s.add({.path = "material.density", .kind = Kind::real, .unit = "kg/m3", .help = "solid density of the spheres",
           .default_value = "2650.0", .min = 0.0, .min_exclusive = true});
    // contact law (paper Eqs. 10-17)
    s.add({.path = "contact.normal", .kind = Kind::string,
           .help = "normal law: hertz f_n = kn d^1.5 (paper), linear f_n = kn d", .default_value = "\"hertz\"",
           .choices = {"hertz", "linear"}});
    s.add({.path = "contact.kn", .kind = Kind::real, .unit = "N/m^1.5 (hertz), N/m (linear)",
           .help = "normal stiffness", .default_value = "2.0e7", .min = 0.0, .min_exclusive = true});
    s.add({.path = "contact.tangential", .kind = Kind::string,
           .help = "tangential law: incremental spring with history and Coulomb cap, or none",
           .default_value = "\"history\"", .choices = {"history", "none"}});
    s.add({.path = "contact.kt", .kind = Kind::real, .unit = "N/m", .help = "tangential stiffness",
           .default_value = "2.0e6", .min = 0.0});
    s.add({.path = "contact.friction", .kind = Kind::real, .help = "Coulomb friction coefficient mu: tangential force capped at mu f_n",
           .default_value = "0.3", .min = 0.0});
    s.add({.path = "contact.normal_damping", .kind = Kind::real, .unit = "N s/m",
           .help = "normal dashpot (0 = none)", .default_value = "0.0", .min = 0.0});
    s.add({.path = "contact.tangential_damping", .kind = Kind::real, .unit = "N s/m",
           .help = "tangential dashpot (0 = none)", .default_value = "0.0", .min = 0.0});
    // global damping (paper Eq. 14)
    s.add({.path = "damping.coefficient", .kind = Kind::real, .unit = "N s/m",
           .help = "global viscous damping c in m a + c (v - v_ref) = f", .default_value = "20.0", .min = 0.0});
    s.add({.path = "damping.reference", .kind = Kind::string,
           .help = "v_ref: mean_flow = U x (imposed flow), rest = 0 (paper's literal Eq. 14)",
           .default_value = "\"mean_flow\"", .choices = {"mean_flow", "rest"}});
    // neighbour search
    s.add({.path = "neighbour.skin", .kind = Kind::real, .unit = "m",
           .help = "Verlet skin; 0 = 0.1 x smallest diameter", .default_value = "0.0", .min = 0.0});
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

dem::RveParams rve_params(const scene::Scene& s) {
  dem::RveParams p;
  p.contact.normal = s.string("contact.normal");
  p.contact.kn = s.real("contact.kn");
  p.contact.tangential = s.string("contact.tangential");
  p.contact.kt = s.real("contact.kt");
  p.contact.friction = s.real("contact.friction");
  p.contact.normal_damping = s.real("contact.normal_damping");
  p.contact.tangential_damping = s.real("contact.tangential_damping");
  p.damping = s.real("damping.coefficient");
  p.damping_reference =
      s.string("damping.reference") == "rest" ? dem::DampingReference::rest : dem::DampingReference::mean_flow;
  p.skin = s.real("neighbour.skin");
  return p;
}

// Generator errors (overlapping spheres, unplaceable packing) name the key that caused them.
dem::Packing build_packing(const scene::Scene& s) {
  const double box = s.real("packing.box"), density = s.real("material.density");
  if (s.string("packing.type") == "fcc") {
    try {
      return dem::fcc_packing(static_cast<int>(s.integer("packing.cells")), box, s.real("packing.diameter"), density);
    } catch (const std::invalid_argument& e) {
      s.fail("packing.diameter", e.what());
    }
  }
  const double d_min = s.real("packing.diameter_min"), d_max = s.real("packing.diameter_max");
  if (d_min > d_max) s.fail("packing.diameter_max", "is smaller than packing.diameter_min");
  try {
    return dem::random_packing(static_cast<std::size_t>(s.integer("packing.count")), box, d_min, d_max, density,
                               static_cast<std::uint64_t>(s.integer("packing.seed")));
  } catch (const std::invalid_argument& e) {
    s.fail("packing.count", e.what());
  }
}

Mat3 velocity_gradient(const scene::Scene& s) {
  const scene::Matrix3 m = s.matrix3("loading.velocity_gradient");
  Mat3 G;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) G(i, j) = m[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
  return G;
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.15g", v);
  return buf;
}

std::string json_number(double v) { return std::isfinite(v) ? number(v) : "null"; }

std::string json_matrix(const Mat3& m) {
  std::string s = "[";
  for (int i = 0; i < 3; ++i) {
    s += i ? ", [" : "[";
    for (int j = 0; j < 3; ++j) s += (j ? ", " : "") + json_number(m(i, j));
    s += "]";
  }
  return s + "]";
}

std::string duration_text(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = std::lround(seconds);
  char buf[32];
  if (s >= 3600) std::snprintf(buf, sizeof buf, "%ldh%02ldm", s / 3600, (s / 60) % 60);
  else if (s >= 60) std::snprintf(buf, sizeof buf, "%ldm%02lds", s / 60, s % 60);
  else std::snprintf(buf, sizeof buf, "%lds", s);
  return buf;
}

constexpr const char* kStressHeader =
    "t,Lxx,Lyy,Lzz,Lxy,Lxz,Lyz,particles,contacts,"
    "sc_xx,sc_yy,sc_zz,sc_xy,sc_xz,sc_yz,sc_yx,sc_zx,sc_zy,"
    "sr_xx,sr_yy,sr_zz,sr_xy,sr_xz,sr_yz,kinetic_energy,"
    "pressure,porosity,coordination,scatter_xx,scatter_yy,scatter_zz,scatter_xy,scatter_xz,scatter_yz";

std::string stress_row(const Rve& rve, const StressAverage& a) {
  const Mat3& L = rve.lattice();
  const Mat3& c = a.contact;
  const Mat3& r = a.reynolds;
  const Mat3& d = a.scatter;
  const double pressure = -(c.trace() + r.trace()) / 3.0;
  const double values[] = {rve.time(), L(0, 0), L(1, 1), L(2, 2), L(0, 1), L(0, 2), L(1, 2)};
  std::string row;
  for (double v : values) row += (row.empty() ? "" : ",") + number(v);
  row += "," + std::to_string(rve.particles().size()) + "," + std::to_string(a.contacts);
  for (double v : {c(0, 0), c(1, 1), c(2, 2), c(0, 1), c(0, 2), c(1, 2), c(1, 0), c(2, 0), c(2, 1), r(0, 0), r(1, 1),
                   r(2, 2), r(0, 1), r(0, 2), r(1, 2), a.kinetic_energy, pressure, rve.porosity(), rve.coordination(),
                   d(0, 0), d(1, 1), d(2, 2), d(0, 1), d(0, 2), d(1, 2)})
    row += "," + number(v);
  return row + "\n";
}

struct RunTotals {
  std::uint64_t steps = 0;
  double dem_seconds = 0.0;
  double wall_seconds = 0.0;
  int outputs = 0;
  std::optional<StressAverage> last;
};

void write_summary(const fs::path& file, const Rve& rve, const RunTotals& run, double dt, double critical_dt,
                   const std::string& status) {
  const double n = static_cast<double>(rve.particles().size());
  const double rate = run.dem_seconds > 0 ? n * static_cast<double>(run.steps) / run.dem_seconds : 0.0;
  std::ostringstream j;
  j << "{\n"
    << "  \"status\": \"" << status << "\",\n"
    << "  \"particles\": " << rve.particles().size() << ",\n"
    << "  \"steps\": " << run.steps << ",\n"
    << "  \"outputs\": " << run.outputs << ",\n"
    << "  \"time\": " << json_number(rve.time()) << ",\n"
    << "  \"dt\": " << json_number(dt) << ",\n"
    << "  \"critical_dt\": " << json_number(critical_dt) << ",\n"
    << "  \"wall_seconds\": " << json_number(run.wall_seconds) << ",\n"
    << "  \"dem_seconds\": " << json_number(run.dem_seconds) << ",\n"
    << "  \"particle_steps_per_second\": " << json_number(rate) << ",\n"
    << "  \"memory_bytes\": " << rve.memory_bytes() << ",\n"
    << "  \"lattice\": " << json_matrix(rve.lattice()) << ",\n"
    << "  \"porosity\": " << json_number(rve.porosity()) << ",\n"
    << "  \"coordination\": " << json_number(rve.coordination()) << ",\n";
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

}  // namespace

int rve_command(const CommandArgs& args) {
  const auto t_start = Clock::now();
  // 1. Validate everything before writing anything.
  const scene::Scene scene = args.scene.empty()
                                 ? scene::Scene::parse(rve_schema(), args.scene_text, "default scene", args.sets)
                                 : scene::Scene::load(rve_schema(), args.scene, args.sets);
  const double dt = scene.real("loading.dt");
  const double duration = scene.real("loading.duration");
  const double every = scene.real("output.every");
  if (every < dt) scene.fail("output.every", "is shorter than loading.dt (" + number(dt) + " s)");
  const Mat3 G = velocity_gradient(scene);
  dem::Packing packing = build_packing(scene);
  Rve rve = [&] {
    try {
      return Rve(rve_params(scene), std::move(packing.particles), packing.lattice);
    } catch (const std::invalid_argument& e) {
      scene.fail("contact.normal", e.what());
    }
  }();
  const double critical_dt = rve.critical_time_step();
  if (!(dt <= critical_dt))
    scene.fail("loading.dt", number(dt) + " s exceeds the critical time step " + number(critical_dt) +
                                 " s of the stiffest contact (contact.kn, smallest sphere); use at most " +
                                 number(critical_dt));
  const auto total_steps = static_cast<std::uint64_t>(std::max(1.0, std::round(duration / dt)));
  // Output k ends at the step nearest to t = k * every, so rows fall on round times
  // (chunks of 2711 or 2712 steps for the seed's 0.1 s) and the last one at the duration.
  auto output_step = [&](std::uint64_t k) {
    return std::min(total_steps, std::max(k, static_cast<std::uint64_t>(std::llround(static_cast<double>(k) * every / dt))));
  };
  const std::uint64_t steps_per_output = output_step(1);
  // Each output interval is one advance() call of int steps.
  if (steps_per_output + 1 > static_cast<std::uint64_t>(std::numeric_limits<int>::max()))
    scene.fail("output.every", "spans " + std::to_string(steps_per_output) + " DEM steps of loading.dt, more than " +
                                   std::to_string(std::numeric_limits<int>::max() - 1) + " per output; use a shorter interval");

  const fs::path dir = !args.out.empty()      ? fs::path(args.out)
                       : args.scene.empty()  ? fs::path("out/default")
                                             : fs::path("out") / fs::path(args.scene).stem();

  // 2. Outputs.
  fs::create_directories(dir);
  std::ofstream(dir / "scene.toml") << "# Full scene as run by talus rve, defaults included\n" << scene.to_toml();
  std::ofstream csv(dir / "stress.csv");
  csv << kStressHeader << "\n" << std::flush;
  const bool vtk = scene.boolean("output.vtk");
  dem::io::RveVtkWriter vtk_writer(dir.string());
  if (vtk) vtk_writer.write(rve);  // t = 0: the initial packing

  const std::size_t n = rve.particles().size();
  std::cerr << "talus rve: " << n << " particles, " << total_steps << " steps of " << number(dt)
            << " s (critical " << number(critical_dt) << " s), output every " << steps_per_output << " steps (" << number(every) << " s) -> "
            << dir.string() << "\n";

  // 3. Time loop: one advance() per output interval.
  RunTotals run;
  auto last_progress = Clock::now();
  const auto t_loop = Clock::now();
  while (run.steps < total_steps) {
    const auto chunk = static_cast<int>(output_step(static_cast<std::uint64_t>(run.outputs) + 1) - run.steps);
    const auto t0 = Clock::now();
    StressAverage avg;
    try {
      avg = rve.advance(G, dt, chunk);
    } catch (const dem::RveError& e) {
      run.dem_seconds += seconds_since(t0);
      run.steps = rve.steps();
      run.wall_seconds = seconds_since(t_loop);
      const fs::path ckpt = dir / "checkpoint.h5";
      dem::io::save_rve(ckpt.string(), rve);
      write_summary(dir / "summary.json", rve, run, dt, critical_dt, "failed");
      std::cerr << "talus rve: stopped at t = " << number(rve.time()) << " s (step " << rve.steps()
                << "): " << e.what() << "\n"
                << "talus rve: last good state written to " << ckpt.string() << "; results so far in "
                << dir.string() << "\n";
      return 3;
    }
    run.dem_seconds += seconds_since(t0);
    run.steps += static_cast<std::uint64_t>(chunk);
    run.last = avg;
    ++run.outputs;
    csv << stress_row(rve, avg) << std::flush;
    if (vtk) vtk_writer.write(rve);

    if (seconds_since(last_progress) >= 2.0 || run.steps == total_steps) {
      last_progress = Clock::now();
      const double rate = static_cast<double>(n) * static_cast<double>(run.steps) / run.dem_seconds;
      const double elapsed = seconds_since(t_loop);
      const double eta = elapsed / static_cast<double>(run.steps) * static_cast<double>(total_steps - run.steps);
      char line[200];
      std::snprintf(line, sizeof line, "talus rve: step %llu/%llu (%.1f%%)  t = %.4g s  %.3g particle-steps/s  ETA %s\n",
                    static_cast<unsigned long long>(run.steps), static_cast<unsigned long long>(total_steps),
                    100.0 * static_cast<double>(run.steps) / static_cast<double>(total_steps), rve.time(), rate,
                    duration_text(eta).c_str());
      std::cerr << line;
    }
  }
  run.wall_seconds = seconds_since(t_loop);
  write_summary(dir / "summary.json", rve, run, dt, critical_dt, "completed");
  std::cout << "talus rve: " << run.steps << " steps of " << n << " particles in " << number(run.wall_seconds)
            << " s (" << number(seconds_since(t_start)) << " s in all)\n"
            << "talus rve: results written to " << dir.string() << "/ (stress.csv, summary.json, scene.toml"
            << (vtk ? ", rve.pvd + box.pvd for ParaView" : "") << ")\n";
  return 0;
}

}  // namespace talus::app
