// `talus rve` end to end: runs the real executable on the seed scenes (shortened
// with --set) and checks what it wrote against the imposed kinematics; bad input
// must fail naming the key and leave no output directory behind.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <regex>
#include <sstream>

#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkNew.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include "dem/io/rve_hdf5.hpp"
#include "tests/csv_table.hpp"
#include "tests/talus_process.hpp"
#include "tests/scratch_dir.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kHeader =
    "t,Lxx,Lyy,Lzz,Lxy,Lxz,Lyz,particles,contacts,sc_xx,sc_yy,sc_zz,sc_xy,sc_xz,sc_yz,sc_yx,sc_zx,sc_zy,"
    "sr_xx,sr_yy,sr_zz,sr_xy,sr_xz,sr_yz,kinetic_energy";

fs::path fresh_dir(const std::string& name) { return talus::test::fresh_out("talus_test_rve_command", name); }

using talus::test::text_of;
using Result = talus::test::TalusResult;

// Runs `talus <args>` in `cwd`, capturing its output.
Result run_talus(const std::string& args, const fs::path& cwd = fs::temp_directory_path()) {
  // One log per test: ctest -j runs the tests of this file in parallel processes.
  const fs::path log = talus::test::scratch_dir("talus_test_rve_command") /
                       (std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + ".log");
  return talus::test::run_talus(TALUS_EXE, args, log, cwd);
}

std::string scene(const std::string& name) { return std::string(TALUS_SOURCE_DIR) + "/cases/rve/" + name; }

using talus::test::Csv;
using talus::test::read_csv;

// Every .vtu listed in rve.pvd: `count` particles, all inside the adaptive box of that output.
int check_particles_inside_box(const fs::path& dir, std::size_t count) {
  const std::string pvd = text_of(dir / "rve.pvd");
  const std::regex entry("file=\"([^\"]+)\"");
  int outputs = 0;
  for (auto it = std::sregex_iterator(pvd.begin(), pvd.end(), entry); it != std::sregex_iterator(); ++it) {
    vtkNew<vtkXMLUnstructuredGridReader> reader;
    reader->SetFileName((dir / (*it)[1].str()).c_str());
    reader->Update();
    vtkUnstructuredGrid* grid = reader->GetOutput();
    EXPECT_EQ(static_cast<std::size_t>(grid->GetNumberOfPoints()), count) << (*it)[1];
    vtkDataArray* L = grid->GetFieldData()->GetArray("lattice");
    if (L == nullptr) {
      ADD_FAILURE() << "no lattice in " << (*it)[1];
      continue;
    }
    const double half[3] = {0.5 * L->GetComponent(0, 0), 0.5 * L->GetComponent(0, 4), 0.5 * L->GetComponent(0, 8)};
    int outside = 0;
    for (vtkIdType i = 0; i < grid->GetNumberOfPoints(); ++i) {
      double x[3];
      grid->GetPoint(i, x);
      for (int a = 0; a < 3; ++a) {
        // A wrap x -/+ L may round to within one ulp of the face: allow 1e-12 m.
        if (!(x[a] >= -half[a] - 1e-12 && x[a] < half[a] + 1e-12)) ++outside;
      }
    }
    EXPECT_EQ(outside, 0) << "particle coordinates outside the box in " << (*it)[1];
    ++outputs;
  }
  return outputs;
}

void expect_rejected(const Result& r, const fs::path& out, const std::vector<std::string>& must_name) {
  EXPECT_EQ(r.exit_code, 2) << r.output;  // bad input is exit 2 everywhere
  for (const auto& s : must_name) EXPECT_NE(r.output.find(s), std::string::npos) << "'" << s << "' not in:\n" << r.output;
  EXPECT_FALSE(fs::exists(out)) << "bad input must not create " << out;
}

}  // namespace

// Seed 864 simple shear, 0.5 s of the 20 s: dv_x/dz = 0.5 1/s.
TEST(RveCommand, SimpleShear864) {
  const fs::path out = fresh_dir("shear864");
  const Result r = run_talus("rve '" + scene("simple_shear_864.toml") + "' --out '" + out.string() +
                         "' --set loading.duration=0.5 --set output.every=0.05");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find(out.string()), std::string::npos) << "must say where it wrote:\n" << r.output;

  const Csv csv = read_csv(out / "stress.csv");
  EXPECT_EQ(csv.header.substr(0, kHeader.size()), kHeader);
  EXPECT_TRUE(csv.header.size() == kHeader.size() || csv.header[kHeader.size()] == ',');
  ASSERT_EQ(csv.rows.size(), 10u);  // one per output interval; t = 0 has no interval to average
  for (const auto& row : csv.rows) {
    EXPECT_EQ(row.at("particles"), 864.0);
    // Simple shear leaves the axial lengths exactly as they were.
    EXPECT_EQ(row.at("Lxx"), 2.0);
    EXPECT_EQ(row.at("Lyy"), 2.0);
    EXPECT_EQ(row.at("Lzz"), 2.0);
    EXPECT_EQ(row.at("Lxy"), 0.0);
    EXPECT_EQ(row.at("Lyz"), 0.0);
    // Lxz = gamma_dot t Lzz; summing 0.5 dt Lzz step by step rounds by ~n eps (1e-12 relative),
    // the CSV keeps 15 digits: 1e-9 relative is ample and still far below one step (7e-5).
    EXPECT_NEAR(row.at("Lxz"), 0.5 * row.at("t") * 2.0, 1e-9 * row.at("Lxz"));
    for (const auto& [name, v] : row) EXPECT_TRUE(std::isfinite(v)) << name << " at t = " << row.at("t");
  }
  EXPECT_NEAR(csv.rows.back().at("t"), 0.5, 3.688e-5);  // within one step of the duration
  EXPECT_EQ(check_particles_inside_box(out, 864), 11);   // t = 0 and the 10 outputs

  const std::string summary = text_of(out / "summary.json");
  for (const char* key : {"\"particles\": 864", "\"steps\": ", "\"wall_seconds\": ", "\"particle_steps_per_second\": ",
                          "\"memory_bytes\": ", "\"critical_dt\": "})
    EXPECT_NE(summary.find(key), std::string::npos) << key << " not in summary.json:\n" << summary;
  // scene.toml is the full scene: defaults and --set values included.
  const std::string toml = text_of(out / "scene.toml");
  EXPECT_NE(toml.find("duration = 0.5"), std::string::npos) << toml;
  EXPECT_NE(toml.find("skin"), std::string::npos) << toml;
}

// Lower-triangle shear dv_z/dx = 5 1/s of the 864 packing to gamma = 6: the box would thin below
// 2 r_c at gamma ~ 4.4 without the re-basis; the F columns carry the deformation history.
TEST(RveCommand, LowerShearRebasesAndReportsTheDeformationGradient) {
  const fs::path out = fresh_dir("lower_shear864");
  const Result r = run_talus("rve '" + scene("simple_shear_864.toml") + "' --out '" + out.string() +
                             "' --set loading.duration=1.2 --set output.every=0.1 --set output.vtk=false" +
                             " --set 'loading.velocity_gradient=[[0,0,0],[0,0,0],[5.0,0,0]]'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Csv csv = read_csv(out / "stress.csv");
  ASSERT_EQ(csv.rows.size(), 12u);
  for (const auto& row : csv.rows) {
    EXPECT_EQ(row.at("particles"), 864.0);
    // F = I + gamma e_z (x) e_x with gamma = 5 t: the lattice step is exact for this flow
    // (exp(G dt)); 1e-9 covers round-off over 3e4 steps and the CSV's 15 digits.
    EXPECT_NEAR(row.at("F_zx"), 5.0 * row.at("t"), 1e-9 * (1.0 + 5.0 * row.at("t")));
    for (const char* c : {"F_xx", "F_yy", "F_zz"}) EXPECT_NEAR(row.at(c), 1.0, 1e-9) << c;
    for (const char* c : {"F_xy", "F_xz", "F_yx", "F_yz", "F_zy"}) EXPECT_NEAR(row.at(c), 0.0, 1e-9) << c;
    // The box never gets thinner than 2 r_c = 2 (2 r + skin) = 0.88 m.
    for (const char* c : {"Lxx", "Lyy", "Lzz"}) EXPECT_GE(row.at(c), 0.88) << c;
  }
  EXPECT_GE(csv.rows.back().at("rebases"), 1.0);
  EXPECT_EQ(csv.rows.front().at("rebases"), 0.0);  // gamma = 0.5 at the first row: nothing to re-base yet
}

// 463 random spheres, dv_x/dx = -0.03 and dv_x/dz = 1.5 1/s: the box shrinks along x.
TEST(RveCommand, ComplexLoading463) {
  const fs::path out = fresh_dir("complex463");
  const Result r = run_talus("rve '" + scene("complex_loading_463.toml") + "' --out '" + out.string() +
                         "' --set loading.duration=0.5 --set output.every=0.1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Csv csv = read_csv(out / "stress.csv");
  ASSERT_EQ(csv.rows.size(), 5u);
  const double rate = -0.03, shear = 1.5;  // U_xx and U_xz = G_xz + G_zx
  for (const auto& row : csv.rows) {
    const double t = row.at("t");
    EXPECT_EQ(row.at("particles"), 463.0);
    // L <- (I + U dt) L gives Lxx0 (1 + rate dt)^n, which differs from exp(rate t) by
    // n (rate dt)^2 / 2 ~ 1e-8 relative at t = 0.5 s: 1e-7 relative bounds it.
    EXPECT_NEAR(row.at("Lxx"), 2.0 * std::exp(rate * t), 1e-7 * 2.0);
    EXPECT_EQ(row.at("Lyy"), 2.0);
    EXPECT_EQ(row.at("Lzz"), 2.0);
    // dLxz/dt = U_xx Lxz + U_xz Lzz, so Lxz = U_xz Lzz (1 - e^{U_xx t}) / (-U_xx). The explicit step
    // sums (1 + U_xx dt)^k, which lags this by U_xx dt / 2 = 5.5e-7 relative: 2e-6 bounds it.
    EXPECT_NEAR(row.at("Lxz"), shear * 2.0 * (1.0 - std::exp(rate * t)) / (-rate), 2e-6 * row.at("Lxz"));
    for (const auto& [name, v] : row) EXPECT_TRUE(std::isfinite(v)) << name;
  }
  EXPECT_EQ(check_particles_inside_box(out, 463), 6);
}

// Compressing z at 3 1/s thins the box below 2 r_c near t = 0.5 s: clear error naming
// the axis, non-zero exit, and the last good state on disk as a loadable checkpoint.
TEST(RveCommand, TooThinBoxStopsWithCheckpoint) {
  const fs::path out = fresh_dir("thin");
  const Result r = run_talus("rve '" + scene("simple_shear_864.toml") + "' --out '" + out.string() +
                         "' --set packing.cells=2 --set loading.duration=1.0 --set output.vtk=false"
                         " --set 'loading.velocity_gradient=[[0,0,0],[0,0,0],[0,0,-3.0]]'");
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("along z"), std::string::npos) << r.output;  // names the axis
  EXPECT_NE(r.output.find("checkpoint.h5"), std::string::npos) << r.output;
  ASSERT_TRUE(fs::exists(out / "checkpoint.h5")) << r.output;
  const auto snap = talus::dem::io::read_rve_file((out / "checkpoint.h5").string());
  EXPECT_EQ(snap.state.particles.size(), 32u);
  // Lzz = 2 exp(-3 t) shrank, but the saved state is a valid one: still above zero and below 2 m.
  EXPECT_GT(snap.state.L(2, 2), 0.0);
  EXPECT_LT(snap.state.L(2, 2), 2.0);
  EXPECT_GT(snap.state.time, 0.0);
  // The last good state: still at least 2 r_c thick, and loadable.
  const talus::dem::Rve restored = talus::dem::Rve::restore(snap.params, snap.state);
  EXPECT_GE(snap.state.L(2, 2), 2.0 * restored.cutoff());
}

TEST(RveCommand, UnknownKeyInFileIsNamedWithLine) {
  const fs::path out = fresh_dir("bad_unknown");
  const fs::path file = talus::test::scratch_dir("talus_test_rve_command") / "typo.toml";
  std::ofstream(file) << "[packing]\ncells = 2\n\n[loading]\nduraton = 1.0\n";
  expect_rejected(run_talus("rve '" + file.string() + "' --out '" + out.string() + "'"), out,
                  {"loading.duraton", "typo.toml:5"});
}

TEST(RveCommand, WrongTypeIsNamedWithLine) {
  const fs::path out = fresh_dir("bad_type");
  const fs::path file = talus::test::scratch_dir("talus_test_rve_command") / "wrong_type.toml";
  std::ofstream(file) << "# comment\n[packing]\ncells = \"six\"\n";
  expect_rejected(run_talus("rve '" + file.string() + "' --out '" + out.string() + "'"), out,
                  {"packing.cells", "wrong_type.toml:3"});
}

TEST(RveCommand, OutOfRangeValueIsNamed) {
  const fs::path out = fresh_dir("bad_range");
  expect_rejected(run_talus("rve '" + scene("simple_shear_864.toml") + "' --out '" + out.string() +
                        "' --set contact.friction=-0.5"),
                  out, {"contact.friction", "out of range"});
}

TEST(RveCommand, BadSetIsNamed) {
  const fs::path out = fresh_dir("bad_set");
  expect_rejected(run_talus("rve '" + scene("simple_shear_864.toml") + "' --out '" + out.string() +
                        "' --set loading.durashun=1"),
                  out, {"loading.durashun"});
  expect_rejected(run_talus("rve '" + scene("simple_shear_864.toml") + "' --out '" + out.string() +
                        "' --set loading.duration=fast"),
                  out, {"loading.duration"});
}

TEST(RveCommand, TimeStepAboveCriticalIsNamed) {
  const fs::path out = fresh_dir("bad_dt");
  expect_rejected(run_talus("rve '" + scene("simple_shear_864.toml") + "' --out '" + out.string() +
                        "' --set loading.dt=0.01"),
                  out, {"loading.dt", "critical"});
}

// One output interval is one advance() of int steps: 1e5 s at the seed dt is
// 2.7e9 steps. It must be refused up front, not overflow after writing files.
TEST(RveCommand, OutputIntervalOfMoreStepsThanAnIntIsNamed) {
  const fs::path out = fresh_dir("bad_every");
  expect_rejected(run_talus("rve '" + scene("simple_shear_864.toml") + "' --out '" + out.string() +
                        "' --set loading.duration=1e5 --set output.every=1e5"),
                  out, {"output.every"});
}

TEST(RveCommand, OverlappingPackingIsNamed) {
  const fs::path out = fresh_dir("bad_packing");
  expect_rejected(run_talus("rve '" + scene("simple_shear_864.toml") + "' --out '" + out.string() +
                        "' --set packing.diameter=0.3"),
                  out, {"packing.diameter"});
}

// ---- checkpoints and --restart ----

namespace {

std::string rows_text(const fs::path& csv) { return text_of(csv); }

// A dense 32-sphere FCC (2 x 2 x 2 cells in a 0.6 m box, porosity 0.38) whose
// contacts carry tangential springs within a few seconds of the seed shear.
const std::string kSmallDense = " --set packing.cells=2 --set packing.box=0.6 --set output.vtk=false";

}  // namespace

// The seed 864 shear run to t = 1.2 s (144 contacts with loaded springs then),
// continued once past the checkpoint to 1.4 s (as a run that went on and died),
// then restarted from the 1.2 s checkpoint to 1.6 s: stress.csv, rve.pvd and the
// last .vtu are byte for byte those of one uninterrupted 1.6 s run.
TEST(RveRestart, HalfwayRestartReproducesTheUninterruptedRunBitwise) {
  const std::string shear = "rve '" + scene("simple_shear_864.toml") + "' --set output.every=0.1";
  const fs::path ref = fresh_dir("restart_ref"), part = fresh_dir("restart_part");
  const Result r0 = run_talus(shear + " --out '" + ref.string() + "' --set loading.duration=1.6");
  ASSERT_EQ(r0.exit_code, 0) << r0.output;
  const Result r1 = run_talus(shear + " --out '" + part.string() + "' --set loading.duration=1.2");
  ASSERT_EQ(r1.exit_code, 0) << r1.output;
  const fs::path saved = part.parent_path() / "restart_part_1.2.h5";
  fs::copy_file(part / "checkpoint.h5", saved, fs::copy_options::overwrite_existing);
  const auto ckpt = talus::dem::io::read_rve_checkpoint(saved.string());
  EXPECT_EQ(ckpt.run.outputs, 12u);
  EXPECT_NEAR(ckpt.rve.state.time, 1.2, 3.688e-5);
  ASSERT_GT(ckpt.rve.state.history.size(), 0u) << "the checkpoint should hold loaded tangential springs";
  EXPECT_NE(ckpt.run.scene_toml.find("duration = 1.2"), std::string::npos) << ckpt.run.scene_toml;

  // Default output directory of a restart: the checkpoint's own.
  const Result r2 = run_talus(shear + " --restart '" + (part / "checkpoint.h5").string() + "' --set loading.duration=1.4");
  ASSERT_EQ(r2.exit_code, 0) << r2.output;
  EXPECT_EQ(read_csv(part / "stress.csv").rows.size(), 14u);
  const Result r3 = run_talus(shear + " --restart '" + saved.string() + "' --out '" + part.string() +
                              "' --set loading.duration=1.6");
  ASSERT_EQ(r3.exit_code, 0) << r3.output;
  EXPECT_EQ(rows_text(part / "stress.csv"), rows_text(ref / "stress.csv"));
  EXPECT_EQ(text_of(part / "rve.pvd"), text_of(ref / "rve.pvd"));
  EXPECT_EQ(text_of(part / "box.pvd"), text_of(ref / "box.pvd"));
  EXPECT_EQ(text_of(part / "rve_000016.vtu"), text_of(ref / "rve_000016.vtu"));
  EXPECT_EQ(check_particles_inside_box(part, 864), 17);
  const auto end = talus::dem::io::read_rve_checkpoint((part / "checkpoint.h5").string());
  EXPECT_EQ(end.run.outputs, 16u);
  EXPECT_EQ(end.rve.state.steps, talus::dem::io::read_rve_checkpoint((ref / "checkpoint.h5").string()).rve.state.steps);
}

// A long run killed (SIGKILL) after a few periodic checkpoints: its stress.csv
// holds rows past the last checkpoint, maybe a cut-off line. Restarting from the
// checkpoint to a later duration gives the stress.csv of one uninterrupted run.
TEST(RveRestart, KilledRunContinuesFromItsLastPeriodicCheckpoint) {
  const fs::path killed = fresh_dir("killed"), ref = fresh_dir("killed_ref");
  const std::string shear = "rve '" + scene("simple_shear_864.toml") + "'" + kSmallDense +
                            " --set output.every=0.1 --set output.checkpoint_every=1.0";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    if (std::freopen("/dev/null", "w", stdout) == nullptr || std::freopen("/dev/null", "w", stderr) == nullptr) _exit(99);
    const std::string scene_file = scene("simple_shear_864.toml");
    execl(TALUS_EXE, TALUS_EXE, "rve", scene_file.c_str(), "--out", killed.c_str(), "--set", "packing.cells=2",
          "--set", "packing.box=0.6", "--set", "output.vtk=false", "--set", "output.every=0.1", "--set",
          "output.checkpoint_every=1.0", "--set", "loading.duration=10000", static_cast<char*>(nullptr));
    _exit(98);
  }
  // Wait for a checkpoint at t >= 4 s (contacts with springs by then), then kill.
  double t_ckpt = 0.0;
  for (int k = 0; k < 3000 && t_ckpt < 4.0; ++k) {
    usleep(20000);
    if (fs::exists(killed / "checkpoint.h5")) t_ckpt = talus::dem::io::read_rve_file((killed / "checkpoint.h5").string()).state.time;
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_GE(t_ckpt, 4.0) << "no checkpoint past t = 4 s within 60 s";
  const auto ckpt = talus::dem::io::read_rve_checkpoint((killed / "checkpoint.h5").string());
  EXPECT_GT(ckpt.rve.state.history.size(), 0u);
  const double duration = std::ceil(ckpt.rve.state.time) + 1.5;
  const std::string set_duration = " --set loading.duration=" + std::to_string(duration);
  const Result r = run_talus(shear + " --restart '" + (killed / "checkpoint.h5").string() + "'" + set_duration);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Result r0 = run_talus(shear + " --out '" + ref.string() + "'" + set_duration);
  ASSERT_EQ(r0.exit_code, 0) << r0.output;
  EXPECT_EQ(text_of(killed / "stress.csv"), text_of(ref / "stress.csv"));
}

// A restart with another dt is allowed: outputs go on every output.every from the
// checkpoint, itself within half a step of a multiple of output.every.
TEST(RveRestart, NewTimeStepKeepsOutputsOnRoundTimes) {
  const fs::path out = fresh_dir("restart_dt");
  const std::string shear = "rve '" + scene("simple_shear_864.toml") + "'" + kSmallDense + " --set output.every=0.1";
  ASSERT_EQ(run_talus(shear + " --out '" + out.string() + "' --set loading.duration=0.5").exit_code, 0);
  const Result r = run_talus(shear + " --restart '" + (out / "checkpoint.h5").string() +
                             "' --set loading.duration=1.0 --set loading.dt=2.5e-5");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Csv csv = read_csv(out / "stress.csv");
  ASSERT_EQ(csv.rows.size(), 10u);
  // Before: within half a step of (k + 1) 0.1 s; after: half a new step of the
  // checkpoint time + j 0.1 s, so within half an old plus half a new step.
  for (std::size_t k = 0; k < csv.rows.size(); ++k)
    EXPECT_NEAR(csv.rows[k].at("t"), 0.1 * static_cast<double>(k + 1), 0.5 * 3.688e-5 + (k < 5 ? 0.0 : 0.5 * 2.5e-5))
        << k;
  // The last output is the duration's, not an extra one-step interval beside it.
  EXPECT_NEAR(csv.rows.back().at("t"), 1.0, 0.5 * 3.688e-5 + 0.5 * 2.5e-5);
  EXPECT_LT(csv.rows.back().at("t") - csv.rows[8].at("t"), 0.1 + 3.688e-5);
}

// output.every and output.checkpoint_every may change on a restart: from the checkpoint on, the
// rows and ParaView outputs are those a fresh run at the new interval writes after that time (the
// same steps: the same rows, bitwise), the .vtu files numbered on, each listed once in rve.pvd.
TEST(RveRestart, AChangedOutputIntervalWritesWhatAFreshRunAtThatIntervalWrites) {
  const fs::path dir = fresh_dir("restart_every"), fresh = fresh_dir("restart_every_fresh");
  const std::string shear = "rve '" + scene("simple_shear_864.toml") + "' --set packing.cells=2 --set packing.box=0.6";
  const std::string finer = " --set output.every=0.05 --set output.checkpoint_every=0.15 --set loading.duration=0.8";
  ASSERT_EQ(run_talus(shear + " --out '" + dir.string() + "' --set output.every=0.1 --set loading.duration=0.4").exit_code, 0);
  const Result r = run_talus(shear + finer + " --restart '" + (dir / "checkpoint.h5").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_EQ(run_talus(shear + finer + " --out '" + fresh.string() + "'").exit_code, 0);
  const Csv rows = read_csv(dir / "stress.csv"), expected = read_csv(fresh / "stress.csv");
  ASSERT_EQ(rows.rows.size(), 4u + 8u);  // 0.1 .. 0.4, then 0.45 .. 0.8
  // The checkpoint lies within half a step of 0.4 s: the rows after it are those past 0.425 s.
  const auto rows_after = [](const fs::path& csv, double t0) {
    std::istringstream in(text_of(csv));
    std::vector<std::string> out;
    std::string line;
    std::getline(in, line);  // the header
    while (std::getline(in, line))
      if (std::stod(line.substr(0, line.find(','))) > t0) out.push_back(line);
    return out;
  };
  EXPECT_EQ(rows_after(dir / "stress.csv", 0.425), rows_after(fresh / "stress.csv", 0.425));
  EXPECT_EQ(expected.rows.size(), 16u);
  const std::regex entry(R"re(timestep="([^"]+)"[^>]*file="([^"]+)")re");
  const std::string pvd = text_of(dir / "rve.pvd"), fresh_pvd = text_of(fresh / "rve.pvd");
  std::vector<std::string> times, fresh_times;
  std::size_t k = 0;
  for (auto it = std::sregex_iterator(pvd.begin(), pvd.end(), entry); it != std::sregex_iterator(); ++it, ++k) {
    times.push_back((*it)[1].str());
    char name[32];
    std::snprintf(name, sizeof name, "rve_%06zu.vtu", k);
    EXPECT_EQ((*it)[2].str(), name);
  }
  for (auto it = std::sregex_iterator(fresh_pvd.begin(), fresh_pvd.end(), entry); it != std::sregex_iterator(); ++it)
    if (std::stod((*it)[1].str()) > 0.425) fresh_times.push_back((*it)[1].str());
  ASSERT_EQ(times.size(), 5u + fresh_times.size()) << pvd;
  EXPECT_EQ(std::vector<std::string>(times.begin() + 5, times.end()), fresh_times);
  EXPECT_EQ(check_particles_inside_box(dir, 32), 13);
}

namespace {

// A finished small run whose checkpoint the bad-restart tests try to continue.
fs::path small_run(const std::string& name) {
  const fs::path out = fresh_dir(name);
  const Result r = run_talus("rve '" + scene("simple_shear_864.toml") + "'" + kSmallDense + " --out '" + out.string() +
                             "' --set loading.duration=0.2");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return out;
}

// Refused: non-zero exit, the messages named, the run's files untouched and no new directory.
void expect_restart_refused(const fs::path& run, const std::string& restart_args, const std::vector<std::string>& must_name) {
  const std::string csv_before = text_of(run / "stress.csv"), summary_before = text_of(run / "summary.json");
  // One directory per test: ctest -j runs the tests of this file side by side.
  const fs::path fresh =
      fresh_dir(std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_refused_out");
  const std::string base = "rve '" + scene("simple_shear_864.toml") + "'" + kSmallDense + " --set loading.duration=0.4 ";
  expect_rejected(run_talus(base + restart_args + " --out '" + fresh.string() + "'"), fresh, must_name);
  const Result r = run_talus(base + restart_args);  // into the checkpoint's own directory
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_EQ(text_of(run / "stress.csv"), csv_before);
  EXPECT_EQ(text_of(run / "summary.json"), summary_before);
}

}  // namespace

TEST(RveRestart, DifferentPackingIsRefusedNamingTheKey) {
  const fs::path run = small_run("refuse_packing");
  expect_restart_refused(run, "--restart '" + (run / "checkpoint.h5").string() + "' --set packing.cells=3",
                         {"packing.cells", "checkpoint.h5"});
}

TEST(RveRestart, DifferentMaterialIsRefusedNamingTheKey) {
  const fs::path run = small_run("refuse_material");
  expect_restart_refused(run, "--restart '" + (run / "checkpoint.h5").string() + "' --set material.density=2000",
                         {"material.density"});
  expect_restart_refused(run, "--restart '" + (run / "checkpoint.h5").string() + "' --set contact.friction=0.5",
                         {"contact.friction"});
}

TEST(RveRestart, MissingOrCorruptFileIsRefusedNamingIt) {
  const fs::path run = small_run("refuse_file");
  const fs::path missing = run / "no_such_checkpoint.h5";
  expect_restart_refused(run, "--restart '" + missing.string()+ "'",
                         {"no_such_checkpoint.h5", "does not exist"});
  const fs::path garbage = run / "garbage.h5";
  std::ofstream(garbage) << "this is not HDF5\n";
  expect_restart_refused(run, "--restart '" + garbage.string() + "'", {"garbage.h5"});
  // A truncated checkpoint (a copy cut in half).
  const std::string whole = text_of(run / "checkpoint.h5");
  const fs::path cut = run / "cut.h5";
  std::ofstream(cut, std::ios::binary) << whole.substr(0, whole.size() / 2);
  expect_restart_refused(run, "--restart '" + cut.string() + "'", {"cut.h5"});
}

TEST(RveRestart, DurationNotPastTheCheckpointIsRefused) {
  const fs::path run = small_run("refuse_duration");
  const fs::path fresh = fresh_dir("refuse_duration_out");
  expect_rejected(run_talus("rve '" + scene("simple_shear_864.toml") + "'" + kSmallDense + " --restart '" +
                            (run / "checkpoint.h5").string() + "' --set loading.duration=0.2 --out '" +
                            fresh.string() + "'"),
                  fresh, {"loading.duration", "nothing to continue"});
}

// The too-thin-box stop keeps the state of the last good step, inside an output
// interval: a restart with a gentler loading continues from it, keeping the rows
// written before and adding rows in time order.
TEST(RveRestart, ContinuesFromAStopInsideAnOutputInterval) {
  const fs::path out = fresh_dir("thin_restart");
  const std::string base = "rve '" + scene("simple_shear_864.toml") + "' --set packing.cells=2 --set output.vtk=false";
  const Result r = run_talus(base + " --out '" + out.string() + "' --set loading.duration=1.0"
                             " --set 'loading.velocity_gradient=[[0,0,0],[0,0,0],[0,0,-3.0]]'");
  ASSERT_EQ(r.exit_code, 3) << r.output;
  const std::string rows_before = text_of(out / "stress.csv");
  const auto ckpt = talus::dem::io::read_rve_checkpoint((out / "checkpoint.h5").string());
  ASSERT_GT(ckpt.run.last_row_time, 0.0);
  EXPECT_GT(ckpt.rve.state.time, ckpt.run.last_row_time);  // stopped inside the next interval
  const Result r2 = run_talus(base + " --restart '" + (out / "checkpoint.h5").string() +
                              "' --set loading.duration=1.0 --set 'loading.velocity_gradient=[[0,0,0],[0,0,0],[0,0,0]]'");
  ASSERT_EQ(r2.exit_code, 0) << r2.output;
  const std::string rows_after = text_of(out / "stress.csv");
  EXPECT_EQ(rows_after.substr(0, rows_before.size()), rows_before);
  const Csv csv = read_csv(out / "stress.csv");
  for (std::size_t k = 1; k < csv.rows.size(); ++k) EXPECT_GT(csv.rows[k].at("t"), csv.rows[k - 1].at("t"));
  EXPECT_NEAR(csv.rows.back().at("t"), 1.0, 3.688e-5);
  EXPECT_EQ(csv.rows.size(), 10u);  // the outputs at 0.1 ... 1.0 s, the interrupted one completed after the restart
}

// dv_x/dz = 5000 1/s at the seed dt: the high-rate guard stops the run (exit 3)
// naming the particle and a time step, with checkpoint.h5 of the last good state
// (here the start); with the suggested time step the same scene runs.
TEST(RveCommand, AbsurdShearRateStopsWithCheckpoint) {
  const fs::path out = fresh_dir("absurd_rate");
  const std::string absurd = "rve '" + scene("simple_shear_864.toml") + "'" + kSmallDense +
                             " --set loading.duration=0.01 --set output.every=0.001"
                             " --set 'loading.velocity_gradient=[[0,0,5000],[0,0,0],[0,0,0]]'";
  const Result r = run_talus(absurd + " --out '" + out.string() + "'");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  for (const char* s : {"particle ", "relative to the imposed flow", "m/s", "time step of at most", "checkpoint.h5"})
    EXPECT_NE(r.output.find(s), std::string::npos) << "'" << s << "' not in:\n" << r.output;
  const auto ckpt = talus::dem::io::read_rve_checkpoint((out / "checkpoint.h5").string());
  EXPECT_EQ(ckpt.rve.state.steps, 0u);
  EXPECT_EQ(ckpt.run.outputs, 0u);
  EXPECT_NE(text_of(out / "summary.json").find("\"status\": \"failed\""), std::string::npos);
  const std::smatch m = [&] {
    std::smatch found;
    std::regex_search(r.output, found, std::regex("time step of at most ([0-9.e+-]+) s"));
    return found;
  }();
  ASSERT_EQ(m.size(), 2u) << r.output;
  const fs::path ok = fresh_dir("absurd_rate_small_dt");
  const Result r2 = run_talus(absurd + " --out '" + ok.string() + "' --set loading.dt=" + m[1].str());
  // The suggested step resolves the flow; at 10⁴ × the seed rate the soft seed
  // springs then let collisions overlap past half a radius, which the overlap
  // guard stops (after 810 of 900 steps, measured): the flow guard never again.
  EXPECT_EQ(r2.output.find("relative to the imposed flow"), std::string::npos) << r2.output;
  if (r2.exit_code != 0) {
    EXPECT_EQ(r2.exit_code, 3) << r2.output;
    EXPECT_NE(r2.output.find("of the smaller radius"), std::string::npos) << r2.output;
  }
}

// A checkpoint that reads as HDF5 but holds an invalid state (a position set
// to NaN): refused naming the file and what is wrong, nothing written.
TEST(RveRestart, InvalidStateInTheCheckpointIsRefusedNamingIt) {
  const fs::path run = small_run("refuse_state");
  auto ckpt = talus::dem::io::read_rve_checkpoint((run / "checkpoint.h5").string());
  ckpt.rve.state.particles.x[7].x() = std::numeric_limits<double>::quiet_NaN();
  const fs::path bad = run / "nan_state.h5";
  talus::dem::io::write_rve_checkpoint(bad.string(), ckpt.rve.params, ckpt.rve.state, ckpt.run);
  expect_restart_refused(run, "--restart '" + bad.string() + "'", {"nan_state.h5", "'particles/x' of particle 7 is not finite"});
}

// ---- hostile input (issue 6): work, memory, limits, not-a-scene, empty strings ----
TEST(RveBadInput, WorkThatCannotFinishOrFitIsRefusedNamingTheKey) {
  const fs::path out = fresh_dir("bad_work");
  const std::string base = "rve '" + scene("simple_shear_864.toml") + "' --out '" + out.string() + "' ";
  // 2.7e19 steps overflowed the step count (0 steps, "completed") before.
  expect_rejected(run_talus(base + "--set loading.duration=1e15"), out, {"loading.duration", "never finish", "2.711e+19 steps"});
  expect_rejected(run_talus(base + "--set loading.dt=1e-300"), out, {"key 'loading.dt'", "never finish"});
  // A random packing of tiny spheres: the placement grid alone would need ~192 TB.
  const std::string random = "rve '" + scene("complex_loading_463.toml") + "' --out '" + out.string() + "' ";
  expect_rejected(run_talus(random + "--set packing.diameter_min=1e-4 --set packing.diameter_max=1e-4"), out,
                  {"packing.diameter_max", "of memory, more than the"});
  // The keys of the other packing type are refused, not ignored: FCC has no count, random no cells.
  expect_rejected(run_talus(base + "--set packing.count=100"), out, {"key 'packing.count'", "random only"});
  expect_rejected(run_talus(random + "--set packing.cells=3"), out, {"key 'packing.cells'", "fcc only"});
  // A skin wider than the box allows (exit 1 and a 300-digit number before): the limit is printed.
  expect_rejected(run_talus(base + "--set neighbour.skin=1e300"), out, {"key 'neighbour.skin'", "use at most 0.8 m"});
}

TEST(RveBadInput, ThePrintedCriticalStepCanBeUsedVerbatim) {
  const fs::path out = fresh_dir("critical_verbatim");
  const std::string base = "rve '" + scene("simple_shear_864.toml") + "'" + kSmallDense + " --out '" + out.string() + "' ";
  const Result refused = run_talus(base + "--set loading.dt=0.05 --set output.every=0.1");
  expect_rejected(refused, out, {"key 'loading.dt'", "use at most "});
  std::smatch m;
  ASSERT_TRUE(std::regex_search(refused.output, m, std::regex("use at most ([0-9.e+-]+)"))) << refused.output;
  const std::string limit = m[1];
  EXPECT_LE(limit.size(), 12u) << "a %g-style figure, not 15 digits: " << limit;
  const Result r = run_talus(base + "--set loading.dt=" + limit + " --set output.every=0.1 --set loading.duration=0.1");
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

TEST(RveBadInput, NotASceneAndEmptyStringsAreRefused) {
  const fs::path out = fresh_dir("not_a_scene");
  const fs::path empty = talus::test::scratch_dir("talus_test_rve_command") / "empty.toml";
  std::ofstream(empty).close();
  for (const std::string& target : {std::string("/dev/null"), empty.string(), fs::temp_directory_path().string()})
    expect_rejected(run_talus("rve '" + target + "' --out '" + out.string() + "'"), out, {target});
  expect_rejected(run_talus("rve '" + scene("simple_shear_864.toml") + "' --out ''"), out, {"--out: must not be empty"});
  expect_rejected(run_talus("rve '" + scene("simple_shear_864.toml") + "' --out '" + out.string() + "' --restart ''"), out,
                  {"--restart: must not be empty"});
  // CLI usage errors are bad input too (CLI11 said 106/109/114).
  expect_rejected(run_talus("rve '" + scene("simple_shear_864.toml") + "' --out '" + out.string() + "' --bogus"), out,
                  {"--bogus"});
  expect_rejected(run_talus("rve"), out, {"scene is required"});
  expect_rejected(run_talus("rve '" + scene("simple_shear_864.toml") + "' --out '" + out.string() + "' --set '[[x]]'"), out,
                  {"--set"});
}

// ---- the output directory of a fresh run ----
// --overwrite removes what a talus run wrote there (its manifest, talus_manifest.txt),
// nothing else: a file with talus's name that no run wrote refuses it, named, untouched.
TEST(RveOutput, AUsedDirectoryIsRefusedUnlessOverwriteWhichRemovesOnlyWhatTalusWrote) {
  const fs::path out = fresh_dir("used_dir");
  const std::string run = "rve '" + scene("simple_shear_864.toml") + "'" + kSmallDense + " --set loading.duration=0.2 --out '" +
                          out.string() + "'";
  ASSERT_EQ(run_talus(run + " --set output.vtk=true").exit_code, 0);
  ASSERT_TRUE(fs::exists(out / "rve.pvd"));
  std::ofstream(out / "notes.txt") << "mine";
  const std::string summary = text_of(out / "summary.json");
  const Result refused = run_talus(run);
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("holds an earlier run"), std::string::npos) << refused.output;
  EXPECT_NE(refused.output.find("--overwrite"), std::string::npos) << refused.output;
  EXPECT_EQ(text_of(out / "summary.json"), summary);
  std::ofstream(out / "rve_000099.vtu") << "mine too";
  const Result blocked = run_talus(run + " --overwrite");
  EXPECT_EQ(blocked.exit_code, 2) << blocked.output;
  EXPECT_NE(blocked.output.find("rve_000099.vtu has a name talus writes and no talus run wrote it"), std::string::npos)
      << blocked.output;
  EXPECT_EQ(text_of(out / "rve_000099.vtu"), "mine too");
  EXPECT_EQ(text_of(out / "summary.json"), summary);
  fs::remove(out / "rve_000099.vtu");
  const Result again = run_talus(run + " --overwrite");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  for (const auto& e : fs::directory_iterator(out))  // the first run's ParaView files: listed, removed
    EXPECT_EQ(e.path().extension().string().find("vt"), std::string::npos) << e.path();
  EXPECT_FALSE(fs::exists(out / "rve.pvd"));
  EXPECT_EQ(text_of(out / "notes.txt"), "mine");  // not talus's: kept
  EXPECT_EQ(read_csv(out / "stress.csv").rows.size(), 2u);
}

// ---- checkpoints read as strictly as scenes ----
namespace {
// Rewrites the checkpoint of `run` after `edit` changed it.
template <class Edit>
fs::path edited_checkpoint(const fs::path& run, const std::string& name, const Edit& edit) {
  auto c = talus::dem::io::read_rve_checkpoint((run / "checkpoint.h5").string());
  edit(c);
  const fs::path file = run.parent_path() / (name + ".h5");
  talus::dem::io::write_rve_checkpoint(file.string(), c.rve.params, c.rve.state, c.run);
  return file;
}
}  // namespace

TEST(RveRestart, ACheckpointCutEditedOrWithAHugeScheduleIsRefused) {
  const fs::path run = small_run("refuse_edited");
  // Every particle dataset cut to 10 rows (a consistent file, so only the scene can tell).
  const fs::path cut = edited_checkpoint(run, "cut10", [](talus::dem::io::RveCheckpoint& c) {
    auto& s = c.rve.state;
    for (auto* v : {&s.particles.x, &s.particles.v, &s.particles.omega, &s.particles.force, &s.particles.torque, &s.x_at_build})
      v->resize(10);
    for (auto* v : {&s.particles.radius, &s.particles.mass, &s.particles.inertia}) v->edit().resize(10);
    std::erase_if(s.history, [](const auto& h) { return h.j >= 10; });
  });
  expect_restart_refused(run, "--restart '" + cut.string() + "'", {"holds 10 particles", "makes 32"});
  // A schedule origin past the state (hung the output schedule before).
  const fs::path huge = edited_checkpoint(run, "huge_schedule", [](talus::dem::io::RveCheckpoint& c) {
    c.run.schedule_step = std::uint64_t{1} << 62;
  });
  expect_restart_refused(run, "--restart '" + huge.string() + "'", {"run/schedule_step", "lies past the state's step"});
  // kn edited in the stored parameters, the stored scene left alone.
  const fs::path kn = edited_checkpoint(run, "edited_kn", [](talus::dem::io::RveCheckpoint& c) { c.rve.params.contact.kn *= 2; });
  expect_restart_refused(run, "--restart '" + kn.string() + "'", {"contact.kn: the checkpoint was made with 4e+07, the scene says 2e+07"});
  // A finite spin no guarded run reaches, and an edited friction (issue 6, hostile pass).
  const fs::path spin = edited_checkpoint(run, "huge_spin", [](talus::dem::io::RveCheckpoint& c) {
    c.rve.state.particles.omega[2].x() = -1e308;
  });
  expect_restart_refused(run, "--restart '" + spin.string() + "'",
                         {"'particles/omega' of particle 2 turns its surface by", "high-rate guard"});
  const fs::path mu = edited_checkpoint(run, "edited_mu", [](talus::dem::io::RveCheckpoint& c) {
    c.rve.params.contact.friction = 0.5;
  });
  expect_restart_refused(run, "--restart '" + mu.string() + "'",
                         {"contact.friction: the checkpoint was made with 0.5, the scene says 0.3"});
  // Another kn in the scene than the checkpoint's (also for keys outside the old prefix list).
  expect_restart_refused(run, "--restart '" + (run / "checkpoint.h5").string() + "' --set contact.kn=3e7",
                         {"key 'contact.kn'", "in the run being continued"});
}

// A tangential spring 1e6 x (issue 12: it ran into "time step too large?"): checked against
// mu f_n at the overlap of the stored positions, named with the file, the entry, the pair and
// the bound. The small packing compressed by 8 % (its 6 % gap closed) holds loaded springs.
TEST(RveRestart, ACorruptSpringIsRefusedNamingItAndTheBound) {
  const fs::path run = fresh_dir("corrupt_spring");
  const Result r = run_talus("rve '" + scene("simple_shear_864.toml") + "'" + kSmallDense + " --out '" + run.string() +
                             "' --set loading.duration=0.2 --set output.every=0.1"
                             " --set 'loading.velocity_gradient=[[-0.4,0,0.5],[0,-0.4,0],[0,0,-0.4]]'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const fs::path spring = edited_checkpoint(run, "huge_spring", [](talus::dem::io::RveCheckpoint& c) {
    ASSERT_FALSE(c.rve.state.history.empty()) << "the checkpoint should hold loaded springs";
    c.rve.state.history[0].force *= 1e6;
  });
  const std::string shear = " --set 'loading.velocity_gradient=[[-0.4,0,0.5],[0,-0.4,0],[0,0,-0.4]]'";
  expect_restart_refused(run, "--restart '" + spring.string() + "'" + shear,
                         {"huge_spring.h5", "'history' entry 0 (pair ", "more than the mu f_n = "});
}

TEST(RveRestart, AMissingOrEmptiedStressCsvIsRefusedInTheRunsDirectory) {
  const fs::path run = small_run("csv_lost");
  const std::string base = "rve '" + scene("simple_shear_864.toml") + "'" + kSmallDense + " --set loading.duration=0.4 ";
  const std::string restart = "--restart '" + (run / "checkpoint.h5").string() + "'";
  const std::string csv = text_of(run / "stress.csv");
  fs::remove(run / "stress.csv");
  Result r = run_talus(base + restart);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("stress.csv' is missing"), std::string::npos) << r.output;
  std::ofstream(run / "stress.csv") << csv.substr(0, csv.find('\n') + 1);  // header only
  r = run_talus(base + restart);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("does not belong to the run"), std::string::npos) << r.output;
  // Into a new directory it is allowed, and said: the new stress.csv starts at the checkpoint.
  const fs::path elsewhere = fresh_dir("csv_lost_elsewhere");
  r = run_talus(base + restart + " --out '" + elsewhere.string() + "'");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("starts at the checkpoint"), std::string::npos) << r.output;
  EXPECT_EQ(read_csv(elsewhere / "stress.csv").rows.size(), 2u);
}

// ---- SIGINT / SIGTERM end a run cleanly ----
namespace {
// Starts a long small run into `out`, signals it once it has written a row, returns its exit status.
int interrupted_run(const fs::path& out, int signal, std::string& log) {
  const fs::path log_file = out.parent_path() / (out.filename().string() + ".log");
  const pid_t pid = fork();
  if (pid == 0) {
    if (std::freopen(log_file.c_str(), "w", stderr) == nullptr || std::freopen("/dev/null", "w", stdout) == nullptr)
      _exit(99);
    const std::string scene_file = scene("simple_shear_864.toml");
    execl(TALUS_EXE, TALUS_EXE, "rve", scene_file.c_str(), "--out", out.c_str(), "--set", "packing.cells=2", "--set",
          "packing.box=0.6", "--set", "output.vtk=false", "--set", "output.every=0.1", "--set",
          "loading.duration=10000", static_cast<char*>(nullptr));
    _exit(98);
  }
  for (int k = 0; k < 3000 && read_csv(out / "stress.csv").rows.size() < 3; ++k) usleep(20000);
  kill(pid, signal);
  int status = 0;
  waitpid(pid, &status, 0);
  log = text_of(log_file);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}
}  // namespace

TEST(RveInterrupt, SigintAndSigtermWriteACheckpointAndTheRestartCommand) {
  for (const int signal : {SIGINT, SIGTERM}) {
    const fs::path out = fresh_dir(signal == SIGINT ? "sigint" : "sigterm");
    std::string log;
    EXPECT_EQ(interrupted_run(out, signal, log), 128 + signal) << log;
    EXPECT_NE(log.find(signal == SIGINT ? "interrupted by SIGINT" : "interrupted by SIGTERM"), std::string::npos) << log;
    EXPECT_NE(log.find("continue with talus rve"), std::string::npos) << log;
    EXPECT_NE(log.find("--restart " + (out / "checkpoint.h5").string()), std::string::npos) << log;
    EXPECT_NE(text_of(out / "summary.json").find("\"status\": \"interrupted\""), std::string::npos);
    // The checkpoint is the state of the last row: a restart continues exactly there.
    const auto c = talus::dem::io::read_rve_checkpoint((out / "checkpoint.h5").string());
    EXPECT_EQ(c.run.last_row_time, c.rve.state.time);
    EXPECT_EQ(read_csv(out / "stress.csv").rows.size(), c.run.outputs);
  }
  // Continued with the printed command (and a duration), the interrupted run writes the
  // stress.csv of one uninterrupted run, byte for byte.
  const fs::path out = talus::test::scratch_dir("talus_test_rve_command") / "sigint", ref = fresh_dir("sigint_ref");
  const double t = talus::dem::io::read_rve_checkpoint((out / "checkpoint.h5").string()).rve.state.time;
  const std::string sets = kSmallDense + " --set output.every=0.1 --set loading.duration=" + std::to_string(std::ceil(t) + 0.5);
  const std::string shear = "rve '" + scene("simple_shear_864.toml") + "'" + sets;
  const Result r = run_talus(shear + " --restart '" + (out / "checkpoint.h5").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_EQ(run_talus(shear + " --out '" + ref.string() + "'").exit_code, 0);
  EXPECT_EQ(text_of(out / "stress.csv"), text_of(ref / "stress.csv"));
}

TEST(RveBadInput, AnArrayOfTablesWhereATableIsExpectedIsExitTwo) {
  const fs::path out = fresh_dir("array_of_tables");
  const fs::path file = talus::test::scratch_dir("talus_test_rve_command") / "array_of_tables.toml";
  std::ofstream(file) << "[[packing]]\ntype = \"fcc\"\n";  // "stoul" and exit 1 before
  expect_rejected(run_talus("rve '" + file.string() + "' --out '" + out.string() + "'"), out,
                  {"array_of_tables.toml:1: key 'packing': expected one table [packing]"});
}
