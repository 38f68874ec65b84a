// ParaView output read back by VTK's own XML reader (the client ParaView uses).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <vtkCellType.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include "dem/io/rve_vtk.hpp"

using namespace talus::dem;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "talus_test_dem_io" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

Particles three_spheres() {
  Particles p;
  p.add(Vec3(0.1, -0.2, 0.3), 0.10, 2650.0);
  p.add(Vec3(-0.9, 0.4, -0.95), 0.125, 2650.0);
  p.add(Vec3(0.5, 0.9, 0.0), 0.14, 2650.0);
  p.v[1] = Vec3(1.5, -2.0, 0.25);
  p.omega[2] = Vec3(-3.0, 4.0, 5.5);
  return p;
}

vtkSmartPointer<vtkUnstructuredGrid> read(const fs::path& file) {
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  reader->SetFileName(file.c_str());
  reader->Update();
  return reader->GetOutput();
}

std::string text_of(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(RveVtk, ParticlesReadBack) {
  const fs::path dir = fresh_dir("particles");
  io::RveVtkWriter writer(dir.string());
  Mat3 L;
  L << 2.0, 0.0, 7.5, 0.0, 2.0, 0.0, 0.0, 0.0, 1.8;
  const Particles p = three_spheres();
  writer.write(0.25, p, L);

  const auto grid = read(dir / "rve_000000.vtu");
  ASSERT_EQ(grid->GetNumberOfPoints(), 3);
  ASSERT_EQ(grid->GetNumberOfCells(), 3);
  for (vtkIdType c = 0; c < 3; ++c) EXPECT_EQ(grid->GetCellType(c), VTK_VERTEX);
  // Doubles are stored as Float64: values come back exactly.
  double x[3];
  grid->GetPoint(1, x);
  EXPECT_EQ(x[0], -0.9);
  EXPECT_EQ(x[2], -0.95);
  vtkPointData* pd = grid->GetPointData();
  ASSERT_NE(pd->GetArray("radius"), nullptr);
  ASSERT_NE(pd->GetArray("diameter"), nullptr);
  ASSERT_NE(pd->GetArray("velocity"), nullptr);
  ASSERT_NE(pd->GetArray("angular_velocity"), nullptr);
  EXPECT_EQ(pd->GetArray("radius")->GetTuple1(2), 0.14);
  EXPECT_EQ(pd->GetArray("diameter")->GetTuple1(1), 0.25);
  EXPECT_EQ(pd->GetArray("velocity")->GetNumberOfComponents(), 3);
  EXPECT_EQ(pd->GetArray("velocity")->GetComponent(1, 1), -2.0);
  EXPECT_EQ(pd->GetArray("angular_velocity")->GetComponent(2, 2), 5.5);
  EXPECT_EQ(pd->GetArray("angular_velocity")->GetComponent(0, 0), 0.0);
  vtkDataArray* lattice = grid->GetFieldData()->GetArray("lattice");
  ASSERT_NE(lattice, nullptr);
  EXPECT_EQ(lattice->GetComponent(0, 2), 7.5);  // row-major Lxz: the accumulated shear
  EXPECT_EQ(grid->GetFieldData()->GetArray("TimeValue")->GetTuple1(0), 0.25);
}

TEST(RveVtk, BoxIsTheAdaptiveCuboid) {
  const fs::path dir = fresh_dir("box");
  io::RveVtkWriter writer(dir.string());
  Mat3 L;
  L << 1.6, 0.3, 12.0, 0.0, 2.0, 0.1, 0.0, 0.0, 2.2;
  writer.write(1.0, three_spheres(), L);
  const auto box = read(dir / "box_000000.vtu");
  ASSERT_EQ(box->GetNumberOfCells(), 1);
  EXPECT_EQ(box->GetCellType(0), VTK_HEXAHEDRON);
  double b[6];
  box->GetBounds(b);
  EXPECT_EQ(b[0], -0.8);
  EXPECT_EQ(b[1], 0.8);
  EXPECT_EQ(b[2], -1.0);
  EXPECT_EQ(b[3], 1.0);
  EXPECT_EQ(b[4], -1.1);
  EXPECT_EQ(b[5], 1.1);
}

TEST(RveVtk, CollectionListsOutputsByTime) {
  const fs::path dir = fresh_dir("collection");
  io::RveVtkWriter writer(dir.string());
  const Mat3 L = 2.0 * Mat3::Identity();
  for (int k = 0; k < 3; ++k) writer.write(0.5 * k, three_spheres(), L);
  const std::string pvd = text_of(dir / "rve.pvd");
  EXPECT_NE(pvd.find("timestep=\"0\" group=\"\" part=\"0\" file=\"rve_000000.vtu\""), std::string::npos) << pvd;
  EXPECT_NE(pvd.find("timestep=\"0.5\" group=\"\" part=\"0\" file=\"rve_000001.vtu\""), std::string::npos) << pvd;
  EXPECT_NE(pvd.find("timestep=\"1\" group=\"\" part=\"0\" file=\"rve_000002.vtu\""), std::string::npos) << pvd;
  EXPECT_NE(text_of(dir / "box.pvd").find("file=\"box_000002.vtu\""), std::string::npos);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(read(dir / ("rve_00000" + std::to_string(k) + ".vtu"))->GetNumberOfPoints(), 3);
}
