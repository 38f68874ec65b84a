// The element test end to end (cases/validation/element_test.toml): one RVE-backed
// point driven through the MPM by a prescribed velocity gradient reproduces
// `talus rve` driven alone from the same prepared packing with the same gradient.
// Both write stress.csv with the same columns; the rows of the first 0.02 s must
// agree to round-off (the grid's grad v is G to ~1e-16; the dense packing's chaos
// amplifies that tenfold per 0.01 s, measured, so later rows part as two codes' would).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "tests/csv_table.hpp"
#include "tests/talus_process.hpp"
#include "tests/scratch_dir.hpp"

namespace fs = std::filesystem;

namespace {

talus::test::TalusResult run_in(const std::string& args, const fs::path& dir) {
  return talus::test::run_talus(TALUS_EXE, args, dir / "log.txt", dir);
}

// stress.csv rows by time (rounded to 1e-9 s: the MPM and RVE clocks sum different steps).
std::map<long, std::map<std::string, double>> read_rows(const fs::path& file) {
  std::map<long, std::map<std::string, double>> rows;
  for (auto& row : talus::test::read_csv(file).rows) rows[std::lround(row.at("t") * 1e9)] = std::move(row);
  return rows;
}

fs::path fresh_dir(const std::string& name) { return talus::test::fresh_dir("talus_test_element", name); }

void write_rve_scene(const fs::path& file, const std::string& extra = "") {
  std::ofstream(file) << "packing_file = \"out/element_test/packing_sand.h5\"\n" << extra
                      << "[loading]\nvelocity_gradient = [[0.0, 3.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]\n"
                         "duration = 0.02\ndt = 5.0e-6\n[output]\nevery = 1.0e-4\nvtk = false\n";
}

}  // namespace

TEST(ElementTest, PointDrivenThroughTheMpmReproducesTalusRveFromTheSamePacking) {
  const fs::path dir = fresh_dir("reproduces");
  // Stage 1 (simple shear 3 1/s) for 0.02 s; the run prepares out/element_test/packing_sand.h5.
  const auto mpm = run_in("run '" TALUS_SOURCE_DIR "/cases/validation/element_test.toml' --out mpm "
                           "--set time.duration=0.02 --set output.every=0.01", dir);
  ASSERT_EQ(mpm.exit_code, 0) << mpm.output;
  write_rve_scene(dir / "rve.toml");
  const auto alone = run_in("rve rve.toml --out rve", dir);
  ASSERT_EQ(alone.exit_code, 0) << alone.output;
  const auto point = read_rows(dir / "mpm" / "rve_point_0" / "stress.csv");
  const auto rve = read_rows(dir / "rve" / "stress.csv");
  ASSERT_EQ(point.size(), 2u) << "rows at 0.01 and 0.02 s";
  for (const auto& [t, row] : point) {
    ASSERT_TRUE(rve.count(t)) << "talus rve has no row at t = " << t * 1e-9;
    const auto& other = rve.at(t);
    const double p = std::abs(other.at("pressure"));
    ASSERT_GT(p, 100.0) << "the packing carries its 1 kPa";
    for (const auto& [name, value] : row) {
      if (name == "t") continue;
      // Stresses relative to the pressure, geometry relative to 1: measured 3e-11 at 0.02 s.
      const double scale = name.rfind("sc_", 0) == 0 || name.rfind("sr_", 0) == 0 || name.rfind("scatter", 0) == 0 ||
                                   name == "pressure"
                               ? p
                           : name == "kinetic_energy" ? std::max(1e-30, std::abs(other.at(name)))
                                                      : 1.0;
      EXPECT_NEAR(value / scale, other.at(name) / scale, 1e-8) << name << " at t = " << t * 1e-9;
    }
  }
}

TEST(ElementTest, TalusRveRefusesASceneKeyThatContradictsThePackingFile) {
  const fs::path dir = fresh_dir("contradicts");
  const auto prep = run_in("prepare '" TALUS_SOURCE_DIR "/cases/validation/element_test.toml'", dir);
  ASSERT_EQ(prep.exit_code, 0) << prep.output;
  write_rve_scene(dir / "rve.toml", "[contact]\nkn = 2.0e3\n");
  const auto r = run_in("rve rve.toml --out rve", dir);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("contact.kn"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("packing_sand.h5"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "rve")) << "nothing is written for a refused scene";
  // The same key at the file's value is accepted; a missing file is named.
  write_rve_scene(dir / "rve.toml", "[contact]\nkn = 1.0e3\n");
  EXPECT_EQ(run_in("rve rve.toml --out rve --set loading.duration=1e-3", dir).exit_code, 0);
  std::ofstream(dir / "missing.toml") << "packing_file = \"nowhere.h5\"\n";
  const auto missing = run_in("rve missing.toml --out missing", dir);
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_NE(missing.output.find("packing_file"), std::string::npos) << missing.output;
}
