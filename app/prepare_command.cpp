// `talus prepare SCENE.toml [--set key=value]... [--out FILE]`: the packing
// every dem_rve material's points start from, prepared and written to its
// packing file (coupling/rve_preparation.hpp). Every material is validated
// before the first one is prepared; each file is written whole or not at all.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <vector>

#include "app/commands.hpp"
#include "app/duration_text.hpp"
#include "app/output_directory.hpp"
#include "app/rve_memory.hpp"
#include "coupling/io/prepared_packing_hdf5.hpp"
#include "coupling/preparation_keys.hpp"
#include "coupling/rve_keys.hpp"
#include "coupling/rve_preparation.hpp"
#include "mpm/build_solver.hpp"
#include "scene/number_text.hpp"
#include "scene/scene.hpp"

namespace talus::app {

namespace {

namespace fs = std::filesystem;

// One material's preparation, validated.
struct Job {
  coupling::RveMaterial material;
  dem::Packing loose;
  dem::RveParams params;
  coupling::PreparationSettings settings;
  double dt = 0.0;
};

Job validated_job(const scene::Scene& scene, coupling::RveMaterial material) {
  const std::string at = material.prefix;  // a copy: `material` moves into the job
  Job job{std::move(material), coupling::read_packing(scene, at), coupling::read_rve_params(scene, at),
          coupling::read_preparation(scene, at), 0.0};
  try {
    job.dt = coupling::preparation_time_step(job.loose, job.params, job.settings);
  } catch (const coupling::PreparationError& e) {
    scene.fail(at + e.key, e.what());
  } catch (const std::invalid_argument& e) {
    scene.fail(at + "contact.normal", e.what());
  } catch (const dem::RveError& e) {
    scene.fail(at + "packing.box", e.what());
  }
  return job;
}

// "wall 12s, ETA <= 3m05s": the wall time so far and, from the DEM time the progress
// line reports ("... t = 0.0123 s ..."), the most left until preparation.max_time.
std::string progress_note(const std::string& line, double max_time, std::chrono::steady_clock::time_point t0) {
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::string note = "wall " + duration_text(wall);
  const std::size_t at = line.find(" t = ");
  const double t = at == std::string::npos ? 0.0 : std::strtod(line.c_str() + at + 5, nullptr);
  if (t > 0 && t < max_time) note += ", ETA <= " + duration_text(wall / t * (max_time - t));
  return note;
}

void print_figures(const Job& job, const coupling::PreparedPacking& p, double seconds) {
  std::printf("talus prepare: %s: %zu spheres in %.3g s of wall time -> %s\n", job.material.name.c_str(),
              p.state.particles.size(), seconds, job.material.packing_file.c_str());
  std::printf("  pressure %.6g Pa (p0 %.6g Pa)  porosity %.4f  coordination %.3f  unbalanced ratio %.3g\n",
              p.pressure, job.settings.pressure, p.porosity, p.coordination, p.unbalanced_ratio);
  std::printf("  constrained modulus M %.4g Pa  (wave speed sqrt(M / rho) %.4g m/s at bulk density %.4g kg/m3)"
              "  DEM step %.4g s\n",
              p.constrained_modulus, std::sqrt(p.constrained_modulus / p.bulk_density()), p.bulk_density(), p.dt);
}

}  // namespace

int prepare_scene(const scene::Scene& scene, const std::string& scene_stem, const std::string& out) {
  mpm::check_scene_before_materials(scene);  // the scene as talus run validates it (bodies, names, gate)
  std::vector<coupling::RveMaterial> materials = coupling::rve_materials(scene, scene_stem);
  if (materials.empty()) scene.fail("materials", "has no material of type dem_rve: nothing to prepare");
  if (!out.empty()) {
    if (materials.size() > 1)
      throw scene::SceneError("--out names one file, but the scene has " + std::to_string(materials.size()) +
                              " dem_rve materials; set materials.N.rve.packing_file for each instead");
    materials.front().packing_file = out;
  }
  // Before any sphere is placed: what fits in memory, and where the files go.
  for (const auto& m : materials) {
    check_rves_fit(scene, m.prefix, 1, "the preparation of material '" + m.name + "'");
    check_file_writable(m.packing_file, "the packing file of material '" + m.name + "' (" + m.prefix +
                                            "packing_file" + (out.empty() ? "" : ", --out") + ")");
  }
  std::vector<Job> jobs;
  for (auto& m : materials) jobs.push_back(validated_job(scene, std::move(m)));

  for (Job& job : jobs) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::string name = job.material.name;
    const double spheres = static_cast<double>(job.loose.particles.size());
    const double budget_steps = job.settings.max_time / job.dt;  // the most DEM steps it may take
    std::cerr << "talus prepare: " << name << ": " << spheres << " spheres, DEM step " << job.dt << " s, to p0 = "
              << job.settings.pressure << " Pa; at most " << scene::number_text(budget_steps, 4)
              << " steps (preparation.max_time = " << scene::number_text(job.settings.max_time) << " s) = "
              << scene::number_text(budget_steps * spheres, 4) << " particle-steps\n";
    coupling::PreparedPacking packing;
    try {
      packing = coupling::prepare_packing(std::move(job.loose), job.params, job.settings, [&](const std::string& line) {
        std::cerr << "talus prepare: " << name << ": " << line << "  " << progress_note(line, job.settings.max_time, t0)
                  << "\n";
      });
    } catch (const coupling::PreparationError& e) {
      std::cerr << "talus prepare: " << name << ": " << job.material.prefix << e.key << ": " << e.what()
                << "\ntalus prepare: nothing written for " << name << " (raise " << job.material.prefix << e.key
                << ", or relax " << job.material.prefix << "preparation.unbalanced_ratio)\n";
      return 3;
    } catch (const dem::RveError& e) {
      std::cerr << "talus prepare: " << name << ": the DEM stopped: " << e.what() << "\ntalus prepare: nothing written for "
                << name << "\n";
      return 3;
    }
    packing.keys = coupling::packing_keys(scene, job.material.prefix);
    const fs::path file(job.material.packing_file);
    if (file.has_parent_path()) fs::create_directories(file.parent_path());
    try {
      coupling::io::write_prepared_packing(file.string(), packing);
    } catch (const std::exception&) {
      std::error_code ec;
      fs::remove(file.string() + ".tmp", ec);  // a half-written file would block nothing, but is litter
      throw;
    }
    print_figures(job, packing, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return 0;
}

int prepare_command(const CommandArgs& args) {
  const scene::Scene scene = args.scene.empty()
                                 ? scene::Scene::parse(run_schema(), args.scene_text, "default scene", args.sets)
                                 : scene::Scene::load(run_schema(), args.scene, args.sets);
  return prepare_scene(scene, scene_stem(args), args.out);
}

}  // namespace talus::app
