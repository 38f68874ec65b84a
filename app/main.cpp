// talus command line: `talus` (default scene), `talus rve`, `talus run`, `talus prepare`, `talus study`, `talus keys`.
#include <cstdio>
#include <exception>
#include <fstream>
#include <iostream>

#include <CLI/CLI.hpp>

#include "app/commands.hpp"
#include "app/default_scene.hpp"
#include "scene/scene.hpp"

int main(int argc, char** argv) {
  using namespace talus;
  CLI::App cli{"talus: hierarchical MPM x DEM solver for granular materials under large deformation.\n"
               "With no arguments, runs the embedded default scene."};
  cli.require_subcommand(0, 1);

  // An empty file or directory name would silently mean "the default" (or a fresh run).
  const CLI::Validator non_empty([](const std::string& s) { return s.empty() ? std::string("must not be empty") : ""; },
                                 "NOT EMPTY");
  const std::string overwrite_help =
      "Allowed to start afresh in an output directory holding an earlier run: removes the files talus writes there "
      "first (without it such a directory is refused)";
  app::CommandArgs rve_args, run_args;
  auto* rve = cli.add_subcommand("rve", "Run one periodic DEM RVE alone (scene type: rve)");
  rve->add_option("scene", rve_args.scene, "Scene file (TOML)")->required()->check(non_empty);
  rve->add_option("--out", rve_args.out, "Output directory (default: out/<scene name>)")->check(non_empty);
  rve->add_option("--set", rve_args.sets, "Override a scene key: --set loading.duration=2.0")->take_all();
  rve->add_option("--restart", rve_args.restart,
                  "Continue from a checkpoint.h5 written by talus rve (output into its directory unless --out; "
                  "--set loading.duration=... extends the run)")
      ->check(non_empty);
  rve->add_flag("--overwrite", rve_args.overwrite, overwrite_help);

  auto* run = cli.add_subcommand("run", "Run an MPM scene, MPI-parallel under mpirun (scene type: run)");
  run->add_option("scene", run_args.scene, "Scene file (TOML)")->required()->check(non_empty);
  run->add_option("--out", run_args.out, "Output directory (default: out/<scene name>)")->check(non_empty);
  run->add_option("--set", run_args.sets, "Override a scene key: --set time.duration=1.0")->take_all();
  run->add_option("--restart", run_args.restart, "HDF5 checkpoint to continue from")->check(non_empty);
  run->add_flag("--overwrite", run_args.overwrite, overwrite_help);

  app::CommandArgs prepare_args;
  auto* prepare = cli.add_subcommand(
      "prepare", "Prepare the packing of every dem_rve material of a run scene (compacted to p0, relaxed, measured)");
  prepare->add_option("scene", prepare_args.scene, "Scene file (TOML), as for talus run")->required();
  prepare->add_option("--out", prepare_args.out,
                      "Packing file to write (one dem_rve material only; default: materials.N.rve.packing_file, "
                      "or out/<scene name>/packing_<material name>.h5)");
  prepare->add_option("--set", prepare_args.sets, "Override a scene key: --set materials.0.rve.preparation.pressure=2e3")
      ->take_all();

  app::StudyArgs study_args;
  auto* study = cli.add_subcommand("study", "Run a study: a base scene swept over keys, quantities against cost "
                                            "(README: Studies); --extract RUN_DIR: one finished run's quantities");
  study->add_option("study", study_args.study, "Study file (TOML)")->check(non_empty);
  study->add_option("--out", study_args.out, "Output directory (default: out/<study name>; with --extract: RUN_DIR)")
      ->check(non_empty);
  study->add_flag("--resume", study_args.resume, "Continue a study in its directory: finished runs are never rerun");
  study->add_flag("--plan", study_args.plan, "Print every run's settings and projected work; run and write nothing");
  study->add_option("--only", study_args.only, "Run only these runs of the study (e.g. c003: a second lane beside a "
                                               "running study; a run another talus study is running is skipped)");
  study->add_option("--extract", study_args.extract, "A finished talus run directory: h(x), front and height CSV, PNG")
      ->check(non_empty);

  std::string keys_file;
  auto* keys = cli.add_subcommand("keys", "Print the scene-key reference (docs/scene-keys.md) generated from the declarations");
  keys->add_option("--out", keys_file, "Write to this file instead of standard output")->check(non_empty);

  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help is a ParseError with exit code 0; every usage error is bad input: exit 2.
    const int code = cli.exit(e);
    return code == 0 ? 0 : 2;
  }

  try {
    if (*rve) return app::rve_command(rve_args);
    if (*run) {
      run_args.argc = argc;
      run_args.argv = argv;
      return app::run_command(run_args);
    }
    if (*prepare) return app::prepare_command(prepare_args);
    if (*study) return app::study_command(study_args);
    if (*keys) {
      std::string md = "# Scene-key reference\n\n"
                       "Generated by `talus keys` from the one declaration of every key; "
                       "a test fails when this file and the code disagree.\n\n" +
                       scene::reference_markdown(app::rve_schema()) + scene::reference_markdown(app::run_schema());
      if (keys_file.empty()) std::cout << md;
      else std::ofstream(keys_file) << md;
      return 0;
    }
    return app::default_command(argc, argv);
  } catch (const scene::SceneError& e) {
    std::cerr << "talus: error in scene input:\n" << e.what() << "\n";
    return 2;
  } catch (const app::InputError& e) {
    std::cerr << "talus: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "talus: error: " << e.what() << "\n";
    return 1;
  }
}
