// The command-level hard cases of issue 12, end to end: long work ends within a
// substep on SIGINT/SIGTERM (a checkpoint of the last finished step, a continue line
// that continues the same run), the projection counts RVE particle-steps and memory,
// bad input is refused before anything is written or prepared (exit 2, the key named).
#include <gtest/gtest.h>

#include <hdf5.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/hdf5_attribute.hpp"
#include "tests/talus_process.hpp"
#include "tests/scratch_dir.hpp"

namespace fs = std::filesystem;
using talus::test::text_of;
using Result = talus::test::TalusResult;

namespace {

fs::path fresh_dir(const std::string& name) { return talus::test::fresh_out("talus_test_run_hard_cases", name); }

// The signal tests here wait 0.5 s after the ready line: inside the long step by then.
int signalled(const std::vector<std::string>& argv, const fs::path& log, const std::string& ready, int signal) {
  return talus::test::signal_when_logged(argv, log, ready, signal, 500000);
}

std::string test_name() { return ::testing::UnitTest::GetInstance()->current_test_info()->name(); }

Result run_cli(const std::string& args) {
  const fs::path log = talus::test::scratch_dir("talus_test_run_hard_cases") / (test_name() + ".log");
  return talus::test::run_talus(TALUS_EXE, args, log);
}

// The coupled test scene on its prepared packing (the fixture mpm_run_rve_prepare).
const std::string kRveRun = std::string("run '") + SMALL_RVE_COLLAPSE + "' --set 'materials.0.rve.packing_file=\"" +
                            RVE_PACKING + "\"'";


// argv of the shell words `exe_prefix` (launch_words: spaces part words, single quotes
// group them and are dropped) followed by `rest`.
std::vector<std::string> words(const std::string& exe_prefix, std::vector<std::string> rest) {
  std::vector<std::string> argv;
  std::string w;
  bool quoted = false;
  for (char c : exe_prefix + " ") {
    if (c == '\'') {
      quoted = !quoted;
    } else if (c == ' ' && !quoted) {
      if (!w.empty()) argv.push_back(w);
      w.clear();
    } else {
      w += c;
    }
  }
  for (std::string& r : rest) argv.push_back(std::move(r));
  return argv;
}

}  // namespace

// One MPM step of minutes (materials.0.rve.dt = 1e-9 s: ~1e5 substeps of 128 RVEs): the
// signal is seen inside the substep loop, the step rolls back, and the checkpoint is the
// start (t = 0, step 0: no step could have finished). Serial and on 2 ranks.
TEST(RunHardCases, ASignalEndsARunInsideALongRveStepWithTheLastFinishedStep) {
  for (const int ranks : {1, 2}) {
    const fs::path out = fresh_dir("long_step_np" + std::to_string(ranks));
    const fs::path log = out.parent_path() / (out.filename().string() + ".log");
    // Serial without mpiexec: the exit status is talus's own (130 on SIGINT).
    const std::string prefix = talus::test::launch_words(TALUS_MPIEXEC, ranks == 1 ? 0 : ranks, TALUS_EXE);
    const int code = signalled(words(prefix, {"run", SMALL_RVE_COLLAPSE, "--out", out.string(), "--set",
                                              std::string("materials.0.rve.packing_file=\"") + RVE_PACKING + "\"",
                                              "--set", "materials.0.rve.dt=1e-9"}),
                               log, "projected", SIGINT);
    const std::string text = text_of(log);
    ASSERT_NE(code, -1) << "the run did not end on SIGINT\n" << text;
    if (ranks == 1) {
      EXPECT_EQ(code, 130) << text;
    }
    // The projection counts what the run costs: RVE particle-steps, not only point-steps.
    EXPECT_NE(text.find("RVE particle-steps"), std::string::npos) << text;
    EXPECT_NE(text.find("of CPU time"), std::string::npos) << text;
    // (mpiexec hands SIGINT on to the ranks as SIGTERM.)
    EXPECT_NE(text.find(ranks == 1 ? "interrupted by SIGINT at t = 0 s (step 0)" : " at t = 0 s (step 0)"),
              std::string::npos)
        << text;
    const fs::path ckpt = out / "checkpoint_interrupted.h5";
    EXPECT_EQ(talus::test::hdf5_attribute(ckpt, "time"), 0.0);
    EXPECT_NE(text_of(out / "summary.json").find("\"status\": \"interrupted\""), std::string::npos);
    // The printed command continues the same run: same folder (--out), same checkpoint.
    EXPECT_NE(text.find(" --out " + out.string() + " --restart " + ckpt.string()), std::string::npos) << text;
  }
}

// talus rve with output.every = 50 s (an interval of minutes): SIGINT cancels the interval,
// the RVE is rolled back to its start and checkpointed there (today: nothing saved).
TEST(RunHardCases, ASignalEndsALongRveOutputIntervalWithACheckpoint) {
  const fs::path out = fresh_dir("rve_long_interval");
  const fs::path log = out.parent_path() / "rve_long_interval.log";
  const std::string scene = std::string(TALUS_SOURCE_DIR) + "/cases/rve/simple_shear_864.toml";
  const std::vector<std::string> args = {"--set", "output.vtk=false", "--set", "output.every=50", "--set",
                                         "loading.duration=100"};
  std::vector<std::string> argv = {TALUS_EXE, "rve", scene, "--out", out.string()};
  argv.insert(argv.end(), args.begin(), args.end());
  const int code = signalled(argv, log, "particle-steps", SIGTERM);
  const std::string text = text_of(log);
  ASSERT_EQ(code, 143) << text;
  EXPECT_NE(text.find("interrupted by SIGTERM at t = 0 s (step 0)"), std::string::npos) << text;
  EXPECT_TRUE(fs::exists(out / "checkpoint.h5"));
  const std::string line = text.substr(text.find("continue with ") + 14);
  EXPECT_NE(line.find(" --out " + out.string() + " --restart " + (out / "checkpoint.h5").string()), std::string::npos)
      << text;
  // It continues: a short extension from the t = 0 checkpoint, in the same folder.
  const Result r = run_cli("rve '" + scene + "' --set output.vtk=false --set output.every=0.05 --set loading.duration=0.1 "
                         "--restart '" + (out / "checkpoint.h5").string() + "'");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(text_of(out / "summary.json").find("\"status\": \"completed\""), std::string::npos);
}

// Without --out a restart continues in its checkpoint's own folder (not out/<scene>).
TEST(RunHardCases, ARestartWithoutOutContinuesInTheCheckpointsFolder) {
  const fs::path out = fresh_dir("restart_here"), cwd = fresh_dir("restart_cwd");
  fs::create_directories(cwd);
  const Result first = run_cli(std::string("run '") + SMALL_COLLAPSE + "' --out '" + out.string() +
                             "' --set time.duration=0.01");
  ASSERT_EQ(first.exit_code, 0) << first.output;
  const fs::path log = cwd / "log.txt";
  const Result r = talus::test::run_talus(TALUS_EXE, std::string("run '") + SMALL_COLLAPSE + "' --restart '" +
                                                         (out / "checkpoint_final.h5").string() +
                                                         "' --set time.duration=0.02", log, cwd);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::exists(cwd / "out")) << "the continuation went to out/<scene>";
  EXPECT_NE(text_of(out / "summary.json").find("\"status\": \"finished\""), std::string::npos);
  EXPECT_NE(text_of(out / "summary.json").find("\"restart_from\": \"" + (out / "checkpoint_final.h5").string()),
            std::string::npos)
      << text_of(out / "summary.json");
}

// Bad input of the coupled surface: exit 2, the key named, nothing written or prepared.
TEST(RunHardCases, BadSelectionsAndNamesAreRefusedNamingTheKey) {
  struct Case {
    std::string sets, key;
  };
  const std::vector<Case> cases = {
      {"--set 'output.rve_points=[100000]'", "key 'output.rve_points'"},   // no such point (was MPI_ABORT, exit 1)
      {"--set 'output.rve_near=[9.0, 0.02]'", "key 'output.rve_near'"},    // outside the 0.5 m grid
      {"--set 'materials.0.name=\"x/../../../../escape\"' --set 'bodies.0.material=\"x/../../../../escape\"'",
       "key 'materials.0.name'"},                                          // a path, not a name
      {"--set 'materials.0.name=\"a\\nb\"' --set 'bodies.0.material=\"a\\nb\"'", "key 'materials.0.name'"},
      {"--set geostatic.gate_x=0.05", "key 'geostatic.gate_x'"},           // through the column (0 .. 0.1 m)
      {"--set materials.0.rve.dt=1e-300", "key 'materials.0.rve.dt'"},     // was exit 3
      {"--set materials.0.rve.packing.count=10000000", "key 'materials.0.rve.packing.count'"},  // 128 x 1e7 spheres
  };
  for (const Case& c : cases) {
    const fs::path out = fresh_dir("bad_selection");
    const Result r = run_cli(kRveRun + " --out '" + out.string() + "' " + c.sets);
    EXPECT_EQ(r.exit_code, 2) << c.sets << "\n" << r.output;
    EXPECT_NE(r.output.find(c.key), std::string::npos) << c.sets << "\n" << r.output;
    EXPECT_FALSE(fs::exists(out)) << c.sets << ": bad input must write nothing";
  }
  // On a scene without RVE-backed points, rve_near has nothing to be near.
  const fs::path out = fresh_dir("bad_near");
  const Result r = run_cli(std::string("run '") + SMALL_COLLAPSE + "' --out '" + out.string() +
                         "' --set 'output.rve_near=[0.1, 0.1]'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("key 'output.rve_near': the scene has no RVE-backed point"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

// The memory of 128 RVEs of 1e7 spheres is refused with the figure, before any sphere is placed.
TEST(RunHardCases, WhatCannotFitIsRefusedWithTheFigureBeforeThePreparation) {
  const fs::path out = fresh_dir("too_big");
  const Result r = run_cli(std::string("run '") + SMALL_RVE_COLLAPSE + "' --out '" + out.string() +
                         "' --set materials.0.rve.packing.count=10000000");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("key 'materials.0.rve.packing.count': 128 RVEs of 1e+07 spheres (128 material points of "
                          "material 'sand')"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("TB of memory, more than the"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("preparing"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

// talus prepare validates the scene as talus run does, and checks where it writes before
// preparing: no packing file, .tmp or folder is left by a refusal.
TEST(RunHardCases, PrepareRefusesWhatRunRefusesBeforePreparing) {
  const fs::path dir = fresh_dir("prepare_bad");
  fs::create_directories(dir);
  const fs::path file = dir / "packing.h5";
  struct Case {
    std::string args, key;
  };
  std::ofstream(dir / "a_file") << "not a folder";
  const std::vector<Case> cases = {
      {"--set 'bodies.0.material=\"gravel\"'", "key 'bodies.0.material': no [[materials]] entry is named 'gravel'"},
      {"--set geostatic.gate_x=5.0", "key 'geostatic.gate_x': lies outside the grid"},
      {"--set 'materials.0.name=\"../up\"' --set 'bodies.0.material=\"../up\"'", "key 'materials.0.name'"},
  };
  for (const Case& c : cases) {
    const Result r = run_cli(std::string("prepare '") + SMALL_RVE_COLLAPSE + "' --out '" + file.string() + "' " + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.key), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(file));
    EXPECT_FALSE(fs::exists(file.string() + ".tmp"));
  }
  const fs::path under_a_file = dir / "a_file" / "packing.h5";
  const Result r = run_cli(std::string("prepare '") + SMALL_RVE_COLLAPSE + "' --out '" + under_a_file.string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("is a file, not a directory"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("p/p0"), std::string::npos) << "refused after preparing:\n" << r.output;
}

// The talus rve summary is valid JSON whatever the path: restarted_from escaped.
TEST(RunHardCases, TheRveSummaryEscapesAPathWithAQuote) {
  const fs::path out = fresh_dir("with\"quote");
  const std::string scene = std::string(TALUS_SOURCE_DIR) + "/cases/rve/simple_shear_864.toml";
  const std::string small = " --set packing.cells=2 --set packing.box=0.6 --set output.vtk=false --set output.every=0.1";
  const std::string quoted_out = "'" + out.string() + "'";
  ASSERT_EQ(run_cli("rve '" + scene + "'" + small + " --set loading.duration=0.1 --out " + quoted_out).exit_code, 0);
  const Result r = run_cli("rve '" + scene + "'" + small + " --set loading.duration=0.2 --restart '" +
                         (out / "checkpoint.h5").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string json = text_of(out / "summary.json");
  EXPECT_NE(json.find("\"restarted_from\": \"" + fs::path(out.parent_path()).string() + "/with\\\"quote/checkpoint.h5\""),
            std::string::npos)
      << json;
}

// The last step ends at time.duration exactly (a short run ended up to 23 % past it), an
// output time is landed on by a shortened step (stable dt here ~5e-4 s, every 5e-3 s), and
// a tiny output.every (below the step) does not shorten steps: that run takes as many steps
// as one without outputs, its outputs written at the step after, as before.
TEST(RunHardCases, TheLastStepEndsAtTheDurationAndOutputTimesAreLandedOn) {
  auto run = [](const std::string& name, const std::string& every) {
    const fs::path out = fresh_dir(name);
    const Result r = run_cli(std::string("run '") + SMALL_COLLAPSE + "' --out '" + out.string() +
                             "' --set time.duration=0.0123 --set output.checkpoint_every=0 --set output.every=" + every);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return out;
  };
  const fs::path landed = run("lands_on_outputs", "0.005");
  EXPECT_EQ(talus::test::hdf5_attribute(landed / "checkpoint_final.h5", "time"), 0.0123);
  const std::string pvd = text_of(landed / "scene.pvd");
  for (const char* t : {"timestep=\"0.0050000000000000001\"", "timestep=\"0.01\"", "timestep=\"0.0123\""})
    EXPECT_NE(pvd.find(t), std::string::npos) << t << " not in\n" << pvd;
  const fs::path tiny = run("tiny_every", "1e-6"), none = run("no_outputs", "0");
  EXPECT_EQ(talus::test::hdf5_attribute(tiny / "checkpoint_final.h5", "time"), 0.0123);
  EXPECT_EQ(talus::test::hdf5_attribute(tiny / "checkpoint_final.h5", "steps"), talus::test::hdf5_attribute(none / "checkpoint_final.h5", "steps"));
  EXPECT_GT(talus::test::hdf5_attribute(none / "checkpoint_final.h5", "steps"), 10);  // the run is many steps, not one clipped one
}

// Impossible input is named, not blamed on the numerics. time_scale = 1e6 drives the RVEs to
// an inertial number ~1 while the flow's own is ~1e-6: the volume-guard stop names time_scale
// (it said "use a smaller time.cfl"). One sphere cannot fill a periodic box: exit 2 naming
// packing.count before any preparation (it was exit 3 from the preparation's thin-box stop).
TEST(RunHardCases, ImpossibleRveSettingsAreNamedNotBlamedOnTheStep) {
  const fs::path out = fresh_dir("time_scale_1e6");
  const Result r = run_cli(kRveRun + " --out '" + out.string() + "' --set materials.0.rve.time_scale=1e6");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("because materials.*.rve.time_scale = 1e+06"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("use a smaller time.cfl"), std::string::npos) << r.output;
  // The stop's advice names the RVE key and how to apply it (a restart refuses a changed one).
  EXPECT_NE(r.output.find("such as materials.N.rve.dt, is part of the stored physics: change it in the scene and run "
                          "afresh"),
            std::string::npos)
      << r.output;
  for (const std::string command : {"run", "prepare"}) {
    const fs::path dir = fresh_dir("count_1_" + command);
    const std::string target = command == "run" ? dir.string() : (dir / "p.h5").string();
    const Result c = run_cli(command + " '" + SMALL_RVE_COLLAPSE + "' --out '" + target +
                             "' --set materials.0.rve.packing.count=1");
    EXPECT_EQ(c.exit_code, 2) << command << "\n" << c.output;
    EXPECT_NE(c.output.find("key 'materials.0.rve.packing.count': is 1: so few spheres cannot fill"), std::string::npos)
        << c.output;
    EXPECT_FALSE(fs::exists(dir)) << command << ": bad input must write nothing";
  }
}

// talus rve on a packing_file holding a random packing (the coupled scene's, 100 spheres):
// its output, summary and scene.toml call it random, never "fcc" (the scene's default type).
TEST(RunHardCases, TheRveCommandCallsACachedRandomPackingRandom) {
  const fs::path out = fresh_dir("rve_on_cache"), scene = out.parent_path() / "rve_on_cache.toml";
  std::ofstream(scene) << "packing_file = \"" << RVE_PACKING << "\"\n[loading]\nvelocity_gradient = [[0.0, 0.0, 0.5], "
                          "[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]\ndt = 1e-5\nduration = 1e-3\n[output]\nevery = 1e-3\n"
                          "vtk = false\n";
  const Result r = run_cli("rve '" + scene.string() + "' --out '" + out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("100 particles"), std::string::npos) << r.output;
  for (const std::string& text : {r.output, text_of(out / "summary.json"), text_of(out / "scene.toml")})
    EXPECT_EQ(text.find("fcc"), std::string::npos) << text;
  EXPECT_NE(text_of(out / "scene.toml").find("type = 'random'"), std::string::npos) << text_of(out / "scene.toml");
}

// A cache refusal says which file and which scene line (not "--set: key ..." when nothing was
// set): the coupled scene naming its packing_file in the file, with a count the cache was not
// prepared with.
TEST(RunHardCases, ACacheRefusalNamesTheSceneLineAndTheFile) {
  const fs::path out = fresh_dir("cache_mismatch"), scene = out.parent_path() / "cache_mismatch.toml";
  std::string text = text_of(SMALL_RVE_COLLAPSE);
  text.replace(text.find("count = 100"), 11, "count = 90");
  text.replace(text.find("[materials.rve]\n") + 16, 0, std::string("packing_file = \"") + RVE_PACKING + "\"\n");
  std::ofstream(scene) << text;
  const Result r = run_cli("run '" + scene.string() + "' --out '" + out.string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(scene.string() + ":"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("key 'materials.0.rve.packing.count': is 90 but the packing file " + std::string(RVE_PACKING)),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("--set"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

// The modulus probe of a packing file (the costly check of a cache read) runs on rank 0
// alone and the other ranks take its verdict: a cache whose measured modulus was edited
// is refused on one rank and on several alike, naming the dataset and the file, exit 2,
// nothing written.
TEST(RunHardCases, AnEditedPackingModulusIsRefusedOnEveryRankCount) {
  const fs::path dir = fresh_dir("edited_modulus"), packing = dir / "packing.h5", scene = dir / "scene.toml";
  fs::create_directories(dir);
  fs::copy_file(RVE_PACKING, packing);
  {  // 1 % more modulus than the packing has: far outside the probe's 1e-6 margin
    const hid_t f = H5Fopen(packing.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const hid_t d = H5Dopen2(f, "measured/constrained_modulus", H5P_DEFAULT);
    ASSERT_GE(d, 0);
    double M = 0;
    ASSERT_GE(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &M), 0);
    M *= 1.01;
    ASSERT_GE(H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &M), 0);
    H5Dclose(d), H5Fclose(f);
  }
  std::string text = text_of(SMALL_RVE_COLLAPSE);
  text.replace(text.find("[materials.rve]\n") + 16, 0, "packing_file = \"" + packing.string() + "\"\n");
  std::ofstream(scene) << text;
  for (const int ranks : {1, 2, 3}) {
    const fs::path out = dir / ("out_np" + std::to_string(ranks));
    const std::string command = talus::test::launch_words(TALUS_MPIEXEC, ranks, TALUS_EXE) + " run '" +
                                scene.string() + "' --out '" + out.string() + "'";
    const Result r = talus::test::run_talus("sh", "-c \"" + command + "\"", dir / ("np" + std::to_string(ranks) + ".log"));
    EXPECT_EQ(r.exit_code, 2) << ranks << " ranks: " << r.output;
    EXPECT_NE(r.output.find("packing file '" + packing.string() + "': dataset 'measured/constrained_modulus' holds"),
              std::string::npos)
        << ranks << " ranks: " << r.output;
    EXPECT_NE(r.output.find("the modulus probe"), std::string::npos) << ranks << " ranks: " << r.output;
    EXPECT_FALSE(fs::exists(out)) << ranks << " ranks";
  }
}

// The packing talus run caches for a scene (out/<scene>/packing_<material>.h5, no packing_file
// named) is prepared again when an earlier version of the scene made it: here the cache holds
// the 100-sphere packing and the scene now asks for 90. The run says why and goes on (exit 0),
// and the next run reads the new file as it is (no second preparation). A file the scene names
// is still refused (ACacheRefusalNamesTheSceneLineAndTheFile).
TEST(RunHardCases, AStaleCachedPackingIsPreparedAgain) {
  const fs::path dir = fresh_dir("stale_cache"), scene = dir / "column.toml", cache = dir / "out/column/packing_sand.h5";
  fs::create_directories(cache.parent_path());
  fs::copy_file(RVE_PACKING, cache);
  std::string text = text_of(SMALL_RVE_COLLAPSE);
  text.replace(text.find("count = 100"), 11, "count = 90");
  std::ofstream(scene) << text;
  auto run = [&](const std::string& out) {
    const std::string command = "cd '" + dir.string() + "' && '" + std::string(TALUS_EXE) +
                                "' run column.toml --set time.duration=0.002 --out " + out;
    return talus::test::run_talus("sh", "-c \"" + command + "\"", dir / (out + ".log"));
  };
  const Result first = run("run1");
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_NE(first.output.find("the cached packing out/column/packing_sand.h5 does not fit this scene"), std::string::npos)
      << first.output;
  EXPECT_NE(first.output.find("key 'materials.0.rve.packing.count': is 90 but the packing file"), std::string::npos)
      << first.output;
  EXPECT_NE(first.output.find("preparing it again"), std::string::npos) << first.output;
  const Result second = run("run2");
  ASSERT_EQ(second.exit_code, 0) << second.output;
  EXPECT_EQ(second.output.find("preparing"), std::string::npos) << second.output;
}
