// ParaView output and checkpoints under 1, 2 and 3 ranks, read back with VTK's own
// XML readers and with the checkpoint reader.
#include <filesystem>
#include <fstream>
#include <numeric>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <mpi.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkRectilinearGrid.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPUnstructuredGridReader.h>
#include <vtkXMLRectilinearGridReader.h>

#include "mpm/io/checkpoint.hpp"
#include "mpm/io/vtk_output.hpp"
#include "tests/mpm_parallel/mpi_world.hpp"
#include "tests/scratch_dir.hpp"

namespace {

namespace fs = std::filesystem;
using namespace talus::mpm;


std::string text_of(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A fresh directory shared by all ranks, named after the test and the rank count.
fs::path shared_dir(const std::string& name) {
  const fs::path dir = talus::test::scratch_dir("talus_mpm_parallel") / (name + "_np" + std::to_string(world_size()));
  if (world_rank() == 0) {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  MPI_Barrier(MPI_COMM_WORLD);
  return dir;
}

TEST(PointsPvtu, ListsEveryRanksPieceAndReadsBackWhole) {
  const fs::path dir = shared_dir("pvtu");
  io::VtkMpiSession vtk;
  // Rank r holds r + 2 points at x = 10 r + k, with fields derived from (r, k).
  const int r = world_rank();
  const std::size_t n = static_cast<std::size_t>(r) + 2;
  std::vector<double> pos(3 * n), stress(9 * n), vel(3 * n), mass(n);
  std::vector<std::int32_t> rank(n, r);
  for (std::size_t k = 0; k < n; ++k) {
    pos[3 * k] = 10.0 * r + static_cast<double>(k);
    pos[3 * k + 1] = 1;
    pos[3 * k + 2] = 0;
    for (int c = 0; c < 9; ++c) stress[9 * k + c] = 100.0 * r + c;
    vel[3 * k] = -1.0 * r;
    mass[k] = 1.0 + static_cast<double>(k);
  }
  const fs::path pvtu = dir / "points_00000.pvtu";
  io::write_points_pvtu(pvtu, pos, {{"stress", 9, stress}, {"velocity", 3, vel}, {"mass", 1, mass}},
                        {{"rank", rank}});
  MPI_Barrier(MPI_COMM_WORLD);
  std::size_t total = 0;
  for (int q = 0; q < world_size(); ++q) total += static_cast<std::size_t>(q) + 2;

  if (r == 0) {
    // The summary file names one piece per rank (design.md: else ParaView shows part of the scene).
    std::ifstream in(pvtu);
    std::stringstream text;
    text << in.rdbuf();
    const std::string s = text.str();
    for (int q = 0; q < world_size(); ++q)
      EXPECT_NE(s.find("points_00000/points_00000_" + std::to_string(q) + ".vtu"), std::string::npos) << s;
    const std::regex piece("<Piece ");
    EXPECT_EQ(std::distance(std::sregex_iterator(s.begin(), s.end(), piece), std::sregex_iterator()), world_size());

    vtkNew<vtkXMLPUnstructuredGridReader> reader;
    reader->SetFileName(pvtu.string().c_str());
    reader->Update();
    vtkUnstructuredGrid* grid = reader->GetOutput();
    ASSERT_NE(grid, nullptr);
    EXPECT_EQ(static_cast<std::size_t>(grid->GetNumberOfPoints()), total);
    EXPECT_EQ(static_cast<std::size_t>(grid->GetNumberOfCells()), total);  // one VTK_VERTEX per point
    auto* pd = grid->GetPointData();
    ASSERT_NE(pd->GetArray("stress"), nullptr);
    ASSERT_NE(pd->GetArray("velocity"), nullptr);
    ASSERT_NE(pd->GetArray("mass"), nullptr);
    ASSERT_NE(pd->GetArray("rank"), nullptr);
    EXPECT_EQ(pd->GetArray("stress")->GetNumberOfComponents(), 9);
    // Row-major tensor components carry VTK names, so ParaView lists stress_xy rather than stress_1.
    const char* names[9] = {"xx", "xy", "xz", "yx", "yy", "yz", "zx", "zy", "zz"};
    for (int c = 0; c < 9; ++c) {
      ASSERT_NE(pd->GetArray("stress")->GetComponentName(c), nullptr) << c;
      EXPECT_STREQ(pd->GetArray("stress")->GetComponentName(c), names[c]);
    }
    EXPECT_EQ(pd->GetArray("velocity")->GetNumberOfComponents(), 3);
    // Values survive exactly (raw binary Float64): each point's stress/velocity follow from its rank.
    for (vtkIdType i = 0; i < grid->GetNumberOfPoints(); ++i) {
      const double q = pd->GetArray("rank")->GetTuple1(i);
      EXPECT_EQ(grid->GetPoint(i)[0] - 10.0 * q, std::floor(grid->GetPoint(i)[0] - 10.0 * q));
      EXPECT_EQ(pd->GetArray("stress")->GetComponent(i, 4), 100.0 * q + 4);
      EXPECT_EQ(pd->GetArray("velocity")->GetComponent(i, 0), -q);
    }
  }
}

TEST(GridVtrAndPvd, ReadBackAndRestartKeepsEarlierEntries) {
  const fs::path dir = shared_dir("vtr");
  if (world_rank() != 0) return;
  const std::array<int, 3> nodes{4, 3, 1};
  std::vector<double> mass(12), vel(36, 0.0);
  std::iota(mass.begin(), mass.end(), 0.0);
  io::write_grid_vtr(dir / "grid_00000.vtr", {-0.1, -0.1, 0}, {0.1, 0.1, 1}, nodes, {{"mass", 1, mass}, {"velocity", 3, vel}});
  vtkNew<vtkXMLRectilinearGridReader> reader;
  reader->SetFileName((dir / "grid_00000.vtr").string().c_str());
  reader->Update();
  EXPECT_EQ(reader->GetOutput()->GetNumberOfPoints(), 12);
  EXPECT_EQ(reader->GetOutput()->GetPointData()->GetArray("mass")->GetTuple1(7), 7.0);
  EXPECT_STREQ(reader->GetOutput()->GetXCoordinates()->GetName(), "x");
  EXPECT_STREQ(reader->GetOutput()->GetYCoordinates()->GetName(), "y");
  EXPECT_STREQ(reader->GetOutput()->GetZCoordinates()->GetName(), "z");
  EXPECT_EQ(reader->GetOutput()->GetXCoordinates()->GetTuple1(3), -0.1 + 3 * 0.1);
  // The same grid written again is the same file, byte for byte (an unnamed array is
  // named after its address, which a second allocation may or may not reuse, so the
  // names are also checked in the text).
  io::write_grid_vtr(dir / "grid_again.vtr", {-0.1, -0.1, 0}, {0.1, 0.1, 1}, nodes, {{"mass", 1, mass}, {"velocity", 3, vel}});
  const std::string first = text_of(dir / "grid_00000.vtr");
  EXPECT_EQ(first, text_of(dir / "grid_again.vtr"));
  EXPECT_EQ(first.find("Name=\"Array 0x"), std::string::npos);

  io::PvdSeries pvd(dir / "scene.pvd");
  pvd.add(0.0, "a.pvtu");
  pvd.add(0.5, "b.pvtu");
  pvd.add(1.0, "c.pvtu");
  io::PvdSeries again(dir / "scene.pvd");
  again.load_existing(0.5);  // restart at t = 0.5: later outputs will be rewritten
  EXPECT_EQ(again.size(), 2u);
  // A file written again (a restart from an earlier checkpoint reuses its numbers) is listed once, at its new time.
  again.add(0.75, "b.pvtu");
  const std::string text = text_of(dir / "scene.pvd");
  EXPECT_EQ(again.size(), 2u);
  EXPECT_EQ(text.find("b.pvtu"), text.rfind("b.pvtu")) << text;
  EXPECT_NE(text.find("timestep=\"0.75\""), std::string::npos) << text;
}

TEST(Checkpoint, RoundTripsEachRanksBytesAndReadableFields) {
  const fs::path dir = shared_dir("checkpoint");
  const int r = world_rank();
  const std::size_t n = static_cast<std::size_t>(r) + 1;
  std::vector<std::byte> packed(17 * n + 3);
  for (std::size_t i = 0; i < packed.size(); ++i) packed[i] = static_cast<std::byte>((i * 31 + static_cast<std::size_t>(r)) & 0xff);
  std::vector<std::uint64_t> id(n);
  std::vector<double> mass(n), volume(n), position(2 * n), velocity(2 * n), stress(9 * n);
  for (std::size_t k = 0; k < n; ++k) {
    id[k] = 100 * static_cast<std::uint64_t>(r) + k;
    mass[k] = 1.0 / (1.0 + static_cast<double>(id[k]));
    volume[k] = 1e-3 * mass[k];  // a point has volume > 0 (the reader refuses 0)
    position[2 * k] = static_cast<double>(id[k]);
    stress[9 * k + 4] = -static_cast<double>(id[k]);
  }
  io::CheckpointHeader h;
  h.dimension = 2;
  h.time = 0.125;
  h.steps = 42;
  h.dt = 1e-3;
  h.next_output = 3;
  h.next_checkpoint = 2;
  h.reason = "interval";
  h.scene = "[grid]\ndimension = 2\n";
  const fs::path file = dir / "c.h5";
  io::write_checkpoint(MPI_COMM_WORLD, file, h, packed, n, {id, mass, volume, position, velocity, stress});
  EXPECT_FALSE(fs::exists(file.string() + ".tmp"));

  const auto back = io::read_checkpoint(MPI_COMM_WORLD, file);
  EXPECT_TRUE(back.same_ranks);
  ASSERT_EQ(back.images.size(), 1u);
  EXPECT_EQ(back.images[0], packed);  // exact bytes: the basis of bitwise restart
  EXPECT_EQ(back.header.steps, 42u);
  EXPECT_EQ(back.header.time, 0.125);
  EXPECT_EQ(back.header.next_output, 3u);
  EXPECT_EQ(back.header.scene, h.scene);
  EXPECT_EQ(back.header.ranks, world_size());

  if (r == 0) {
    const auto pts = io::read_checkpoint_points(file);
    std::size_t total = 0;
    for (int q = 0; q < world_size(); ++q) total += static_cast<std::size_t>(q) + 1;
    ASSERT_EQ(pts.id.size(), total);
    for (std::size_t k = 0; k < total; ++k) {
      EXPECT_EQ(pts.position[2 * k], static_cast<double>(pts.id[k]));
      EXPECT_EQ(pts.stress[9 * k + 4], -static_cast<double>(pts.id[k]));
      EXPECT_EQ(pts.rank[k], static_cast<int>(pts.id[k] / 100));
    }
  }
}

TEST(Checkpoint, BadFilesGiveErrorsNamingFileAndProblem) {
  const fs::path dir = shared_dir("badcheckpoint");
  const fs::path text = dir / "not_hdf5.h5";
  if (world_rank() == 0) std::ofstream(text) << "this is not HDF5\n";
  MPI_Barrier(MPI_COMM_WORLD);
  auto message_of = [](const fs::path& f) {
    try {
      (void)io::read_checkpoint(MPI_COMM_WORLD, f);
    } catch (const io::CheckpointError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string missing = message_of(dir / "missing.h5");
  EXPECT_NE(missing.find("missing.h5"), std::string::npos) << missing;
  EXPECT_NE(missing.find("no such file"), std::string::npos) << missing;
  const std::string garbage = message_of(text);
  EXPECT_NE(garbage.find("not_hdf5.h5"), std::string::npos) << garbage;
  EXPECT_NE(garbage.find("not an HDF5 file"), std::string::npos) << garbage;
}

}  // namespace
