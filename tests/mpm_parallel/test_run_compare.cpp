// End-to-end checks on `talus run` outputs written by the CTest fixtures in
// CMakeLists.txt (runs/<name>/): rank-count independence, restart continuity,
// ParaView pieces read back by VTK's readers, the summary.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkObjectFactory.h>
#include <vtkOutputWindow.h>
#include <vtkPointData.h>
#include <vtkRectilinearGrid.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPUnstructuredGridReader.h>
#include <vtkXMLRectilinearGridReader.h>

#include "mpm/io/checkpoint.hpp"

namespace {

namespace fs = std::filesystem;
using talus::mpm::io::CheckpointPoints;
using talus::mpm::io::read_checkpoint_points;

const fs::path kRuns = TALUS_RUNS_DIR;

// Counts every warning and error VTK reports while reading (ParaView uses the same
// readers, so a clean read here is what "opens with no warnings" means for us).
class CountingOutputWindow : public vtkOutputWindow {
 public:
  static CountingOutputWindow* New();
  vtkTypeMacro(CountingOutputWindow, vtkOutputWindow)
  void DisplayErrorText(const char* text) override { ++problems, last = text; }
  void DisplayWarningText(const char* text) override { ++problems, last = text; }
  void DisplayGenericWarningText(const char* text) override { ++problems, last = text; }
  int problems = 0;
  std::string last;
};
vtkStandardNewMacro(CountingOutputWindow)

CheckpointPoints final_state(const std::string& run) { return read_checkpoint_points(kRuns / run / "checkpoint_final.h5"); }

std::string read_text(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Walks the .pvtu files that DIR/scene.pvd lists: checks each names the piece of
// every one of `ranks` ranks, reads it with VTK's parallel reader and hands the
// grid to `check`. Returns the number of outputs.
template <class Check>
int for_each_pvtu(const fs::path& dir, int ranks, Check check) {
  const std::string pvd = read_text(dir / "scene.pvd");
  const std::regex entry(R"re(file="([^"]+\.pvtu)")re");
  int outputs = 0;
  for (auto it = std::sregex_iterator(pvd.begin(), pvd.end(), entry); it != std::sregex_iterator(); ++it) {
    ++outputs;
    const fs::path pvtu = dir / (*it)[1].str();
    const std::string text = read_text(pvtu);
    for (int r = 0; r < ranks; ++r) {
      const std::string piece = pvtu.stem().string() + "/" + pvtu.stem().string() + "_" + std::to_string(r) + ".vtu";
      EXPECT_NE(text.find(piece), std::string::npos) << pvtu << " does not list " << piece;
    }
    vtkNew<vtkXMLPUnstructuredGridReader> reader;
    reader->SetFileName(pvtu.string().c_str());
    reader->Update();
    check(reader->GetOutput(), pvtu);
  }
  return outputs;
}

// Largest |a - b| over a field, relative to the field's largest magnitude.
double relative_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double diff = 0, scale = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    diff = std::max(diff, std::abs(a[i] - b[i]));
    scale = std::max(scale, std::abs(a[i]));
  }
  return scale > 0 ? diff / scale : diff;
}

void expect_same_to_roundoff(const CheckpointPoints& a, const CheckpointPoints& b, const std::string& what) {
  ASSERT_EQ(a.id, b.id) << what;
  EXPECT_EQ(a.header.steps, b.header.steps) << what;  // dt is a global minimum: the same step sequence
  EXPECT_EQ(a.mass, b.mass) << what;                   // mass is never summed across ranks
  // Only the order of the grid sums over ranks differs (a few ulps per step); over
  // ~200 plastic steps that grows to ~1e-12 of the field scale, so 1e-9 is round-off
  // with three orders of margin, and far below any physical effect (a wrong sum or a
  // lost point changes these fields at the 1e-3 level or more).
  std::cout << what << ": relative differences position " << relative_difference(a.position, b.position)
            << ", velocity " << relative_difference(a.velocity, b.velocity) << ", stress "
            << relative_difference(a.stress, b.stress) << "\n";
  EXPECT_LT(relative_difference(a.position, b.position), 1e-9) << what;
  EXPECT_LT(relative_difference(a.velocity, b.velocity), 1e-9) << what;
  EXPECT_LT(relative_difference(a.stress, b.stress), 1e-9) << what;
}

TEST(RunCompare, OneTwoAndThreeRanksAgreeToRoundOff) {
  const auto one = final_state("np1"), two = final_state("np2"), three = final_state("np3");
  EXPECT_EQ(one.header.ranks, 1);
  EXPECT_EQ(two.header.ranks, 2);
  EXPECT_EQ(three.header.ranks, 3);
  // The collapse really happened (otherwise agreement would be trivial): points moved.
  double max_speed = 0;
  for (double v : one.velocity) max_speed = std::max(max_speed, std::abs(v));
  EXPECT_GT(max_speed, 0.1);  // m/s; free fall alone reaches ~1 m/s in 0.1 s
  expect_same_to_roundoff(one, two, "1 vs 2 ranks");
  expect_same_to_roundoff(one, three, "1 vs 3 ranks");
  // Ranks really shared the work: every rank owned points at the end.
  std::vector<int> owned(3, 0);
  for (int r : three.rank) ++owned.at(static_cast<std::size_t>(r));
  for (int c : owned) EXPECT_GT(c, 0);
}

// RVE-backed points (MPM x DEM): every point's RVE is independent of the others, so the rank
// count changes only the order of the grid sums at the ranks' borders, which the DEM packings
// amplify (chaotic contacts, heavy-tailed): no one draw sets a bound. The bounds come from an
// ensemble (tests/mpm_parallel/rank_roundoff_ensemble.py: 1 vs 2 and 1 vs 3 ranks on the packings
// of seeds 3, 4, 5 at the fixed step of CMakeLists.txt) and a physical difference: a point that
// lost its RVE state when it migrated (a mutant restoring it from the packing; 2 ranks, seed 3).
//                               ensemble, largest of 6   lost RVE state
//   t = 0.04 s (geostatic, after the first re-balance at step 100):
//     stress                    2.4e-8                   0.11
//     position                  1.1e-11                  5.7e-5
//   t = 0.08 s (0.03 s into the collapse, after the re-balances at steps 200 and 300):
//     stress                    1.5e-3 (1.0e-7 to 2e-6 for the other five)   0.22
//     position                  3.4e-7                   2.5e-4
// The quasi-static stage does not amplify round-off, so it carries the sharp bound (40x the
// ensemble, 1e5x below the lost state); the collapse's bounds are 7x (stress) and 30x (position)
// above the ensemble's tail and 20x below the lost state. This test failed on the mutant's run at
// both times.
struct CoupledBounds {
  const char* file;
  double stress, position;
};
constexpr CoupledBounds kCoupledBounds[] = {{"checkpoint_00001.h5", 1e-6, 1e-9}, {"checkpoint_final.h5", 1e-2, 1e-5}};

TEST(RunCompare, CoupledRunsAgreeAcrossRankCountsAndRestartBitwise) {
  for (const CoupledBounds& b : kCoupledBounds) {
    const auto one = read_checkpoint_points(kRuns / "rve_np1" / b.file);
    for (const char* run : {"rve_np2", "rve_np3"}) {
      const auto other = read_checkpoint_points(kRuns / run / b.file);
      const std::string what = std::string("rve_np1 vs ") + run + ", " + b.file;
      ASSERT_EQ(one.id, other.id) << what;
      EXPECT_EQ(one.header.steps, other.header.steps) << what;  // the fixed step: the same steps
      EXPECT_EQ(one.mass, other.mass) << what;
      const double ds = relative_difference(one.stress, other.stress);
      const double dx = relative_difference(one.position, other.position);
      std::cout << "coupled, " << what << ": stress " << ds << ", position " << dx << "\n";
      EXPECT_LT(ds, b.stress) << what;
      EXPECT_LT(dx, b.position) << what;
    }
  }
  const auto two = final_state("rve_np2"), three = final_state("rve_np3");
  std::vector<int> owned(3, 0);
  for (int r : three.rank) ++owned.at(static_cast<std::size_t>(r));
  for (int c : owned) EXPECT_GT(c, 0);
  // The same rank count from a mid-run checkpoint (every RVE restored from it): bitwise.
  const auto restarted = final_state("rve_restart_np2");
  ASSERT_EQ(two.id, restarted.id);
  EXPECT_EQ(two.position, restarted.position);
  EXPECT_EQ(two.velocity, restarted.velocity);
  EXPECT_EQ(two.stress, restarted.stress);
}

TEST(RunCompare, VolumetricSmoothingAgreesAcrossRankCounts) {
  const CheckpointPoints smooth1 = final_state("smooth_np1");
  expect_same_to_roundoff(smooth1, final_state("smooth_np3"), "smoothing, 1 vs 3 ranks");
  // And it did act: the stresses differ from the unsmoothed run far beyond round-off.
  EXPECT_GT(relative_difference(final_state("np1").stress, smooth1.stress), 1e-4);
}

TEST(RunCompare, RestartFromCheckpointEndsBitwiseIdentical) {
  const auto full = final_state("np2"), restarted = final_state("restart_np2");
  ASSERT_EQ(full.id, restarted.id);
  EXPECT_EQ(full.header.steps, restarted.header.steps);
  EXPECT_EQ(full.header.time, restarted.header.time);
  // Same rank count: same points on the same ranks in the same order, so every sum
  // is repeated exactly; equality, not a tolerance.
  EXPECT_EQ(full.position, restarted.position);
  EXPECT_EQ(full.velocity, restarted.velocity);
  EXPECT_EQ(full.stress, restarted.stress);
  EXPECT_EQ(full.rank, restarted.rank);
}

TEST(RunCompare, StoppedAndResumedRunEndsBitwiseIdentical) {
  const auto full = final_state("np2"), resumed = final_state("resumed_np2");
  ASSERT_EQ(full.id, resumed.id);
  EXPECT_EQ(full.header.steps, resumed.header.steps);
  EXPECT_EQ(full.position, resumed.position);  // exact, as above
  EXPECT_EQ(full.velocity, resumed.velocity);
  EXPECT_EQ(full.stress, resumed.stress);
}

TEST(RunCompare, RestartOnAnotherRankCountAgreesToRoundOff) {
  expect_same_to_roundoff(final_state("np2"), final_state("restart_np3_from_np2"), "2-rank checkpoint on 3 ranks");
}

TEST(RunCompare, PvtuNamesEveryPieceAndVtkReadsAllPoints) {
  vtkNew<CountingOutputWindow> messages;
  vtkOutputWindow::SetInstance(messages);
  const fs::path dir = kRuns / "np3";
  const int outputs = for_each_pvtu(dir, 3, [](vtkUnstructuredGrid* grid, const fs::path& pvtu) {
    EXPECT_EQ(grid->GetNumberOfPoints(), 512) << pvtu;  // all material points of the scene
    EXPECT_EQ(grid->GetNumberOfCells(), 512) << pvtu;
    for (const char* name : {"stress", "velocity", "mass", "volume", "rank"})
      EXPECT_NE(grid->GetPointData()->GetArray(name), nullptr) << pvtu << " lacks " << name;
    EXPECT_EQ(grid->GetPointData()->GetArray("stress")->GetNumberOfComponents(), 9);
    // Drucker-Prager's declared fields, for every point (all are of that material).
    for (const char* name : {"plastic_shear_strain", "plastic_volumetric_strain", "plastic_return"}) {
      vtkDataArray* a = grid->GetPointData()->GetArray(name);
      ASSERT_NE(a, nullptr) << pvtu << " lacks " << name;
      for (vtkIdType i = 0; i < a->GetNumberOfTuples(); ++i) ASSERT_TRUE(std::isfinite(a->GetTuple1(i))) << name;
    }
    // Total mass in the file equals the scene's: 1800 kg/m^3 x 0.4 m x 0.8 m (per metre).
    double mass = 0;
    for (vtkIdType i = 0; i < grid->GetNumberOfPoints(); ++i) mass += grid->GetPointData()->GetArray("mass")->GetTuple1(i);
    EXPECT_NEAR(mass, 1800.0 * 0.4 * 0.8, 1e-9 * mass);  // sum of 512 doubles: round-off only
  });
  EXPECT_GE(outputs, 3);  // t = 0, 0.05, 0.1
  // The grid series: every .vtr opens and holds the scene's mass on its nodes at t > 0.
  vtkNew<vtkXMLRectilinearGridReader> grid_reader;
  grid_reader->SetFileName((dir / "grid_00001.vtr").string().c_str());
  grid_reader->Update();
  auto* grid = grid_reader->GetOutput();
  EXPECT_EQ(grid->GetNumberOfPoints(), (40 + 3) * (20 + 3));  // cells + 1 nodes, plus one ghost layer per side
  double node_mass = 0;
  for (vtkIdType i = 0; i < grid->GetNumberOfPoints(); ++i) node_mass += grid->GetPointData()->GetArray("mass")->GetTuple1(i);
  EXPECT_NEAR(node_mass, 1800.0 * 0.4 * 0.8, 1e-9 * node_mass);  // P2G conserves mass (partition of unity)
  EXPECT_EQ(messages->problems, 0) << "VTK reported: " << messages->last;
  // The counter works: a .pvtu naming a missing piece is reported.
  const fs::path broken = kRuns / "np3" / "broken.pvtu";
  std::string text = read_text(dir / "points_00001.pvtu");
  text.replace(text.find("points_00001_2.vtu"), 18, "points_00001_9.vtu");
  std::ofstream(broken) << text;
  vtkNew<vtkXMLPUnstructuredGridReader> reader;
  reader->SetFileName(broken.string().c_str());
  reader->Update();
  EXPECT_GT(messages->problems, 0);
  vtkOutputWindow::SetInstance(nullptr);
}

TEST(RunCompare, ThreeDimensionalRunWritesPvtuOfBothRanks) {
  // cases/validation/elastic_column_3d.toml on 2 ranks: 0.1 x 0.1 x 1 m of 1000 kg/m^3,
  // 2 x 2 x 20 cells of 8 points.
  vtkNew<CountingOutputWindow> messages;
  vtkOutputWindow::SetInstance(messages);
  const fs::path dir = kRuns / "column3d_np2";
  const int outputs = for_each_pvtu(dir, 2, [](vtkUnstructuredGrid* grid, const fs::path& pvtu) {
    ASSERT_EQ(grid->GetNumberOfPoints(), 640) << pvtu;
    EXPECT_EQ(grid->GetNumberOfCells(), 640) << pvtu;
    auto* pd = grid->GetPointData();
    for (const char* name : {"stress", "velocity", "mass", "volume", "rank"})
      ASSERT_NE(pd->GetArray(name), nullptr) << pvtu << " lacks " << name;
    EXPECT_EQ(pd->GetArray("plastic_shear_strain"), nullptr);  // linear elastic declares no fields
    EXPECT_EQ(pd->GetArray("stress")->GetNumberOfComponents(), 9);
    EXPECT_EQ(pd->GetArray("velocity")->GetNumberOfComponents(), 3);
    double mass = 0, zmin = 1e9, zmax = -1e9, xmax = 0, ymax = 0;
    int ranks_seen[2] = {0, 0};
    for (vtkIdType i = 0; i < grid->GetNumberOfPoints(); ++i) {
      mass += pd->GetArray("mass")->GetTuple1(i);
      const double* x = grid->GetPoint(i);
      zmin = std::min(zmin, x[2]);
      zmax = std::max(zmax, x[2]);
      xmax = std::max(xmax, x[0]);
      ymax = std::max(ymax, x[1]);
      ++ranks_seen[static_cast<int>(pd->GetArray("rank")->GetTuple1(i)) == 1];
    }
    EXPECT_NEAR(mass, 1000.0 * 0.1 * 0.1 * 1.0, 1e-9 * mass);  // sum of 640 doubles: round-off only
    // Real 3D coordinates: the points span the column in all three directions
    // (sub-cell centres 1.25 cm inside the faces; the column shortens by < 1 mm).
    EXPECT_NEAR(zmin, 0.0125, 1e-3);
    EXPECT_NEAR(zmax, 0.9875, 1e-3);
    EXPECT_NEAR(xmax, 0.0875, 1e-3);
    EXPECT_NEAR(ymax, 0.0875, 1e-3);
    EXPECT_GT(ranks_seen[0], 0);
    EXPECT_GT(ranks_seen[1], 0);
  });
  EXPECT_GE(outputs, 3);  // t = 0, 0.025, 0.05
  vtkNew<vtkXMLRectilinearGridReader> grid_reader;
  grid_reader->SetFileName((dir / "grid_00001.vtr").string().c_str());
  grid_reader->Update();
  EXPECT_EQ(grid_reader->GetOutput()->GetNumberOfPoints(), (2 + 3) * (2 + 3) * (22 + 3));  // with ghost layers
  EXPECT_EQ(messages->problems, 0) << "VTK reported: " << messages->last;
  vtkOutputWindow::SetInstance(nullptr);
  EXPECT_NE(read_text(dir / "summary.json").find("\"dimension\": 3"), std::string::npos);
}

TEST(RunCompare, SummaryHasTheAgreedKeys) {
  const std::string s = read_text(kRuns / "np2" / "summary.json");
  for (const char* key : {"\"material_points\": 512", "\"ranks\": 2", "\"steps\": ", "\"wall_seconds\": ",
                          "\"points_per_second\": ", "\"dt\": "})
    EXPECT_NE(s.find(key), std::string::npos) << key << " missing in\n" << s;
  EXPECT_TRUE(fs::exists(kRuns / "np2" / "scene.toml"));
}

TEST(RunCompare, NumericalTroubleStopsEveryRankWithACheckpoint) {
  const fs::path dir = kRuns / "trouble_np2";
  ASSERT_TRUE(fs::exists(dir / "checkpoint_trouble.h5"));
  const auto state = read_checkpoint_points(dir / "checkpoint_trouble.h5");
  EXPECT_EQ(state.id.size(), 512u);
  EXPECT_NE(state.header.reason.find("left the grid"), std::string::npos) << state.header.reason;
  EXPECT_NE(read_text(dir / "summary.json").find("numerical trouble"), std::string::npos);
}

namespace {
// Bitwise equality of two checkpoints' clock and points (same rank count and scene).
void expect_identical(const CheckpointPoints& a, const CheckpointPoints& b, const std::string& what) {
  EXPECT_EQ(a.header.steps, b.header.steps) << what;
  EXPECT_EQ(a.header.time, b.header.time) << what;
  ASSERT_EQ(a.id, b.id) << what;
  EXPECT_EQ(a.position, b.position) << what;
  EXPECT_EQ(a.velocity, b.velocity) << what;
  EXPECT_EQ(a.stress, b.stress) << what;
  EXPECT_EQ(a.volume, b.volume) << what;
}

// The "message" of a summary.json.
std::string summary_message(const fs::path& dir) {
  const std::string s = read_text(dir / "summary.json");
  std::smatch m;
  EXPECT_TRUE(std::regex_search(s, m, std::regex(R"re("message": "([^"]*)")re"))) << s;
  return m.size() > 1 ? m[1].str() : "";
}
}  // namespace

TEST(RunCompare, TroubleCheckpointIsTheStartOfTheFailingStep) {
  // The failing run, the same run writing an interval checkpoint after every step, and a
  // restart from the failing run's trouble checkpoint; MUSL and USL (see CMakeLists.txt).
  for (const std::string scheme : {"", "usl_"}) {
    const fs::path failed = kRuns / ("trouble_" + scheme + "np2");
    const fs::path every_step = kRuns / ("trouble_" + scheme + "every_step_np2");
    const fs::path restarted = kRuns / ("trouble_" + scheme + "restart_np2");
    const auto trouble = read_checkpoint_points(failed / "checkpoint_trouble.h5");
    // The last interval checkpoint of the every-step run: the end of the last good step.
    CheckpointPoints last_good;
    int interval = 0;
    for (const auto& e : fs::directory_iterator(every_step)) {
      const std::string name = e.path().filename().string();
      if (!std::regex_match(name, std::regex(R"(checkpoint_[0-9]+\.h5)"))) continue;
      ++interval;
      auto c = read_checkpoint_points(e.path());
      if (interval == 1 || c.header.steps > last_good.header.steps) last_good = std::move(c);
    }
    ASSERT_GT(interval, 20) << every_step;  // one per good step (30 of them)
    EXPECT_EQ(last_good.header.reason, "interval");
    EXPECT_EQ(trouble.header.steps, 30u) << scheme;  // step 31 failed: the state after step 30
    // Same clock and every point's state bit for bit: nothing of the failing step is in it
    // (before the fix, the points processed before the failing one had moved).
    expect_identical(trouble, last_good, scheme + "trouble checkpoint vs the interval checkpoint of the step before");
    // Writing checkpoints does not change the run: the every-step run failed identically.
    expect_identical(read_checkpoint_points(every_step / "checkpoint_trouble.h5"), trouble, scheme + "every-step run");
    EXPECT_EQ(summary_message(every_step), summary_message(failed));
    // Restarted from the trouble checkpoint, the run fails again in the same step with the same
    // message, and leaves the same trouble checkpoint.
    const std::string message = summary_message(failed);
    EXPECT_NE(message.find("left the grid"), std::string::npos) << message;
    EXPECT_EQ(summary_message(restarted), message) << scheme;
    const auto again = read_checkpoint_points(restarted / "checkpoint_trouble.h5");
    EXPECT_EQ(again.header.reason, trouble.header.reason);
    expect_identical(again, trouble, scheme + "restart from the trouble checkpoint");
  }
}

}  // namespace
