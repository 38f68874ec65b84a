// talus study end to end: a two-configuration RVE size sweep (32 and 256 spheres of the
// dense FCC seed packing at the same solid fraction), its table, plots, resume, and the
// study-file errors that must exit 2 naming the key.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "tests/talus_process.hpp"

namespace fs = std::filesystem;
using talus::test::run_talus;
using talus::test::text_of;

namespace {

const fs::path kWork = TEST_WORK_DIR;

// The study tests that run many Drucker-Prager columns run them ten times softer than
// column_2d_dp.toml (the former soft packing's twin): the CFL step is 3x longer, and what they
// test is the study's bookkeeping, not the column.
const std::string kSoftColumn = "materials.0.youngs_modulus=4.24e5";

// The 1372 seed packing's density (box 2 m for 7 cells) at 2 and 4 cells; 0.6 s of
// dv_x/dz = 2 1/s (strain 1.2, stressed from the first contact), the window its second half.
std::string size_study(const std::string& extra = "") {
  return "command = \"rve\"\n"
         "base = \"" TALUS_SOURCE_DIR "/cases/rve/simple_shear_1372.toml\"\n"
         "set = [\"loading.duration=0.6\", \"output.every=0.01\", \"output.vtk=false\", \"packing.jitter=0.0005\",\n"
         "       \"output.checkpoint_every=0.3\", \"loading.velocity_gradient=[[0,0,2.0],[0,0,0],[0,0,0]]\"]\n"
         "combine = \"zip\"\n"
         "quantities = [\"pressure\", \"mu\", \"coordination\"]\n"
         "window = [0.3, 0.6]\n"
         "blocks = 5\n" +
         extra +
         "[[sweep]]\nkey = \"packing.cells\"\nvalues = [2, 4]\n"
         "[[sweep]]\nkey = \"packing.box\"\nvalues = [0.5714285714285714, 1.1428571428571428]\n"
         "[reference]\n\"packing.cells\" = 4\n\"packing.box\" = 1.1428571428571428\n";
}

fs::path write(const std::string& name, const std::string& text) {
  fs::create_directories(kWork);
  std::ofstream(kWork / name) << text;
  return kWork / name;
}

std::vector<std::map<std::string, std::string>> read_csv(const fs::path& file, std::vector<std::string>* header) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  auto split = [](const std::string& l) {
    std::vector<std::string> v;
    std::stringstream s(l);
    for (std::string c; std::getline(s, c, ',');) v.push_back(c);
    return v;
  };
  *header = split(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    const auto cells = split(line);
    std::map<std::string, std::string> r;
    for (std::size_t i = 0; i < header->size() && i < cells.size(); ++i) r[(*header)[i]] = cells[i];
    rows.push_back(r);
  }
  return rows;
}

void check_table() {
  std::vector<std::string> header;
  const auto rows = read_csv(kWork / "size" / "study.csv", &header);
  ASSERT_EQ(rows.size(), 2u);
  for (const char* col : {"run", "configuration", "repeat", "seed", "reference", "packing.cells", "packing.box",
                          "pressure", "pressure_error_bar", "pressure_error_vs_reference", "pressure_relative_error",
                          "mu", "mu_error_bar", "coordination", "wall_seconds", "cpu_seconds", "particle_steps",
                          "peak_memory_bytes"})
    EXPECT_NE(std::find(header.begin(), header.end(), col), header.end()) << col;
  EXPECT_EQ(rows[0].at("packing.cells"), "2");
  EXPECT_EQ(rows[1].at("reference"), "1");
  // The reference's error against itself is zero; particle-steps are the runs' (32 and 256 spheres).
  EXPECT_EQ(std::stod(rows[1].at("pressure_error_vs_reference")), 0.0);
  const double steps = std::round(0.6 / 3.688e-5);
  EXPECT_NEAR(std::stod(rows[0].at("particle_steps")), 32 * steps, 32 * 2.0);
  EXPECT_NEAR(std::stod(rows[1].at("particle_steps")), 256 * steps, 256 * 2.0);
  for (const auto& r : rows) EXPECT_GT(std::stod(r.at("cpu_seconds")), 0.0);
}

void check_scatter_falls_with_size() {
  std::vector<std::string> header;
  const auto rows = read_csv(kWork / "size" / "study.csv", &header);
  ASSERT_EQ(rows.size(), 2u);
  // The RVE's stress is a sum over its contacts: its fluctuations about the mean fall like
  // 1/sqrt(N) (8x the spheres: ~2.8x less). Asserted: the relative block-averaged error
  // bar of p of 256 spheres is below that of 32.
  auto relative = [&](const auto& r) { return std::stod(r.at("pressure_error_bar")) / std::stod(r.at("pressure")); };
  EXPECT_GT(std::stod(rows[0].at("pressure")), 0.0);
  EXPECT_LT(relative(rows[1]), relative(rows[0]));
}

void check_plots() {
  for (const char* f : {"study.json", "study_pressure.png", "study_mu.png", "study_coordination.png"}) {
    ASSERT_TRUE(fs::is_regular_file(kWork / "size" / f)) << f;
    EXPECT_GT(fs::file_size(kWork / "size" / f), 1000u) << f;
  }
  const std::string png = text_of(kWork / "size" / "study_pressure.png");
  EXPECT_EQ(png.substr(1, 3), "PNG");
  // scripts/study_lines.py: the size line's plot and the Markdown table, its values those of study.csv.
  const auto lines = run_talus("/usr/bin/python3", "'" TALUS_SOURCE_DIR "/scripts/study_lines.py' '" +
                                                       (kWork / "size").string() + "' '" + (kWork / "size" / "lines.png").string() +
                                                       "' --line packing.cells=c000,c001 --quantities mu,pressure",
                               kWork / "size_lines.log");
  ASSERT_EQ(lines.exit_code, 0) << lines.output;
  EXPECT_EQ(text_of(kWork / "size" / "lines.png").substr(1, 3), "PNG");
  std::vector<std::string> header;
  const auto rows = read_csv(kWork / "size" / "study.csv", &header);
  char mu[32];
  std::snprintf(mu, sizeof mu, "| %.4g ± ", std::stod(rows.at(0).at("mu")));  // c000: one run, its block error bar
  EXPECT_NE(lines.output.find("| c000 | 2 | "), std::string::npos) << lines.output;
  EXPECT_NE(lines.output.find(mu), std::string::npos) << mu << "\n" << lines.output;
  EXPECT_NE(lines.output.find("| c001 (reference) | 4 | "), std::string::npos) << lines.output;
}

void check_resume() {
  const fs::path study = kWork / "size.toml", out = kWork / "size";
  const std::string cost_before = text_of(out / "runs" / "c000" / "study_cost.csv");
  const auto again = run_talus(TALUS_EXE, "study '" + study.string() + "' --out '" + out.string() + "' --resume",
                               kWork / "size_resume.log");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("2 already done"), std::string::npos) << again.output;
  EXPECT_EQ(again.output.find("talus study: start"), std::string::npos) << again.output;
  EXPECT_EQ(text_of(out / "runs" / "c000" / "study_cost.csv"), cost_before);  // no attempt added
  const auto fresh = run_talus(TALUS_EXE, "study '" + study.string() + "' --out '" + out.string() + "'",
                               kWork / "size_fresh.log");
  EXPECT_EQ(fresh.exit_code, 2);
  EXPECT_NE(fresh.output.find("--resume"), std::string::npos) << fresh.output;
}

// The 1-based line of `text` that holds `needle` (0: none).
long line_of(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  return at == std::string::npos ? 0 : 1 + long(std::count(text.begin(), text.begin() + long(at), '\n'));
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
  return text;
}

// study_plan.json names runs relative to the study directory, so a copy resumes; an older
// talus's plan (absolute paths, possibly of the directory it was copied from) is read and
// rewritten; appended zipped rows run alone; any other change is refused naming the line.
void check_copy_legacy_and_append() {
  const fs::path study = kWork / "size.toml", original = kWork / "size", copy = kWork / "size_copy";
  const std::string plan = text_of(original / "study_plan.json");
  EXPECT_NE(plan.find("\"dir\": \"runs/c000\""), std::string::npos) << plan;
  EXPECT_EQ(plan.find((kWork / "size" / "runs").string()), std::string::npos) << "no path into the study directory:\n" << plan;
  fs::remove_all(copy);
  fs::copy(original, copy, fs::copy_options::recursive);
  const auto resume = [&](const fs::path& file, const std::string& log) {
    return run_talus(TALUS_EXE, "study '" + file.string() + "' --out '" + copy.string() + "' --resume", kWork / log);
  };
  const auto moved = resume(study, "size_copy.log");
  ASSERT_EQ(moved.exit_code, 0) << moved.output;
  EXPECT_NE(moved.output.find("2 already done"), std::string::npos) << moved.output;
  EXPECT_EQ(moved.output.find("talus study: start"), std::string::npos) << moved.output;

  // The plan as the talus before this one wrote it for the original directory (absolute paths).
  const std::string legacy = replaced(replaced(plan, "\"dir\": \"runs/", "\"dir\": \"" + original.string() + "/runs/"),
                                      ", \"packing\": \"\"", "");
  ASSERT_NE(legacy, plan);
  std::ofstream(copy / "study_plan.json") << legacy;
  const auto old = resume(study, "size_copy_legacy.log");
  ASSERT_EQ(old.exit_code, 0) << old.output;
  EXPECT_NE(old.output.find("older talus in " + original.string()), std::string::npos) << old.output;
  EXPECT_NE(old.output.find("2 already done"), std::string::npos) << old.output;
  EXPECT_EQ(text_of(copy / "study_plan.json"), plan) << "rewritten with relative paths";

  // A third zipped row (2 cells in a looser box) runs alone; the two finished runs keep theirs.
  // First as a second lane would see it while another talus study runs it (its study_running
  // names a live process, here this test): skipped; --only names runs of the study or exit 2.
  const std::string cost_before = text_of(copy / "runs" / "c000" / "study_cost.csv");
  std::string three = replaced(size_study(), "values = [2, 4]", "values = [2, 4, 2]");
  three = replaced(three, "1.1428571428571428]", "1.1428571428571428, 0.6]");
  const fs::path three_file = write("size_three.toml", three);
  auto lane = [&](const std::string& only, const std::string& log) {
    return run_talus(TALUS_EXE, "study '" + three_file.string() + "' --out '" + copy.string() + "' --resume --only " + only,
                     kWork / log);
  };
  const auto unknown = lane("c009", "size_copy_only_unknown.log");
  EXPECT_EQ(unknown.exit_code, 2) << unknown.output;
  EXPECT_NE(unknown.output.find("--only c009"), std::string::npos) << unknown.output;
  fs::create_directories(copy / "runs" / "c002");
  std::ofstream(copy / "runs" / "c002" / "study_running") << getpid() << "\n";
  const auto busy = lane("c002", "size_copy_busy.log");
  EXPECT_NE(busy.output.find("appends 1 run(s)"), std::string::npos) << busy.output;
  EXPECT_NE(busy.output.find("c002 is being run by another talus study"), std::string::npos) << busy.output;
  EXPECT_EQ(busy.output.find("talus study: start"), std::string::npos) << busy.output;
  fs::remove(copy / "runs" / "c002" / "study_running");
  const auto appended = lane("c002", "size_copy_append.log");
  ASSERT_EQ(appended.exit_code, 0) << appended.output;
  EXPECT_NE(appended.output.find("start c002"), std::string::npos) << appended.output;
  EXPECT_EQ(appended.output.find("start c000"), std::string::npos) << appended.output;
  EXPECT_EQ(text_of(copy / "runs" / "c000" / "study_cost.csv"), cost_before);
  std::vector<std::string> header;
  EXPECT_EQ(read_csv(copy / "study.csv", &header).size(), 3u);

  // A changed value is another study: refused, naming the line that differs.
  const auto changed = resume(write("size_changed.toml", replaced(three, "1.1428571428571428, 0.6]", "1.1428571428571428, 0.65]")),
                              "size_copy_changed.log");
  EXPECT_EQ(changed.exit_code, 2) << changed.output;
  EXPECT_NE(changed.output.find("has changed"), std::string::npos) << changed.output;
  EXPECT_NE(changed.output.find("stored:"), std::string::npos) << changed.output;
  const fs::path changed_file = kWork / "size_changed.toml";
  const std::string where = changed_file.string() + ":" + std::to_string(line_of(text_of(changed_file), "key = \"packing.box\"")) +
                            ": packing.box: ";
  EXPECT_NE(changed.output.find(where), std::string::npos) << where << "\n" << changed.output;
}

// One run of the study (each ctest test is its own process: one test, so it runs once).
TEST(SizeStudy, TableTrendPlotsAndResume) {
  fs::remove_all(kWork / "size");
  const fs::path study = write("size.toml", size_study());
  const auto first = run_talus(TALUS_EXE, "study '" + study.string() + "' --out '" + (kWork / "size").string() + "'",
                               kWork / "size_first.log");
  ASSERT_EQ(first.exit_code, 0) << first.output;
  {
    SCOPED_TRACE("study.csv: one row per configuration, the quantities and the costs");
    check_table();
  }
  {
    SCOPED_TRACE("more particles scatter the steady stress less");
    check_scatter_falls_with_size();
  }
  {
    SCOPED_TRACE("plots and study.json");
    check_plots();
  }
  {
    SCOPED_TRACE("resume does no work; a fresh study into the directory is refused");
    check_resume();
  }
  {
    SCOPED_TRACE("a copied study resumes, an older plan is read, appended rows run alone");
    check_copy_legacy_and_append();
  }
}

// A bad study file exits 2 before anything runs, naming the key (and, with `line`, "FILE:LINE: KEY").
void expect_refused(const std::string& name, const std::string& text, const std::string& key, long line = 0) {
  const fs::path study = write(name + ".toml", text);
  fs::remove_all(kWork / name);
  const auto r = run_talus(TALUS_EXE, "study '" + study.string() + "' --out '" + (kWork / name).string() + "'",
                           kWork / (name + ".log"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(key), std::string::npos) << r.output;
  if (line > 0) {
    EXPECT_NE(r.output.find(study.string() + ":" + std::to_string(line) + ": " + key), std::string::npos) << r.output;
  }
  EXPECT_FALSE(fs::exists(kWork / name)) << "nothing may be written, not even the study directory";
}

TEST(StudyFile, UnknownKeyIsRefusedByName) {
  expect_refused("unknown", size_study("repeets = 3\n"), "repeets");
  std::string bad = size_study();
  bad.replace(bad.find("output.vtk=false"), 16, "output.vtkk=false");
  expect_refused("unknown_scene_key", bad, "output.vtkk");
}

// A swept or `set` key the scene refuses names the study file's line where it was written.
TEST(StudyFile, ASceneKeyTheBaseRefusesNamesItsLineInTheStudyFile) {
  std::string swept = replaced(size_study(), "key = \"packing.cells\"", "key = \"packing.cellz\"");
  swept = replaced(swept, "\"packing.cells\" = 4", "\"packing.cellz\" = 4");
  expect_refused("unknown_swept_key", swept, "packing.cellz", line_of(swept, "key = \"packing.cellz\""));
  // contact.rolling_friction belongs to rolling = elastic_plastic, which the base does not declare.
  const std::string effect = replaced(size_study(), "\"packing.jitter=0.0005\",", "\"packing.jitter=0.0005\",\n  \"contact.rolling_friction=0.1\",");
  expect_refused("undeclared_effect", effect, "contact.rolling_friction", line_of(effect, "contact.rolling_friction=0.1"));
  const std::string type = replaced(size_study(), "values = [0.5714285714285714, 1.1428571428571428]",
                                    "values = [\"narrow\", 1.1428571428571428]");
  expect_refused("non_numeric_value", type, "packing.box", line_of(type, "key = \"packing.box\""));
}

TEST(StudyFile, ZippedSweepsOfUnequalLengthAreRefusedByName) {
  const std::string bad = replaced(size_study(), "values = [2, 4]", "values = [2, 4, 6]");
  expect_refused("unequal_zip", bad, "sweep (key packing.box)", line_of(bad, "values = [0.5714285714285714"));
}

TEST(StudyFile, ANonNumericRangeIsRefusedByName) {
  const std::string bad = replaced(size_study(), "values = [2, 4]", "from = \"two\"\nto = 4\ncount = 2");
  expect_refused("non_numeric_range", bad, "sweep (key packing.cells).from", line_of(bad, "from = \"two\""));
}

TEST(StudyFile, EmptySweepIsRefusedByName) {
  std::string bad = size_study();
  bad.replace(bad.find("values = [2, 4]"), 15, "values = []");
  expect_refused("empty", bad, "sweep (key packing.cells).values");
}

TEST(StudyFile, ReferenceOutsideTheSweepIsRefusedByName) {
  std::string bad = size_study();
  bad.replace(bad.find("\"packing.cells\" = 4"), 19, "\"packing.cells\" = 6");
  expect_refused("reference", bad, "reference.packing.cells");
}

}  // namespace

namespace {
// talus study --extract on a finished run: the Drucker-Prager column (0.7 CPU s) cut at 0.3 s.
TEST(StudyExtract, WritesTheProfileTheHistoryAndThePlot) {
  const fs::path run = kWork / "extract_dp";
  fs::remove_all(run);
  const auto r = run_talus(TALUS_EXE, "run '" TALUS_SOURCE_DIR "/cases/collapse/column_2d_dp.toml' --out '" +
                                          run.string() + "' --set time.duration=0.3",
                           kWork / "extract_run.log");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto e = run_talus(TALUS_EXE, "study --extract '" + run.string() + "'", kWork / "extract.log");
  ASSERT_EQ(e.exit_code, 0) << e.output;
  EXPECT_NE(e.output.find("run-out (L_inf - L0)/L0"), std::string::npos) << e.output;
  EXPECT_EQ(text_of(run / "extract_profile.png").substr(1, 3), "PNG");
  std::vector<std::string> header;
  const auto history = read_csv(run / "extract_history.csv", &header);
  ASSERT_GE(history.size(), 2u);
  // At t = 0 the column is the 0.1 m x 0.2 m body filled with points on the 12.5 mm spacing:
  // front and axis height are its edges exactly (a point centre plus half a spacing).
  EXPECT_NEAR(std::stod(history[0].at("front")), 0.1, 1e-9);
  EXPECT_NEAR(std::stod(history[0].at("axis_height")), 0.2, 1e-9);
  EXPECT_EQ(std::stod(history[0].at("max_speed")), 0.0);
  // The final profile holds the column's area L0 H0 = 0.02 m^2: the points keep their volume
  // (Drucker-Prager without dilatancy) and h(x) is their top envelope, which can be off by up
  // to half a spacing over the ~0.35 m deposit (6e-3 m / 0.35 m x 0.35 m = 2.2e-3 m^2, 11 %).
  const auto profile = read_csv(run / "extract_profile.csv", &header);
  double area = 0.0;
  for (const auto& row : profile) area += 0.0125 * std::stod(row.at("h"));
  EXPECT_NEAR(area, 0.02, 0.11 * 0.02);
}
}  // namespace

namespace {
// The three ways to combine sweeps, on the Drucker-Prager column cut at 0.01 s (a second a run).
std::vector<std::map<std::string, std::string>> combined(const std::string& name, const std::string& combine) {
  const fs::path study = write(name + ".toml", "command = \"run\"\n"
                                               "base = \"" TALUS_SOURCE_DIR "/cases/collapse/column_2d_dp.toml\"\n"
                                               "set = [\"time.duration=0.01\"]\n"
                                               "collapse = [0.1, 0.2]\nquantities = [\"runout\"]\n"
                                               "combine = \"" + combine + "\"\n"
                                               "[[sweep]]\nkey = \"materials.0.friction_angle\"\nvalues = [20.0, 22.0, 24.0]\n"
                                               "[[sweep]]\nkey = \"bodies.0.points_per_cell\"\nvalues = [1, 2]\n"
                                               "[reference]\n\"materials.0.friction_angle\" = 22.0\n"
                                               "\"bodies.0.points_per_cell\" = 2\n");
  fs::remove_all(kWork / name);
  const auto r = run_talus(TALUS_EXE, "study '" + study.string() + "' --out '" + (kWork / name).string() + "'",
                           kWork / (name + ".log"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  std::vector<std::string> header;
  return read_csv(kWork / name / "study.csv", &header);
}

std::set<std::string> settings(const std::vector<std::map<std::string, std::string>>& rows) {
  std::set<std::string> s;
  for (const auto& r : rows) s.insert(r.at("materials.0.friction_angle") + "/" + r.at("bodies.0.points_per_cell"));
  return s;
}

TEST(StudyCombine, ProductZipAndOneAtATime) {
  const auto product = combined("product", "product");
  EXPECT_EQ(product.size(), 6u);
  EXPECT_EQ(settings(product).size(), 6u);
  // One at a time: the reference (22/2), then each key alone at the other's reference value.
  EXPECT_EQ(settings(combined("one", "one_at_a_time")),
            (std::set<std::string>{"22.0/2", "20.0/2", "24.0/2", "22.0/1"}));
}
}  // namespace

namespace {
// The Drucker-Prager column cut at 0.3 s (0.25 s after the gate opens) at two friction angles: a
// second or so a study.
fs::path dp_study(const std::string& name, double other_angle, double reference_angle) {
  return write(name + ".toml", "command = \"run\"\n"
                               "base = \"" TALUS_SOURCE_DIR "/cases/collapse/column_2d_dp.toml\"\n"
                               "set = [\"time.duration=0.3\", \"" + kSoftColumn + "\"]\n"
                               "collapse = [0.1, 0.2]\nquantities = [\"runout\", \"profile_l2\", \"front_travel\", "
                               "\"displacement_max\"]\n"
                               "[[sweep]]\nkey = \"materials.0.friction_angle\"\nvalues = [22.0, " +
                                   std::to_string(other_angle) + "]\n[reference]\n\"materials.0.friction_angle\" = " +
                                   std::to_string(reference_angle) + "\n");
}

double quantity_of(const std::string& study, const std::string& angle_prefix, const std::string& q = "runout") {
  std::vector<std::string> header;
  for (const auto& r : read_csv(kWork / study / "study.csv", &header))
    if (r.at("materials.0.friction_angle").rfind(angle_prefix, 0) == 0) return std::stod(r.at(q));
  ADD_FAILURE() << study << ": no row at " << angle_prefix;
  return NAN;
}
double runout_of(const std::string& study, const std::string& angle_prefix) { return quantity_of(study, angle_prefix); }

// study_report.py DIR --with OTHER: the other study's runs measured against DIR's reference
// (study 4's Drucker-Prager column on study 2's plots), not against their own; and
// study_profiles.py drawing runs of both on one plot.
TEST(StudyReport, WithDrawsAnotherStudyAgainstThisStudysReference) {
  for (const auto& [name, other, ref] : {std::tuple{"with_a", 26.0, 22.0}, std::tuple{"with_b", 30.0, 30.0}}) {
    fs::remove_all(kWork / name);
    const auto r = run_talus(TALUS_EXE, "study '" + dp_study(name, other, ref).string() + "' --out '" +
                                            (kWork / name).string() + "'",
                             kWork / (std::string(name) + ".log"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  const fs::path png = kWork / "with_a" / "study_runout.png";
  const auto alone = fs::file_size(png);
  const auto r = run_talus("/usr/bin/python3", "'" TALUS_SOURCE_DIR "/scripts/study_report.py' '" +
                                                   (kWork / "with_a").string() + "' --with '" +
                                                   (kWork / "with_b").string() + "'",
                           kWork / "with_report.log");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(fs::file_size(png), alone) << "the plot gains the other study's points";
  const std::string json = text_of(kWork / "with_a" / "study.json");
  ASSERT_NE(json.find("\"with\""), std::string::npos) << json;
  const std::string with = json.substr(json.find("\"with\""));
  // with_b's 22-degree run is the same deterministic run as with_a's reference: error 0 in
  // run-out and profile; its 30-degree run is off by the difference the two tables show
  // (with_b's own table has it at 0: its own reference).
  auto error_of = [&](std::size_t entry, const std::string& q) {
    const std::size_t at = with.find("\"" + q + "\"", entry);
    const std::size_t e = with.find("\"error_vs_reference\":", at);
    return std::stod(with.substr(e + 21));
  };
  const std::size_t first = with.find("\"configuration\": \"c000\""), second = with.find("\"configuration\": \"c001\"");
  ASSERT_NE(first, std::string::npos);
  ASSERT_NE(second, std::string::npos);
  EXPECT_EQ(error_of(first, "runout"), 0.0);
  EXPECT_EQ(error_of(first, "profile_l2"), 0.0);
  // front_travel (first and last .pvtu) is the run-out (final checkpoint) times L0 = 0.1 m: the column's
  // front starts at x = L0 exactly. The point at the final front started inside the column, so some
  // point moved at least that far: displacement_max >= front_travel.
  for (const char* angle : {"22", "26"}) {
    const double travel = quantity_of("with_a", angle, "front_travel");
    EXPECT_NEAR(travel, 0.1 * runout_of("with_a", angle), 1e-12) << angle;
    EXPECT_GT(travel, 0.0) << angle;
    EXPECT_GE(quantity_of("with_a", angle, "displacement_max"), travel) << angle;
  }
  const double expected = std::abs(runout_of("with_b", "30") - runout_of("with_a", "22"));
  EXPECT_GT(expected, 0.0) << "30 and 22 degrees must run out differently by 0.3 s";
  EXPECT_NEAR(error_of(second, "runout"), expected, 1e-12 * (1 + expected));
  // study_profiles.py: the final deposits of runs of both studies on one plot.
  const fs::path profiles = kWork / "with_profiles.png";
  fs::remove(profiles);
  const auto p = run_talus("/usr/bin/python3", "'" TALUS_SOURCE_DIR "/scripts/study_profiles.py' '" + profiles.string() +
                                                   "' '" + (kWork / "with_a" / "runs" / "c000").string() + "=22 deg' '" +
                                                   (kWork / "with_b" / "runs" / "c001").string() + "'",
                           kWork / "with_profiles.log");
  ASSERT_EQ(p.exit_code, 0) << p.output;
  EXPECT_NE(p.output.find("2 runs"), std::string::npos) << p.output;
  EXPECT_EQ(text_of(profiles).substr(1, 3), "PNG");
  const auto bad = run_talus("/usr/bin/python3", "'" TALUS_SOURCE_DIR "/scripts/study_report.py' '" +
                                                     (kWork / "with_a").string() + "' --width x",
                             kWork / "with_bad.log");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("usage"), std::string::npos) << bad.output;
}
}  // namespace

namespace {
// --plan: each run's projected work (the ETA's weight), one line per run; nothing is written.
std::map<std::string, double> planned_work(const std::string& name, const std::string& text) {
  const fs::path study = write(name + ".toml", text);
  fs::remove_all(kWork / name);
  const auto r = run_talus(TALUS_EXE, "study '" + study.string() + "' --out '" + (kWork / name).string() + "' --plan",
                           kWork / (name + ".log"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::exists(kWork / name)) << "--plan writes nothing";
  std::map<std::string, double> work;
  std::stringstream lines(r.output);
  for (std::string line; std::getline(lines, line);) {
    std::stringstream words(line);  // "  c003 (reference)  1.2e+08  9 %  key=value, ..."
    std::string run, weight;
    if (line.rfind("  c", 0) != 0 || !(words >> run >> weight)) continue;
    if (weight == "(reference)") words >> weight;
    work[run] = std::stod(weight);
  }
  return work;
}

// The weights of a run study follow what a run costs: RVE particle-steps go as RVE-backed points
// x spheres per RVE / time_scale / DEM step, the step as dt_fraction / sqrt(kn) (the contact's
// period); points as the cells across squared. Without RVEs, point-steps at a CFL step: points /
// spacing. (Only the plan is made: no packing is prepared, nothing runs.)
TEST(StudyPlan, RunWeightsFollowPointsSpheresTimeScaleAndStep) {
  const auto rve = planned_work(
      "plan_rve", "command = \"run\"\nbase = \"" TALUS_SOURCE_DIR "/cases/collapse/column_2d.toml\"\n"
                  "collapse = [0.1, 0.2]\nquantities = [\"runout\"]\ncombine = \"zip\"\n"
                  "[[sweep]]\nkey = \"materials.0.rve.time_scale\"\nvalues = [2.0, 4.0, 2.0, 2.0, 2.0, 2.0]\n"
                  "[[sweep]]\nkey = \"materials.0.rve.packing.count\"\nvalues = [100, 100, 200, 100, 100, 100]\n"
                  "[[sweep]]\nkey = \"grid.spacing\"\nvalues = [[0.0125], [0.0125], [0.0125], [0.00625], [0.0125], [0.0125]]\n"
                  "[[sweep]]\nkey = \"grid.cells\"\nvalues = [[40, 20], [40, 20], [40, 20], [80, 40], [40, 20], [40, 20]]\n"
                  "[[sweep]]\nkey = \"materials.0.rve.contact.kn\"\nvalues = [1e3, 1e3, 1e3, 1e3, 1e4, 1e3]\n"
                  "[[sweep]]\nkey = \"materials.0.rve.dt_fraction\"\nvalues = [0.3, 0.3, 0.3, 0.3, 0.3, 0.15]\n"
                  "[reference]\n\"materials.0.rve.time_scale\" = 2.0\n\"materials.0.rve.packing.count\" = 100\n"
                  "\"grid.spacing\" = [0.0125]\n\"grid.cells\" = [40, 20]\n\"materials.0.rve.contact.kn\" = 1e3\n"
                  "\"materials.0.rve.dt_fraction\" = 0.3\n");
  ASSERT_EQ(rve.size(), 6u);
  const double base = rve.at("c000");
  const auto ratio = [&](const std::map<std::string, double>& w, const std::string& run, double expected) {
    EXPECT_NEAR(w.at(run) / base, expected, 2e-5 * expected) << run;  // --plan prints 6 significant digits
  };
  ratio(rve, "c001", 0.5);              // time_scale 4 against 2
  ratio(rve, "c002", 2.0);              // 200 spheres
  ratio(rve, "c003", 4.0);              // 16 cells across: 4x the points
  ratio(rve, "c004", std::sqrt(10.0));  // kn x 10: sqrt(10) more DEM steps
  ratio(rve, "c005", 2.0);              // half the step
  const auto dp = planned_work(
      "plan_dp", "command = \"run\"\nbase = \"" TALUS_SOURCE_DIR "/cases/collapse/column_2d_dp.toml\"\n"
                 "collapse = [0.1, 0.2]\nquantities = [\"runout\"]\ncombine = \"zip\"\n"
                 "[[sweep]]\nkey = \"grid.spacing\"\nvalues = [[0.0125], [0.00625]]\n"
                 "[[sweep]]\nkey = \"grid.cells\"\nvalues = [[80, 20], [160, 40]]\n"
                 "[reference]\n\"grid.spacing\" = [0.00625]\n\"grid.cells\" = [160, 40]\n");
  ASSERT_EQ(dp.size(), 2u);
  EXPECT_NEAR(dp.at("c001") / dp.at("c000"), 8.0, 8.0 * 2e-5);  // 4x the points, half the step
}

// The processes whose parent is `parent` (named `name`, when given), from /proc.
std::vector<pid_t> children_of(pid_t parent, const std::string& name = "") {
  std::vector<pid_t> out;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string pid = e.path().filename().string();
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    const std::string stat = text_of(e.path() / "stat");  // "pid (comm) state ppid ..."
    const auto open = stat.find('('), close = stat.rfind(')');
    if (open == std::string::npos || close == std::string::npos) continue;
    std::istringstream rest(stat.substr(close + 1));
    char state = 0;
    long ppid = 0;
    rest >> state >> ppid;
    if (ppid == parent && (name.empty() || stat.substr(open + 1, close - open - 1) == name)) out.push_back(std::stoi(pid));
  }
  return out;
}

// The system call the main thread of `pid` is blocked in (/proc/PID/syscall), -1 when it runs or
// the file cannot be read.
long blocked_in(pid_t pid) {
  std::istringstream call(text_of(fs::path("/proc") / std::to_string(pid) / "syscall"));
  long number = -1;
  return call >> number ? number : -1;
}
// Is it blocked in sleep(3)?
bool in_sleep(pid_t pid) { return blocked_in(pid) == SYS_clock_nanosleep || blocked_in(pid) == SYS_nanosleep; }

// Polls `done` every 10 ms while `alive` holds, for at most 120 s; returns `done`'s last value.
template <class Done, class Alive>
bool wait_until(Done done, Alive alive) {
  for (int k = 0; k < 12000 && alive(); ++k) {
    if (done()) return true;
    usleep(10000);
  }
  return done();
}

// An interrupted run under mpirun: mpirun exits without reaping its ranks, which finish their
// checkpoint as orphans; the study (their subreaper) reaps them and books their CPU to the
// attempt. Checked against the ranks' own clocks (parallel.rank_cpu: each rank's CPU in its
// steps, a part of its process's CPU). The Drucker-Prager column on 32 cells (minutes), stopped
// at its first progress line: a few seconds.
// On SIGINT Open MPI's mpirun sleeps odls_base_sigkill_timeout, SIGTERMs its ranks, sleeps as long
// again, SIGKILLs them and exits. The test used to let it: on a loaded machine the ranks' last step,
// checkpoint and summary.json did not always fit into the 1 s between SIGTERM and SIGKILL (the flake).
// Now the test holds mpirun (SIGSTOP) once it sleeps in that sequence, SIGTERMs the ranks as mpirun
// does, and lets mpirun go on when summary.json is written: no step depends on how fast anything runs.
TEST(StudyCost, AnInterruptedRunUnderMpirunBooksItsRanksCpu) {
  const std::string name = "orphans";
  fs::remove_all(kWork / name);
  const fs::path study = write(name + ".toml", "command = \"run\"\nbase = \"" TALUS_SOURCE_DIR
                                               "/cases/collapse/column_2d_dp.toml\"\n"
                                               "set = [\"output.checkpoint_every=0.05\", \"parallel.rank_cpu=true\"]\n"
                                               "collapse = [0.1, 0.2]\nquantities = [\"runout\"]\nranks = 2\n"
                                               "combine = \"zip\"\n"
                                               "[[sweep]]\nkey = \"grid.spacing\"\nvalues = [[0.003125]]\n"
                                               "[[sweep]]\nkey = \"grid.cells\"\nvalues = [[320, 80]]\n"
                                               "[reference]\n\"grid.spacing\" = [0.003125]\n\"grid.cells\" = [320, 80]\n");
  const fs::path run = kWork / name / "runs" / "c000", log = kWork / (name + ".log");
  setenv("OMPI_MCA_odls_base_sigkill_timeout", "1", 1);  // mpirun's sleeps: 1 s each, not the study's 10
  fs::remove(log);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    setpgid(0, 0);
    if (std::freopen(log.c_str(), "w", stderr) == nullptr || dup2(fileno(stderr), fileno(stdout)) < 0) _exit(99);
    execl(TALUS_EXE, TALUS_EXE, "study", study.c_str(), "--out", (kWork / name).c_str(), static_cast<char*>(nullptr));
    _exit(98);
  }
  setpgid(pid, pid);
  const auto alive = [](pid_t p) { return [p] { return kill(p, 0) == 0; }; };
  const auto finish = [&] {  // the study's exit status; -1 if a signal ended it or it ran 120 s more
    int status = 0;
    if (!wait_until([&] { return waitpid(pid, &status, WNOHANG) == pid; }, [] { return true; })) {
      kill(-pid, SIGKILL);
      waitpid(pid, &status, 0);
      return -1;
    }
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  const bool started = wait_until([&] { return text_of(run / "log.txt").find("ETA") != std::string::npos; }, alive(pid));
  const std::vector<pid_t> mpirun = children_of(pid, "mpirun");
  const std::vector<pid_t> ranks = mpirun.size() == 1 ? children_of(mpirun[0], "talus") : std::vector<pid_t>{};
  const auto kill_all = [&] {  // on a failure: the study, mpirun (its own process group) and the ranks
    for (pid_t p : mpirun) kill(-p, SIGKILL), kill(p, SIGKILL);
    for (pid_t p : ranks) kill(p, SIGKILL);
    kill(-pid, SIGKILL);
  };
  if (!started || ranks.size() != 2u) kill_all();
  ASSERT_TRUE(started) << text_of(log);
  ASSERT_EQ(ranks.size(), 2u) << "mpirun: " << mpirun.size() << "\n" << text_of(log);
  // mpirun waits in its event loop: /proc/PID/syscall shows it (the test needs it to see the sleep below).
  const bool readable = wait_until([&] { return blocked_in(mpirun[0]) >= 0; }, alive(mpirun[0]));
  if (!readable) kill_all();
  ASSERT_TRUE(readable) << "/proc/" << mpirun[0] << "/syscall does not say what mpirun waits in";
  kill(-pid, SIGINT);  // Ctrl-C: reaches the study alone (mpirun has its own group), which forwards it to mpirun
  const bool forwarded =
      wait_until([&] { return text_of(log).find("talus study: interrupted") != std::string::npos; }, alive(pid));
  // In its sleep when seen there twice 50 ms apart (its event loop waits in poll, not sleep).
  const auto asleep = [&] { return in_sleep(mpirun[0]) && usleep(50000) == 0 && in_sleep(mpirun[0]); };
  const bool held = forwarded && wait_until(asleep, alive(mpirun[0])) && kill(mpirun[0], SIGSTOP) == 0;
  if (!held) kill_all();
  for (pid_t r : ranks) kill(r, SIGTERM);
  const bool written = wait_until(
      [&] { return text_of(run / "summary.json").find("\"status\": \"interrupted\"") != std::string::npos; },
      [&] { return alive(ranks[0])() || alive(ranks[1])(); });
  kill(mpirun[0], SIGCONT);  // it sleeps what is left, SIGKILLs its ranks (done or in MPI_Finalize), exits
  const int code = finish();
  ASSERT_TRUE(held) << "the study did not forward the SIGINT, or mpirun ended before its sleep was seen\n" << text_of(log);
  ASSERT_TRUE(written) << text_of(run / "log.txt");
  ASSERT_EQ(code, 130) << text_of(log);
  std::vector<std::string> header;
  const auto attempts = read_csv(run / "study_cost.csv", &header);
  ASSERT_EQ(attempts.size(), 1u);
  EXPECT_EQ(attempts[0].at("adopted_processes"), "2");  // the two ranks
  const std::string summary = text_of(run / "summary.json");
  const std::size_t at = summary.find("\"rank_compute_cpu_seconds\": [");
  ASSERT_NE(at, std::string::npos) << summary;
  const std::size_t open = summary.find('[', at);
  std::stringstream list(summary.substr(open + 1, summary.find(']', open) - open - 1));
  double ranks_cpu = 0;
  for (std::string v; std::getline(list, v, ',');) ranks_cpu += std::stod(v);
  EXPECT_GT(ranks_cpu, 0.0);
  EXPECT_GE(std::stod(attempts[0].at("adopted_cpu_seconds")), ranks_cpu);
  EXPECT_GE(std::stod(attempts[0].at("cpu_seconds")), std::stod(attempts[0].at("adopted_cpu_seconds")));
}
}  // namespace

namespace {
// A geometric range from, to, count: x_i = from (to/from)^(i/(count-1)), integers when both ends are
// (rounded, repeats dropped). Read from --plan's lines ("  c000 (reference)  W  P %  key=value, ...").
TEST(StudyPlan, AGeometricRangeExpandsToItsValues) {
  const fs::path study = write("range.toml", "command = \"rve\"\n"
                                             "base = \"" TALUS_SOURCE_DIR "/cases/rve/simple_shear_1372.toml\"\n"
                                             "quantities = [\"pressure\"]\ncombine = \"zip\"\n"
                                             "[[sweep]]\nkey = \"packing.cells\"\nfrom = 2\nto = 8\ncount = 3\n"
                                             "[[sweep]]\nkey = \"loading.duration\"\nfrom = 0.1\nto = 0.4\ncount = 3\n"
                                             "[reference]\n\"packing.cells\" = 8\n\"loading.duration\" = 0.4\n");
  const auto r = run_talus(TALUS_EXE, "study '" + study.string() + "' --plan", kWork / "range.log");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* row : {"packing.cells=2, loading.duration=0.1\n", "packing.cells=4, loading.duration=0.2\n",
                          "packing.cells=8, loading.duration=0.4\n"})
    EXPECT_NE(r.output.find(row), std::string::npos) << row << r.output;
  EXPECT_NE(r.output.find("c002 (reference)"), std::string::npos) << r.output;
}

// Repeats: each gets seed first_seed + r in seed_key (here the FCC jitter's), so the repeats are
// distinct lattices, and study.json's error bar is the standard error of the repeats: for two,
// std(ddof = 1) / sqrt(2) = |a - b| / 2, computed here from study.csv's own rows.
TEST(StudyRepeats, TheSeedReachesTheJitterAndTheErrorBarIsTheRepeatsStandardError) {
  const std::string text = "command = \"rve\"\n"
                           "base = \"" TALUS_SOURCE_DIR "/cases/rve/simple_shear_1372.toml\"\n"
                           "set = [\"loading.duration=0.2\", \"output.every=0.01\", \"output.vtk=false\", \"packing.jitter=0.0005\",\n"
                           "       \"loading.velocity_gradient=[[0,0,2.0],[0,0,0],[0,0,0]]\", \"packing.box=0.5714285714285714\"]\n"
                           "quantities = [\"pressure\"]\nrepeats = 2\nseed_key = \"packing.jitter_seed\"\n"
                           "[[sweep]]\nkey = \"packing.cells\"\nvalues = [2]\n[reference]\n\"packing.cells\" = 2\n";
  const fs::path study = write("repeats.toml", text), out = kWork / "repeats";
  fs::remove_all(out);
  const auto r = run_talus(TALUS_EXE, "study '" + study.string() + "' --out '" + out.string() + "'", kWork / "repeats.log");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(text_of(out / "runs" / "c000_r1" / "study_command.txt").find("packing.jitter_seed=2"), std::string::npos);
  std::vector<std::string> header;
  const auto rows = read_csv(out / "study.csv", &header);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].at("run") + "/" + rows[0].at("seed"), "c000_r0/1");
  EXPECT_EQ(rows[1].at("run") + "/" + rows[1].at("seed"), "c000_r1/2");
  const double a = std::stod(rows[0].at("pressure")), b = std::stod(rows[1].at("pressure"));
  EXPECT_NE(a, b) << "two seeds, two lattices";
  const std::string json = text_of(out / "study.json");
  const std::size_t p = json.find("\"pressure\": {", json.find("\"configurations\""));
  ASSERT_NE(p, std::string::npos) << json;
  const auto number_after = [&](const std::string& key) { return std::stod(json.substr(json.find(key, p) + key.size())); };
  EXPECT_NEAR(number_after("\"value\": "), 0.5 * (a + b), 1e-12 * std::abs(a));
  EXPECT_NEAR(number_after("\"error_bar\": "), 0.5 * std::abs(a - b), 1e-9 * std::abs(a));
}

// talus study starts its runs itself (under mpirun -np ranks for a run study): under mpirun it refuses.
TEST(StudyFile, UnderMpirunTheStudyIsRefused) {
  const fs::path study = write("under_mpirun.toml", size_study());
  fs::remove_all(kWork / "under_mpirun");
  setenv("OMPI_COMM_WORLD_SIZE", "2", 1);
  const auto r = run_talus(TALUS_EXE, "study '" + study.string() + "' --out '" + (kWork / "under_mpirun").string() + "'",
                           kWork / "under_mpirun.log");
  unsetenv("OMPI_COMM_WORLD_SIZE");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("without mpirun"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("ranks = N"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(kWork / "under_mpirun"));
}
}  // namespace

namespace {
// study_report.pareto (the front the plots draw and label in bold) against its definition checked by
// brute force: a point is on the front when no other point is both cheaper and closer (200 random
// points, distinct values, so "both" has no ties).
TEST(StudyReport, TheParetoFrontIsThePointsNoOtherBeatsInCostAndError) {
  const std::string script =
      "import random, sys; sys.path.insert(0, '" TALUS_SOURCE_DIR "/scripts'); import study_report as r\n"
      "random.seed(7); bad = 0\n"
      "for trial in range(50):\n"
      "    pts = [(random.lognormvariate(0, 2), random.lognormvariate(0, 2)) for _ in range(random.randint(1, 200))]\n"
      "    brute = {i for i, (c, e) in enumerate(pts) if not any(c2 < c and e2 < e for c2, e2 in pts)}\n"
      "    front = r.pareto(pts)\n"
      "    bad += set(front) != brute or [pts[i][0] for i in front] != sorted(pts[i][0] for i in front)\n"
      "print('mismatches', bad)\n";
  const auto p = run_talus("/usr/bin/python3", "'" + write("pareto_check.py", script).string() + "'", kWork / "pareto_check.log");
  ASSERT_EQ(p.exit_code, 0) << p.output;
  EXPECT_NE(p.output.find("mismatches 0"), std::string::npos) << p.output;
}
}  // namespace

namespace {
// The same front where points tie (costs and errors drawn from a few values, so many points share a
// cost, an error or both), against brute-force dominance: j dominates i when it is as cheap and as
// close and strictly better in one; a point that ties another in both stays on the front with it.
TEST(StudyReport, TheParetoFrontKeepsPointsThatTieInCostAndError) {
  const std::string script =
      "import random, sys; sys.path.insert(0, '" TALUS_SOURCE_DIR "/scripts'); import study_report as r\n"
      "random.seed(11); bad = 0; ties = 0\n"
      "for trial in range(200):\n"
      "    pts = [(float(random.randint(1, 4)), float(random.randint(1, 4))) for _ in range(random.randint(1, 12))]\n"
      "    dom = lambda j, i: pts[j][0] <= pts[i][0] and pts[j][1] <= pts[i][1] and pts[j] != pts[i]\n"
      "    brute = {i for i in range(len(pts)) if not any(dom(j, i) for j in range(len(pts)))}\n"
      "    ties += any(pts[i] == pts[j] for i in brute for j in brute if i < j)\n"
      "    front = r.pareto(pts)\n"
      "    bad += sorted(front) != sorted(brute) or [pts[i][0] for i in front] != sorted(pts[i][0] for i in front)\n"
      "print('mismatches', bad, 'trials with tied front points', ties)\n";
  const auto p = run_talus("/usr/bin/python3", "'" + write("pareto_ties.py", script).string() + "'", kWork / "pareto_ties.log");
  ASSERT_EQ(p.exit_code, 0) << p.output;
  EXPECT_NE(p.output.find("mismatches 0 "), std::string::npos) << p.output;
  EXPECT_EQ(p.output.find("tied front points 0\n"), std::string::npos) << "the draw must hold ties: " << p.output;
}
}  // namespace

namespace {
// front_travel on a point lattice built here: a 1 cm foundation (rows at y = 0.005 .. 0.045, so its top
// row reads h = 0.05, the threshold) under a body to x = 0.70. Jiggled by 1e-7 m (a slope that stands)
// the toe travels 0; with its toe's points 2 spacings further right, 0.02 m. Before the threshold was
// moved off the rows, the jiggle alone put the front at the wall or back (the 1 cm slope's no-reading).
TEST(StudyQuantities, TheToesTravelIsReadBetweenPointRows) {
  const std::string script =
      "import sys; sys.path.insert(0, '" TALUS_SOURCE_DIR "/scripts'); import study_quantities as q\n"
      "import numpy as np\n"
      "cell = 0.01; rng = np.random.default_rng(5)\n"
      "pts = [(x, y) for x in np.arange(0.005, 1.0, cell) for y in np.arange(0.005, 0.05, cell)]\n"
      "pts += [(x, y) for x in np.arange(0.005, 0.70, cell) for y in np.arange(0.055, 0.1, cell)]\n"
      "first = np.array(pts)\n"
      "bad = 0\n"
      "for trial in range(20):\n"
      "    still = first + rng.uniform(-1e-7, 1e-7, first.shape)\n"
      "    slid = still.copy(); toe = slid[:, 1] > 0.05; slid[toe & (slid[:, 0] > 0.65), 0] += 2 * cell\n"
      "    for x0 in (first, first + rng.uniform(-1e-7, 1e-7, first.shape)):\n"
      "        bad += abs(q.front_travel(x0, still, cell, 0.05)) > 1e-9\n"
      "        bad += abs(q.front_travel(x0, slid, cell, 0.05) - 2 * cell) > 1e-9\n"
      "print('threshold', q.between_rows(first[:, 1], cell, 0.05), 'off rows', q.between_rows(first[:, 1], cell, 0.0555))\n"
      "print('wrong readings', bad)\n";
  const auto p = run_talus("/usr/bin/python3", "'" + write("front_travel_rows.py", script).string() + "'", kWork / "front_travel_rows.log");
  ASSERT_EQ(p.exit_code, 0) << p.output;
  EXPECT_NE(p.output.find("threshold 0.055"), std::string::npos) << p.output;
  EXPECT_NE(p.output.find("off rows 0.0555"), std::string::npos) << p.output;
  EXPECT_NE(p.output.find("wrong readings 0\n"), std::string::npos) << p.output;
}
}  // namespace

namespace {
// scripts/study_merge.py: a study whose first rows ran in a directory since lost (only its
// study.csv/.json kept) and whose appended row (with a swept key added at the base's value) ran
// alone in a new directory merges into the table the whole study gives in one directory.
std::string merge_study(const std::string& angles, const std::string& extra, const std::string& extra_reference) {
  return "command = \"run\"\nbase = \"" TALUS_SOURCE_DIR "/cases/collapse/column_2d_dp.toml\"\n"
         "set = [\"time.duration=0.1\", \"" + kSoftColumn + "\"]\ncombine = \"zip\"\ncollapse = [0.1, 0.2]\n"
         "quantities = [\"runout\", \"height_max\", \"profile_l2\"]\n"
         "[[sweep]]\nkey = \"materials.0.friction_angle\"\nvalues = [" + angles + "]\n" + extra +
         "[reference]\n\"materials.0.friction_angle\" = 22.0\n" + extra_reference;
}

TEST(StudyMerge, RowsRunLaterMergeIntoTheKeptTablesAsOneStudyWouldGive) {
  const std::string cohesion = "[[sweep]]\nkey = \"materials.0.cohesion\"\nvalues = [0.0, 0.0, 0.0]\n";
  const fs::path old_file = write("merge_old.toml", merge_study("22.0, 26.0", "", ""));
  const fs::path new_file = write("merge_new.toml", merge_study("22.0, 26.0, 30.0", cohesion, "\"materials.0.cohesion\" = 0.0\n"));
  for (const auto& [dir, file, only] : {std::tuple{"merge_old", old_file, ""}, std::tuple{"merge_new", new_file, " --only c002"},
                                        std::tuple{"merge_full", new_file, ""}}) {
    fs::remove_all(kWork / dir);
    const auto r = run_talus(TALUS_EXE, "study '" + file.string() + "' --out '" + (kWork / dir).string() + "'" + only,
                             kWork / (std::string(dir) + ".log"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  for (const char* ext : {".csv", ".json"})  // the tables kept, the run directory lost
    fs::copy_file(kWork / "merge_old" / (std::string("study") + ext), kWork / (std::string("merge_kept") + ext),
                  fs::copy_options::overwrite_existing);
  fs::remove_all(kWork / "merge_old");
  auto merge = [&](const std::string& extra) {
    return run_talus("/usr/bin/python3", "'" TALUS_SOURCE_DIR "/scripts/study_merge.py' '" + (kWork / "merge_kept").string() +
                                             "' '" + (kWork / "merge_new").string() + "' --out '" +
                                             (kWork / "merged").string() + "'" + extra,
                     kWork / "merge.log");
  };
  std::vector<std::string> header, full_header;
  const auto full = read_csv(kWork / "merge_full" / "study.csv", &full_header);
  {
    SCOPED_TRACE("without the reference's run directory the added row has no profile_l2");
    const auto r = merge("");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const auto rows = read_csv(kWork / "merged.csv", &header);
    ASSERT_EQ(rows.size(), 3u);
    EXPECT_EQ(rows[2].at("profile_l2"), "nan");
    EXPECT_EQ(std::stod(rows[2].at("runout")), std::stod(full[2].at("runout")));
  }
  const auto r = merge(" --profile-reference '" + (kWork / "merge_full" / "runs" / "c000").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto rows = read_csv(kWork / "merged.csv", &header);
  EXPECT_EQ(header, full_header);
  ASSERT_EQ(rows.size(), full.size());
  // The Drucker-Prager runs are deterministic: every value and error agrees to round-off.
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (const auto& col : full_header) {
      if (col.find("seconds") != std::string::npos || col.find("memory") != std::string::npos) continue;
      const std::string a = rows[i].at(col), b = full[i].at(col);
      char* end = nullptr;
      const double x = std::strtod(b.c_str(), &end);
      if (b.empty() || *end != '\0' || std::isnan(x))
        EXPECT_EQ(a, b) << "row " << i << " " << col;
      else
        EXPECT_NEAR(std::stod(a), x, 1e-12 * (1 + std::abs(x))) << "row " << i << " " << col;
    }
  for (const char* f : {"merged.json", "merged_runout.png", "merged_profile_l2.png"})
    EXPECT_GT(fs::file_size(kWork / f), 1000u) << f;
  // A kept row whose swept value the new plan contradicts (rows renumbered) is refused.
  const fs::path plan = kWork / "merge_new" / "study_plan.json";
  std::string text = text_of(plan);
  ASSERT_NE(text.find("\"22.0\""), std::string::npos) << text;
  text.replace(text.find("\"22.0\""), 6, "\"24.0\"");
  std::ofstream(plan) << text;
  const auto bad = merge("");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("friction_angle"), std::string::npos) << bad.output;
}
}  // namespace
