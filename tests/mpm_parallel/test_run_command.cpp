// `talus run` end to end where an exit code is not enough (the rest of the bad input is
// in CMakeLists.txt): a used output directory and --overwrite, checkpoints whose clock
// was edited, and SIGINT/SIGTERM ending a run cleanly, serial and under mpirun.
#include <gtest/gtest.h>

#include <hdf5.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "tests/hdf5_attribute.hpp"
#include "tests/talus_process.hpp"
#include "tests/scratch_dir.hpp"

namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) { return talus::test::fresh_out("talus_test_run_command", name); }

using talus::test::text_of;
using Result = talus::test::TalusResult;

Result run(const std::string& args) {
  const fs::path log = talus::test::scratch_dir("talus_test_run_command") /
                       (std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + ".log");
  return talus::test::run_talus(TALUS_EXE, "run '" SMALL_COLLAPSE "' " + args, log);
}


}  // namespace

// Empty strings would mean "the default folder" and "start afresh" (overwriting the run).
TEST(RunBadInput, EmptyOutAndRestartAreRefused) {
  for (const std::string& args : {std::string("--out ''"), std::string("--restart '' --out '") +
                                                              fresh_dir("empty_restart").string() + "'"}) {
    const Result r = run(args);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find(": must not be empty"), std::string::npos) << r.output;
  }
  EXPECT_FALSE(fs::exists(talus::test::scratch_dir("talus_test_run_command") / "empty_restart"));
}

// --overwrite removes what a talus run wrote there (its manifest), nothing else: entries
// with talus's names that no run wrote (issue 12: a user's points_of_interest/,
// points_notes.txt, rve_point_mine/, a stale checkpoint) refuse it, named, untouched.
TEST(RunOutput, AUsedDirectoryIsRefusedUnlessOverwriteWhichRemovesOnlyWhatTalusWrote) {
  const fs::path out = fresh_dir("used");
  const std::string args = "--out '" + out.string() + "' --set time.duration=0.01";
  ASSERT_EQ(run("--out '" + out.string() + "' --set time.duration=0.06").exit_code, 0);
  ASSERT_TRUE(fs::exists(out / "checkpoint_00001.h5"));  // at 0.05 s: the shorter run below writes none
  ASSERT_TRUE(fs::exists(out / "talus_manifest.txt"));
  std::ofstream(out / "notes.txt") << "mine";
  const std::string summary = text_of(out / "summary.json");
  const Result refused = run(args);
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("holds an earlier run"), std::string::npos) << refused.output;
  EXPECT_EQ(text_of(out / "summary.json"), summary);  // nothing touched
  fs::create_directories(out / "points_of_interest");
  std::ofstream(out / "points_of_interest" / "a.csv") << "mine";
  std::ofstream(out / "points_notes.txt") << "mine";
  fs::create_directories(out / "rve_point_mine");
  std::ofstream(out / "checkpoint_00042.h5") << "stale";  // would restart without complaint
  const Result blocked = run(args + " --overwrite");
  EXPECT_EQ(blocked.exit_code, 2) << blocked.output;
  for (const char* name : {"checkpoint_00042.h5", "points_notes.txt", "points_of_interest/", "rve_point_mine/"})
    EXPECT_NE(blocked.output.find(name), std::string::npos) << name << "\n" << blocked.output;
  EXPECT_NE(blocked.output.find("no talus run wrote them"), std::string::npos) << blocked.output;
  EXPECT_EQ(text_of(out / "points_of_interest" / "a.csv"), "mine");
  EXPECT_EQ(text_of(out / "summary.json"), summary);
  for (const char* name : {"checkpoint_00042.h5", "points_notes.txt", "points_of_interest", "rve_point_mine"})
    fs::remove_all(out / name);
  // A checkpoint half-written when the run was killed (mpirun's SIGKILL 1 s after its
  // SIGTERM): no manifest could list it, but its name says talus was writing it.
  std::ofstream(out / "checkpoint_interrupted.h5.tmp") << "half";
  const Result again = run(args + " --overwrite");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_FALSE(fs::exists(out / "checkpoint_00001.h5"));  // the earlier run's: removed
  EXPECT_FALSE(fs::exists(out / "checkpoint_interrupted.h5.tmp"));
  EXPECT_EQ(text_of(out / "notes.txt"), "mine");
  EXPECT_TRUE(fs::exists(out / "checkpoint_final.h5"));
  EXPECT_NE(text_of(out / "talus_manifest.txt").find("checkpoint_final.h5\n"), std::string::npos);
}

TEST(RunRestart, IntoAnotherRunsDirectoryIsRefusedUnlessOverwrite) {
  const fs::path a = fresh_dir("restart_a"), b = fresh_dir("restart_b");
  ASSERT_EQ(run("--out '" + a.string() + "' --set time.duration=0.01").exit_code, 0);
  ASSERT_EQ(run("--out '" + b.string() + "' --set time.duration=0.005").exit_code, 0);
  const std::string restart = "--restart '" + (a / "checkpoint_final.h5").string() + "' --set time.duration=0.015";
  const std::string pvd = text_of(b / "scene.pvd");
  const Result refused = run(restart + " --out '" + b.string() + "'");
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("holds an earlier run"), std::string::npos) << refused.output;
  EXPECT_EQ(text_of(b / "scene.pvd"), pvd);
  const Result r = run(restart + " --out '" + b.string() + "' --overwrite");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(text_of(b / "scene.pvd").find("points_00000.pvtu"), std::string::npos)
      << "the other run's entries are gone: " << text_of(b / "scene.pvd");
  // Into its own directory a restart continues without --overwrite; a lost scene.pvd is said.
  fs::remove(a / "scene.pvd");
  const Result own = run(restart + " --out '" + a.string() + "'");
  EXPECT_EQ(own.exit_code, 0) << own.output;
  EXPECT_NE(own.output.find("scene.pvd does not exist; it will list only the outputs after t ="), std::string::npos)
      << own.output;
}

TEST(RunRestart, ACheckpointWithAnImpossibleClockIsRefused) {
  const fs::path out = fresh_dir("clock");
  ASSERT_EQ(run("--out '" + out.string() + "' --set time.duration=0.01").exit_code, 0);
  for (const double t : {std::nan(""), -1.0, 1e300}) {
    const fs::path edited = out.parent_path() / "clock_edited.h5";
    fs::copy_file(out / "checkpoint_final.h5", edited, fs::copy_options::overwrite_existing);
    ASSERT_TRUE(talus::test::set_hdf5_attribute(edited, "time", t));
    const fs::path elsewhere = fresh_dir("clock_restart");
    const Result r = run("--out '" + elsewhere.string() + "' --restart '" + edited.string() + "' --set time.duration=0.02");
    EXPECT_EQ(r.exit_code, 2) << t << ": " << r.output;
    EXPECT_NE(r.output.find(!(t < 1e300) && !std::isnan(t) ? "does not extend past" : "time attribute is not a finite time >= 0"),
              std::string::npos)
        << r.output;
    EXPECT_FALSE(fs::exists(elsewhere)) << "bad input must write nothing";
  }
}

namespace {
// The (time, file) entries of a .pvd, in order.
std::vector<std::pair<double, std::string>> pvd_entries(const fs::path& pvd) {
  const std::string text = text_of(pvd);
  const std::regex entry(R"re(timestep="([^"]+)"[^>]*file="([^"]+)")re");
  std::vector<std::pair<double, std::string>> out;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), entry); it != std::sregex_iterator(); ++it)
    out.emplace_back(std::stod((*it)[1].str()), (*it)[2].str());
  return out;
}

// The interval checkpoints checkpoint_NNNNN.h5 of `dir` by number, with their time attribute.
std::map<int, double> interval_checkpoints(const fs::path& dir) {
  std::map<int, double> out;
  const std::regex name(R"(checkpoint_(\d{5})\.h5)");
  for (const auto& e : fs::directory_iterator(dir)) {
    std::smatch m;
    const std::string n = e.path().filename().string();
    if (std::regex_match(n, m, name)) out[std::stoi(m[1].str())] = talus::test::hdf5_attribute(e.path(), "time");
  }
  return out;
}
}  // namespace

// A restart may change output.every and output.checkpoint_every (docs/studies/slope_1cm_growth.md,
// run A2, wrote only its end): from the restart time on it writes the outputs and checkpoints a
// fresh run at the new intervals writes after that time, numbered after the last file written,
// each listed once in scene.pvd and grid.pvd. The yardstick is a fresh run at the new intervals.
TEST(RunRestart, AChangedIntervalWritesWhatAFreshRunAtThatIntervalWritesAfterTheRestart) {
  const fs::path fresh = fresh_dir("interval_fresh");
  const std::string longer = " --set time.duration=0.15";
  for (const std::string every : {"0.02", "0.005"}) {  // coarser, finer than the 0.01 of the run restarted
    const std::string intervals = " --set output.every=" + every + " --set output.checkpoint_every=" + every;
    const fs::path dir = fresh_dir("interval_" + every);
    ASSERT_EQ(run("--out '" + dir.string() + "' --set output.every=0.01 --set time.duration=0.1").exit_code, 0);
    const auto before = pvd_entries(dir / "scene.pvd");
    ASSERT_EQ(before.size(), 11u);
    ASSERT_EQ(interval_checkpoints(dir).size(), 1u);  // checkpoint_00001.h5 at 0.05 s
    const Result restarted =
        run("--out '" + dir.string() + "' --restart '" + (dir / "checkpoint_00001.h5").string() + "'" + intervals + longer);
    ASSERT_EQ(restarted.exit_code, 0) << restarted.output;
    fs::remove_all(fresh);
    ASSERT_EQ(run("--out '" + fresh.string() + "'" + intervals + longer).exit_code, 0);
    // Outputs: the restarted run's up to 0.05 s, then the fresh run's after it. The clock lands on
    // k every to its round-off (landing_dt, mpm/time_reached.hpp), so times agree to 1e-12 s.
    std::vector<double> expected;
    for (std::size_t k = 0; k <= 5; ++k) expected.push_back(before[k].first);
    for (const auto& [t, file] : pvd_entries(fresh / "scene.pvd"))
      if (t > 0.05 + 1e-9) expected.push_back(t);
    for (const char* pvd : {"scene.pvd", "grid.pvd"}) {
      const auto after = pvd_entries(dir / pvd);
      ASSERT_EQ(after.size(), expected.size()) << every << " " << pvd << "\n" << text_of(dir / pvd);
      for (std::size_t k = 0; k < after.size(); ++k) {
        EXPECT_NEAR(after[k].first, expected[k], 1e-12) << every << " " << pvd << " entry " << k;
        char stem[32];
        std::snprintf(stem, sizeof stem, "_%05zu.", k);  // numbered one after the other: each listed once
        EXPECT_NE(after[k].second.find(stem), std::string::npos) << after[k].second;
        EXPECT_TRUE(fs::exists(dir / after[k].second)) << after[k].second;
      }
    }
    // Interval checkpoints: 00001 at 0.05 s, then the fresh run's after 0.05 s numbered from 2.
    std::map<int, double> expected_checkpoints{{1, 0.05}};
    for (const auto& [k, t] : interval_checkpoints(fresh))
      if (t > 0.05 + 1e-9) expected_checkpoints[static_cast<int>(expected_checkpoints.size()) + 1] = t;
    const auto checkpoints = interval_checkpoints(dir);
    ASSERT_EQ(checkpoints.size(), expected_checkpoints.size()) << every;
    for (const auto& [k, t] : expected_checkpoints) EXPECT_NEAR(checkpoints.at(k), t, 1e-12) << every << " " << k;
  }
}

namespace {
// Runs a long `talus run` (through mpiexec when `ranks` > 0), signals it once it has
// taken steps, returns its exit status; `log` gets its output.
int interrupted(const fs::path& out, int ranks, int signal, std::string& log) {
  const fs::path log_file = out.parent_path() / (out.filename().string() + ".log");
  const std::string cmd = "exec " + talus::test::launch_words(TALUS_MPIEXEC, ranks, TALUS_EXE) +
                          " run '" SMALL_COLLAPSE "' --out '" + out.string() + "' --set time.duration=1000";
  const int code = talus::test::signal_when_logged({"/bin/sh", "-c", cmd}, log_file, "step ", signal, 200000);
  log = text_of(log_file);
  return code;
}

void expect_clean_end(const fs::path& out, const std::string& log, const std::string& signal_name) {
  EXPECT_NE(log.find("interrupted by " + signal_name), std::string::npos) << log;
  EXPECT_NE(log.find("--restart " + (out / "checkpoint_interrupted.h5").string()), std::string::npos) << log;
  EXPECT_NE(text_of(out / "summary.json").find("\"status\": \"interrupted\""), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "checkpoint_interrupted.h5"));
}
}  // namespace

TEST(RunInterrupt, SigintAndSigtermEndASerialRunWithACheckpointThatRestarts) {
  for (const int signal : {SIGINT, SIGTERM}) {
    const fs::path out = fresh_dir(signal == SIGINT ? "sigint" : "sigterm");
    std::string log;
    EXPECT_EQ(interrupted(out, 0, signal, log), 128 + signal) << log;
    expect_clean_end(out, log, signal == SIGINT ? "SIGINT" : "SIGTERM");
  }
  // The interrupted state continues: a short extension past it.
  const fs::path out = talus::test::scratch_dir("talus_test_run_command") / "sigint";
  const double t = talus::test::hdf5_attribute(out / "checkpoint_interrupted.h5", "time");
  const Result r = run("--restart '" + (out / "checkpoint_interrupted.h5").string() + "' --out '" + out.string() +
                       "' --set time.duration=" + std::to_string(t + 0.005));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(text_of(out / "summary.json").find("\"status\": \"finished\""), std::string::npos);
}

// Under mpiexec, Ctrl-C reaches mpiexec and every rank: all ranks stop after the same
// step and write one checkpoint. (mpiexec's own status is Open MPI's choice: non-zero.)
TEST(RunInterrupt, AnInterruptUnderMpiexecEndsEveryRankCleanly) {
  const fs::path out = fresh_dir("mpi_sigint");
  std::string log;
  EXPECT_NE(interrupted(out, 2, SIGINT, log), 0) << log;
  EXPECT_NE(log.find("interrupted by"), std::string::npos) << log;
  EXPECT_NE(log.find("continue with mpirun -np 2 talus run"), std::string::npos) << log;
  EXPECT_NE(text_of(out / "summary.json").find("\"status\": \"interrupted\""), std::string::npos);
  EXPECT_GT(talus::test::hdf5_attribute(out / "checkpoint_interrupted.h5", "time"), 0.0);
}

namespace {
// The number after `"key": ` in a summary.json text (NaN when absent).
double summary_number(const std::string& text, const std::string& key, std::size_t* end = nullptr) {
  const std::size_t at = text.find("\"" + key + "\": ");
  if (at == std::string::npos) return NAN;
  const char* begin = text.c_str() + at + key.size() + 4 + (text[at + key.size() + 4] == '[' ? 1 : 0);
  char* stop = nullptr;
  const double v = std::strtod(begin, &stop);
  if (end) *end = static_cast<std::size_t>(stop - text.c_str());
  return v;
}
double cpu_seconds(const rusage& r) {
  return static_cast<double>(r.ru_utime.tv_sec + r.ru_stime.tv_sec) + 1e-6 * static_cast<double>(r.ru_utime.tv_usec + r.ru_stime.tv_usec);
}
}  // namespace

// summary.json's split of communication (issue 11): MUSL sums the grid twice a step (P2G with
// forces, then the re-mapped momentum), the allreduce and the waiting add up to the
// communication (to the 6 printed digits), and with parallel.rank_cpu each rank's CPU seconds
// of work are positive and together no more than what the processes used (getrusage).
TEST(RunSummary, TheCommunicationSplitAndEachRanksCpuSecondsHoldUnderMpiexec) {
  const fs::path out = fresh_dir("phase_split");
  const std::string log = out.string() + ".log";
  const std::string cmd = talus::test::launch_words(TALUS_MPIEXEC, 2, TALUS_EXE) + " run '" SMALL_COLLAPSE "' --out '" +
                          out.string() + "' --set time.duration=0.02 --set parallel.rank_cpu=true > '" + log + "' 2>&1";
  rusage before{}, after{};
  getrusage(RUSAGE_CHILDREN, &before);
  ASSERT_EQ(std::system(cmd.c_str()), 0) << text_of(log);
  getrusage(RUSAGE_CHILDREN, &after);
  const std::string s = text_of(out / "summary.json");
  const double steps = summary_number(s, "steps");
  ASSERT_GT(steps, 0) << s;
  EXPECT_EQ(summary_number(s, "grid_allreduce_calls"), 2 * steps) << s;
  const double comm = summary_number(s, "communication"), reduce = summary_number(s, "grid_allreduce"),
               wait = summary_number(s, "waiting");
  EXPECT_NEAR(reduce + wait, comm, 1e-5 * comm + 2e-6) << s;
  EXPECT_GT(summary_number(s, "grid_allreduce_fastest_seconds"), 0) << s;
  std::size_t end = 0;
  const double rank0 = summary_number(s, "rank_compute_cpu_seconds", &end);
  ASSERT_EQ(s.compare(end, 2, ", "), 0) << s;
  const double rank1 = std::strtod(s.c_str() + end + 2, nullptr);
  EXPECT_GT(rank0, 0) << s;
  EXPECT_GT(rank1, 0) << s;
  EXPECT_LE(rank0 + rank1, cpu_seconds(after) - cpu_seconds(before) + 0.02) << s;  // + two clock ticks
  EXPECT_NEAR(summary_number(s, "compute_imbalance"), std::max(rank0, rank1) / (0.5 * (rank0 + rank1)), 1e-5) << s;
}
