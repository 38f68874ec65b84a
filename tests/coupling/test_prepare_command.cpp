// `talus prepare` end to end: the real executable on a run scene with one
// dem_rve material. Skipped (saying so) while run_schema does not declare the
// dem_rve material's keys yet.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "coupling/io/prepared_packing_hdf5.hpp"
#include "tests/talus_process.hpp"
#include "tests/scratch_dir.hpp"

namespace fs = std::filesystem;

namespace {

using Result = talus::test::TalusResult;

// Runs `talus prepare <scene> <args>` in a fresh directory named after the test.
Result prepare(const std::string& args, const fs::path& dir) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  return talus::test::run_talus(TALUS_EXE, "prepare '" TALUS_SOURCE_DIR "/tests/coupling/prepare_column.toml' " + args,
                                dir / "log.txt", dir);
}

fs::path test_dir() {
  return talus::test::scratch_dir("talus_test_prepare_command") /
         ::testing::UnitTest::GetInstance()->current_test_info()->name();
}

bool keys_not_declared(const Result& r) {
  return r.exit_code == 2 && r.output.find("key 'materials.0.rve") != std::string::npos &&
         r.output.find("unknown key") != std::string::npos;
}

}  // namespace

TEST(PrepareCommand, WritesTheDefaultPackingFileAndItsFigures) {
  const fs::path dir = test_dir();
  const Result r = prepare("", dir);
  if (keys_not_declared(r)) GTEST_SKIP() << "run_schema does not declare the dem_rve keys yet:\n" << r.output;
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const fs::path file = dir / "out" / "prepare_column" / "packing_sand.h5";
  const auto p = talus::coupling::io::read_prepared_packing(file.string());
  EXPECT_NEAR(p.pressure / 1.0e3, 1.0, 0.02) << "the scene's preparation.pressure";
  EXPECT_EQ(p.params.contact.friction, 0.5);
  EXPECT_NE(r.output.find("porosity"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("constrained modulus"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("compaction t = "), std::string::npos) << "progress lines: " << r.output;
  EXPECT_NE(r.output.find(", ETA <= "), std::string::npos) << "a progress line bounds the time left: " << r.output;
}

TEST(PrepareCommand, BadInputExits2NamingTheKeyAndWritesNothing) {
  const fs::path dir = test_dir();
  Result r = prepare("--set materials.0.rve.damping.coefficient=20", dir);
  if (keys_not_declared(r)) GTEST_SKIP() << "run_schema does not declare the dem_rve keys yet:\n" << r.output;
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("materials.0.rve.damping.coefficient"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out")) << r.output;
  r = prepare("--set materials.0.rve.preparation.dt=1.0", dir);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("materials.0.rve.preparation.dt"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out")) << r.output;
}

TEST(PrepareCommand, UnconvergedPreparationExits3WithTheFiguresReached) {
  const fs::path dir = test_dir();
  const Result r = prepare("--set materials.0.rve.preparation.max_time=0.005 --out packing.h5", dir);
  if (keys_not_declared(r)) GTEST_SKIP() << "run_schema does not declare the dem_rve keys yet:\n" << r.output;
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("materials.0.rve.preparation.max_time"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("p/p0 = "), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "packing.h5")) << r.output;
  EXPECT_FALSE(fs::exists(dir / "packing.h5.tmp")) << r.output;
}

// `talus` with no arguments: the coupled default column collapse (cases/collapse/column_2d.toml,
// embedded) into out/default, its packing prepared on the way and kept there (~100 s of CPU).
TEST(DefaultScene, RunsTheCoupledCollapseAndSaysWhereItWrote) {
  const fs::path dir = test_dir();
  fs::remove_all(dir);
  fs::create_directories(dir);
  const Result r = talus::test::run_talus(TALUS_EXE, "", dir / "log.txt", dir);
  std::stringstream log(r.output);
  ASSERT_EQ(r.exit_code, 0) << log.str();
  EXPECT_NE(log.str().find("out/default"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find("128 material points"), std::string::npos) << log.str();
  EXPECT_TRUE(fs::exists(dir / "out/default/packing_sand.h5"));
  EXPECT_TRUE(fs::exists(dir / "out/default/scene.pvd"));
  std::ifstream summary(dir / "out/default/summary.json");
  std::stringstream js;
  js << summary.rdbuf();
  EXPECT_NE(js.str().find("\"status\": \"finished\""), std::string::npos) << js.str();
  EXPECT_NE(js.str().find("\"rve_particle_steps\""), std::string::npos) << js.str();
  bool inside = false;  // the RVE of the point at the column's foot, for ParaView
  for (const auto& e : fs::directory_iterator(dir / "out/default"))
    inside = inside || (e.path().filename().string().rfind("rve_point_", 0) == 0 && fs::exists(e.path() / "rve.pvd"));
  EXPECT_TRUE(inside);
}
