// Bounded fuzzing of the loaders through the real executable: mutated scene files
// (talus rve, talus run) and mutated checkpoints (RVE checkpoint.h5, MPM
// checkpoint_final.h5) must never crash (a signal) or hang, and every refusal is
// an exit status 1 or 2 with a message on stderr. A mutant that is still a valid
// input may run (exit 0) or stop on numerical trouble (exit 3, the documented
// stop). Fixed seed and count; TALUS_FUZZ_SEED and TALUS_FUZZ_COUNT (cases per
// test) override them for long runs. Findings are kept in
// <build>/tests/fuzz/cases/<test>/case_N (input, mutation log, stderr).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <limits>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "tests/fuzz/mutate_hdf5.hpp"
#include "tests/fuzz/mutate_text.hpp"
#include "tests/fuzz/subprocess.hpp"
#include "tests/small_packing.hpp"

namespace {

namespace fs = std::filesystem;
using namespace talus::fuzz;

// Small valid scenes: every key written out, so mutations reach all of them, and
// each run takes well under a second.
constexpr const char* kRveFcc = R"(
[packing]
type = "fcc"
box = 0.8
cells = 2
diameter = 0.2
[material]
density = 2650.0
[contact]
normal = "hertz"
kn = 2.0e7
tangential = "history"
kt = 2.0e6
friction = 0.3
normal_damping = 1.0
tangential_damping = 1.0
[damping]
coefficient = 20.0
reference = "mean_flow"
[neighbour]
skin = 0.02
[loading]
velocity_gradient = [[0.0, 0.0, 0.5], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
duration = 0.02
dt = 3.688e-5
[output]
every = 0.01
vtk = true
checkpoint_every = 0.01
)";

constexpr const char* kRveRandom = R"(
[packing]
type = "random"
box = 1.0
count = 20
diameter_min = 0.19
diameter_max = 0.28
seed = 3
[contact]
normal = "linear"
kn = 1.0e6
tangential = "none"
[loading]
velocity_gradient = [[-0.03, 0.0, 1.5], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
duration = 0.01
dt = 1.0e-4
[output]
every = 0.005
vtk = false
checkpoint_every = 0.0
)";

constexpr const char* kRun2d = R"(
[time]
duration = 0.02
cfl = 0.5
dt_max = 0.01
[output]
every = 0.01
checkpoint_every = 0.01
[grid]
dimension = 2
origin = [0.0, 0.0]
spacing = [0.1]
cells = [10, 6]
[mpm]
shape_function = "bspline2"
scheme = "musl"
flip = 0.99
gravity = [0.0, -9.81]
damping = 0.0
[boundary.y_min]
type = "friction"
friction = 0.4
[boundary.x_max]
type = "free"
[parallel]
rebalance_every = 5
[[materials]]
name = "sand"
type = "drucker_prager"
youngs_modulus = 2.0e6
poisson_ratio = 0.3
friction_angle = 30.0
dilatancy_angle = 0.0
cohesion = 0.0
cone = "plane_strain"
[[materials]]
name = "rubber"
type = "linear_elastic"
youngs_modulus = 1.0e6
poisson_ratio = 0.25
[[bodies]]
shape = "box"
min = [0.0, 0.0]
max = [0.3, 0.4]
material = "sand"
density = 1800.0
points_per_cell = 2
[[bodies]]
shape = "polygon"
vertices = [0.5, 0.0, 0.8, 0.0, 0.5, 0.3]
material = "rubber"
density = 1000.0
points_per_cell = 2
velocity = [-0.5, 0.0]
)";

constexpr const char* kRun3d = R"(
[time]
duration = 0.01
cfl = 0.5
[output]
every = 0.005
checkpoint_every = 0.005
[grid]
dimension = 3
origin = [0.0, 0.0, 0.0]
spacing = [0.1, 0.1, 0.1]
cells = [4, 4, 4]
[mpm]
shape_function = "linear"
scheme = "usl"
[[materials]]
name = "block"
type = "linear_elastic"
youngs_modulus = 1.0e6
poisson_ratio = 0.3
[[bodies]]
shape = "box"
min = [0.0, 0.0, 0.0]
max = [0.2, 0.2, 0.2]
material = "block"
density = 1000.0
points_per_cell = 2
velocity_profile = "quarter_sine_x"
velocity = [0.1, 0.0, 0.0]
)";

// MPM x DEM (issue 12): 16 RVE-backed points of 100 spheres, a few steps. The packing
// file is prepared once per campaign and named by packing_file (appended by coupled_scene).
const std::string kCoupled = R"(
[time]
duration = 0.002
cfl = 0.4
[output]
every = 0.001
checkpoint_every = 0.001
[grid]
dimension = 2
origin = [0.0, 0.0]
spacing = [0.0125]
cells = [12, 8]
[boundary]
x_min = { type = "slip" }
y_min = { type = "slip" }
[[bodies]]
shape = "box"
min = [0.0, 0.0]
max = [0.05, 0.05]
material = "sand"
points_per_cell = 1
[[materials]]
name = "sand"
type = "dem_rve"
[materials.rve.packing]
)" + std::string(talus::test::kSmallPackingKeys) + R"([materials.rve.contact]
normal = "linear"
kn = 1.0e3
tangential = "history"
kt = 5.0e2
friction = 0.5
[materials.rve.damping]
coefficient = 0.005
[materials.rve]
time_scale = 2.0
dt_fraction = 0.3
random_rotation = true
)";

// A valid run takes < 1 s here (Release) and a few seconds under the sanitizers.
constexpr double kLimitSeconds = 30.0;

std::uint64_t env_or(const char* name, std::uint64_t fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? std::stoull(v) : fallback;
}

void write_file(const fs::path& file, const std::string& text) {
  std::ofstream(file, std::ios::binary) << text;
}

std::string read_file(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string last_line(const std::string& text) {
  const auto end = text.find_last_not_of("\n ");
  if (end == std::string::npos) return "";
  const auto start = text.rfind('\n', end);
  return text.substr(start == std::string::npos ? 0 : start + 1, end + 1 - (start == std::string::npos ? 0 : start + 1));
}

// argv of `talus <args>`.
std::vector<std::string> talus_argv(const std::vector<std::string>& args) {
  std::vector<std::string> argv{TALUS_EXE};
  argv.insert(argv.end(), args.begin(), args.end());
  return argv;
}

// One test's campaign: its directory, its generator, its tally of outcomes and findings.
class Campaign {
 public:
  explicit Campaign(const std::string& name)
      : dir_(fs::path(TALUS_FUZZ_DIR) / name),
        seed_(env_or("TALUS_FUZZ_SEED", 20261215)),
        count_(env_or("TALUS_FUZZ_COUNT", 0)) {
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  std::uint64_t count(std::uint64_t fallback) const { return count_ > 0 ? count_ : fallback; }
  const fs::path& dir() const { return dir_; }
  // Each case its own generator, so a finding replays from (seed, test, case) alone.
  Rng rng_for(std::uint64_t k) const {
    std::seed_seq seq{seed_, std::hash<std::string>{}(dir_.filename().string()), k};
    return Rng(seq);
  }
  fs::path case_dir(std::uint64_t k) const {
    const fs::path d = dir_ / ("case_" + std::to_string(k));
    fs::create_directories(d);
    return d;
  }

  // Runs `args` (argv after the executable) for case `k` and judges the outcome;
  // a passing case's directory is removed, a finding's is kept with its log.
  void run_case(std::uint64_t k, const std::vector<std::string>& args, const std::string& log) {
    const fs::path d = case_dir(k);
    const std::vector<std::string> argv = talus_argv(args);
    const Outcome out = run_with_limit(argv, d / "stderr.txt", kLimitSeconds);
    ++tally_[out.describe()];
    if (out.exit_code == 1) exit1_.insert(last_line(out.stderr_text).substr(0, 160));
    if (out.exit_code == 0) accepted_ += "case " + std::to_string(k) + ":\n" + log;
    const bool message = out.stderr_text.find_first_not_of(" \n\t") != std::string::npos;
    const bool ok = !out.timed_out && out.signal == 0 &&
                    (out.exit_code == 0 || ((out.exit_code == 1 || out.exit_code == 2 || out.exit_code == 3) && message));
    if (ok) {
      fs::remove_all(d);
      return;
    }
    std::string command;
    for (const auto& a : argv) command += a + " ";
    write_file(d / "mutation.txt", log + "command: " + command + "\n");
    findings_ += "case " + std::to_string(k) + ": " + out.describe() + (message ? "" : ", no message on stderr") +
                 "\n  command: " + command + "\n" + log + "  stderr (end): " +
                 out.stderr_text.substr(out.stderr_text.size() > 600 ? out.stderr_text.size() - 600 : 0) + "\n";
  }

  // Runs count(fallback) cases, case k with the argv `args_of(k, rng, log)` gives (it writes
  // the case's mutant, drawing from the case's own generator and logging the mutation), and
  // reports.
  template <class ArgsOf>
  void run_cases(std::uint64_t fallback, ArgsOf&& args_of) {
    const std::uint64_t n = count(fallback);
    for (std::uint64_t k = 0; k < n; ++k) {
      Rng rng = rng_for(k);
      std::string log;
      const std::vector<std::string> args = args_of(k, rng, log);
      run_case(k, args, log);
    }
    report(n);
  }

  // Prints the tally (seen in the CTest log) and fails with every finding.
  void report(std::uint64_t cases) const {
    std::string t;
    for (const auto& [what, n] : tally_) t += "  " + what + ": " + std::to_string(n) + "\n";
    std::cout << cases << " cases, seed " << seed_ << ", outcomes:\n" << t;
    // Exit 1 is for files and the machine, exit 2 for bad input: listed, for the reader to judge.
    if (!exit1_.empty()) std::cout << "exit 1 messages (last lines):\n";
    for (const auto& m : exit1_) std::cout << "  " << m << "\n";
    // Mutants that ran: many are harmless (a flipped bit in a comment); the rest are inputs
    // a stricter loader should refuse.
    if (!accepted_.empty()) std::cout << "mutants that ran (exit 0):\n" << accepted_;
    EXPECT_TRUE(findings_.empty()) << "inputs kept in " << dir_.string() << "\n" << findings_;
  }

 private:
  fs::path dir_;
  std::uint64_t seed_, count_;
  std::map<std::string, int> tally_;
  std::set<std::string> exit1_;
  std::string accepted_;
  std::string findings_;
};

// A checkpoint to mutate, from a short valid run of `args` into `dir`/base.
fs::path base_checkpoint(const Campaign& c, const std::vector<std::string>& args, const std::string& file) {
  std::vector<std::string> argv = talus_argv(args);
  argv.insert(argv.end(), {"--out", (c.dir() / "base").string()});
  fs::create_directories(c.dir() / "base");
  const Outcome out = run_with_limit(argv, c.dir() / "base_stderr.txt", kLimitSeconds);
  EXPECT_EQ(out.describe(), "exit 0") << out.stderr_text;
  const fs::path ckpt = c.dir() / "base" / file;
  EXPECT_TRUE(fs::exists(ckpt)) << ckpt;
  return ckpt;
}

// The case's copy of `ckpt`, mutated: raw bytes one time in three (HDF5's own
// checks), else a dataset or attribute through the HDF5 API (talus's checks).
fs::path mutated_checkpoint(const fs::path& ckpt, const fs::path& dir, Rng& rng, std::string& log) {
  const fs::path copy = dir / ckpt.filename();
  if (pick(rng, 3) == 0) {
    write_file(copy, mutate_bytes(read_file(ckpt), rng, log));
  } else {
    fs::copy_file(ckpt, copy, fs::copy_options::overwrite_existing);
    mutate_hdf5(copy, rng, log);
  }
  return copy;
}

TEST(Fuzz, RveScenes) {
  Campaign c("rve_scenes");
  c.run_cases(60, [&](std::uint64_t k, Rng& rng, std::string& log) {
    const fs::path scene = c.case_dir(k) / "scene.toml";
    const std::string text = mutate_toml(k % 2 ? kRveRandom : kRveFcc, rng, log);
    write_file(scene, text);
    std::vector<std::string> args{"rve", scene.string(), "--out", (c.case_dir(k) / "out").string()};
    // A scene whose duration was cut or deleted runs the default 20 s: valid, but minutes long.
    if (text.find("\nduration = ") == std::string::npos) args.insert(args.end(), {"--set", "loading.duration=0.02"});
    return args;
  });
}

TEST(Fuzz, RunScenes) {
  Campaign c("run_scenes");
  c.run_cases(24, [&](std::uint64_t k, Rng& rng, std::string& log) {
    const fs::path scene = c.case_dir(k) / "scene.toml";
    write_file(scene, mutate_toml(k % 3 == 2 ? kRun3d : kRun2d, rng, log));
    return std::vector<std::string>{"run", scene.string(), "--out", (c.case_dir(k) / "out").string()};
  });
}

// Mutated copies of the checkpoint `file` of a short run of `scene_text` (command
// `command`), each restarted with `--set extend` into its own directory.
void checkpoint_campaign(Campaign& c, const char* scene_text, const std::string& command, const std::string& file,
                         const std::string& extend, std::uint64_t default_count) {
  const fs::path scene = c.dir() / "scene.toml";
  write_file(scene, scene_text);
  const fs::path ckpt = base_checkpoint(c, {command, scene.string()}, file);
  if (::testing::Test::HasFailure()) return;
  c.run_cases(default_count, [&](std::uint64_t k, Rng& rng, std::string& log) {
    const fs::path copy = mutated_checkpoint(ckpt, c.case_dir(k), rng, log);
    return std::vector<std::string>{command, scene.string(), "--restart", copy.string(),
                                    "--out", (c.case_dir(k) / "out").string(), "--set", extend};
  });
}

// The coupled scene with its packing file, prepared once into the campaign's directory.
std::string coupled_scene(const Campaign& c) {
  const fs::path scene = c.dir() / "prepare.toml", packing = c.dir() / "packing.h5";
  write_file(scene, kCoupled);
  const Outcome out = run_with_limit(talus_argv({"prepare", scene.string(), "--out", packing.string()}),
                                     c.dir() / "prepare_stderr.txt", kLimitSeconds);
  EXPECT_EQ(out.describe(), "exit 0") << out.stderr_text;
  return std::string(kCoupled) + "packing_file = \"" + packing.string() + "\"\n";
}

// Issue 12: mutated prepared packings (the cache every dem_rve run reads).
TEST(Fuzz, PackingFiles) {
  Campaign c("packing_files");
  const std::string text = coupled_scene(c);
  if (HasFailure()) return;
  const fs::path scene = c.dir() / "scene.toml";
  write_file(scene, kCoupled);  // without packing_file: each case names its mutant
  c.run_cases(12, [&](std::uint64_t k, Rng& rng, std::string& log) {
    const fs::path copy = mutated_checkpoint(c.dir() / "packing.h5", c.case_dir(k), rng, log);
    return std::vector<std::string>{"run", scene.string(), "--out", (c.case_dir(k) / "out").string(), "--set",
                                    "materials.0.rve.packing_file=\"" + copy.string() + "\""};
  });
}

// Issue 12: mutated coupled checkpoints (RVE images inside /packed/bytes, the points, the schedule).
TEST(Fuzz, CoupledCheckpoints) {
  Campaign c("coupled_checkpoints");
  const std::string text = coupled_scene(c);
  if (HasFailure()) return;
  checkpoint_campaign(c, text.c_str(), "run", "checkpoint_final.h5", "time.duration=0.003", 12);
}

TEST(Fuzz, RveCheckpoints) {
  Campaign c("rve_checkpoints");
  checkpoint_campaign(c, kRveFcc, "rve", "checkpoint.h5", "loading.duration=0.03", 40);
}

TEST(Fuzz, RunCheckpoints) {
  Campaign c("run_checkpoints");
  checkpoint_campaign(c, kRun2d, "run", "checkpoint_final.h5", "time.duration=0.03", 24);
}

// Issue 6 §2 kept closed: a value no run can write (NaN, +-1e308, a negative mass)
// in a named dataset, or a stored parameter other than the scene's, must be refused:
// exit 2, a message naming it, nothing written. Stricter than "no crash" above.
struct Edit {
  std::string dataset;
  std::size_t element;
  double value;       // NaN: the element's own value times `scale`
  std::string names;  // what the message must contain
  double scale = 1.0;
  long from = -1;     // >= 0: the value of element `from` (a duplicate)
};

void expect_each_refused(Campaign& c, const fs::path& ckpt, const std::vector<Edit>& edits,
                         const std::function<std::vector<std::string>(const fs::path&, const fs::path&)>& restart) {
  for (std::size_t k = 0; k < edits.size(); ++k) {
    const Edit& e = edits[k];
    const fs::path d = c.case_dir(k), copy = d / ckpt.filename();
    fs::copy_file(ckpt, copy, fs::copy_options::overwrite_existing);
    const double value = e.from >= 0        ? get_element(copy, e.dataset, static_cast<std::size_t>(e.from))
                         : e.scale != 1.0 ? e.scale * get_element(copy, e.dataset, e.element)
                                          : e.value;
    set_element(copy, e.dataset, e.element, value);
    const Outcome out = run_with_limit(talus_argv(restart(copy, d / "out")), d / "stderr.txt", kLimitSeconds);
    const std::string what = e.dataset + "[" + std::to_string(e.element) + "] = " + std::to_string(value);
    EXPECT_EQ(out.describe(), "exit 2") << what << "\n" << out.stderr_text;
    EXPECT_NE(out.stderr_text.find(e.names), std::string::npos) << what << ": expected '" << e.names << "' in\n"
                                                                << out.stderr_text;
    EXPECT_FALSE(fs::exists(d / "out")) << what;
  }
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(Fuzz, RveCheckpointValuesRefused) {
  Campaign c("rve_checkpoint_values");
  const fs::path scene = c.dir() / "scene.toml";
  write_file(scene, kRveFcc);
  const fs::path ckpt = base_checkpoint(c, {"rve", scene.string()}, "checkpoint.h5");
  if (HasFailure()) return;
  std::vector<Edit> edits;
  for (const char* v : {"particles/v", "particles/omega", "particles/force", "particles/torque"})
    for (double value : {kNaN, 1e308, -1e308}) edits.push_back({v, 4, value, std::string("'") + v + "'"});
  // A finite spin that only looks plausible: its surface would travel 0.37 m per step, more
  // than a radius (0.1 m), which no run under the high-rate guard produces.
  edits.push_back({"particles/omega", 7, 1e5, "'particles/omega'"});
  edits.push_back({"particles/x", 0, kNaN, "'particles/x'"});
  for (double value : {1e308, -1e308}) edits.push_back({"particles/x", 0, value, "outside the box"});
  for (const char* v : {"particles/radius", "particles/mass", "particles/inertia"})
    for (double value : {kNaN, -1.0, 0.0}) edits.push_back({v, 3, value, std::string("'") + v + "'"});
  for (double value : {kNaN, -1.0}) edits.push_back({"L", 0, value, "'L'"});
  edits.push_back({"L0", 4, kNaN, "'L0'"});
  for (double value : {kNaN, -1.0}) edits.push_back({"time", 0, value, "'time'"});
  edits.push_back({"energy_kinetic", 0, -1e308, "'energy_kinetic'"});
  edits.push_back({"energy_friction", 0, kNaN, "'energy_friction'"});
  // Stored parameters changed (x 1.5): named by the scene key they came from.
  for (const auto& [dataset, key] : std::vector<std::pair<std::string, std::string>>{
           {"params/kn", "contact.kn"}, {"params/kt", "contact.kt"}, {"params/friction", "contact.friction"},
           {"params/normal_damping", "contact.normal_damping"},
           {"params/tangential_damping", "contact.tangential_damping"}, {"params/damping", "damping.coefficient"},
           {"params/skin", "neighbour.skin"}})
    edits.push_back({dataset, 0, 0.0, key + ": the checkpoint was made with", 1.5});
  expect_each_refused(c, ckpt, edits, [&](const fs::path& copy, const fs::path& out) {
    return std::vector<std::string>{"rve", scene.string(), "--restart", copy.string(), "--out", out.string(),
                                    "--set", "loading.duration=0.03"};
  });
  if (!HasFailure()) fs::remove_all(c.dir());
}

TEST(Fuzz, RunCheckpointValuesRefused) {
  Campaign c("run_checkpoint_values");
  const fs::path scene = c.dir() / "scene.toml";
  write_file(scene, kRun2d);
  const fs::path ckpt = base_checkpoint(c, {"run", scene.string()}, "checkpoint_final.h5");
  if (HasFailure()) return;
  std::vector<Edit> edits;
  for (const char* v : {"/points/mass", "/points/volume"})
    for (double value : {kNaN, -1.0, 0.0, 1e308}) edits.push_back({v, 5, value, v});
  for (const char* v : {"/points/position", "/points/velocity", "/points/stress"})
    for (double value : {kNaN, 1e308, -1e308}) edits.push_back({v, 3, value, v});
  edits.push_back({"/points/id", 1, 0.0, "/points/id", 1.0, 0});  // the id of row 0 twice
  expect_each_refused(c, ckpt, edits, [&](const fs::path& copy, const fs::path& out) {
    return std::vector<std::string>{"run", scene.string(), "--restart", copy.string(), "--out", out.string(),
                                    "--set", "time.duration=0.03"};
  });
  if (!HasFailure()) fs::remove_all(c.dir());
}

}  // namespace
