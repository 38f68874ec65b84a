// ParaView output read back by VTK's own XML reader (the client ParaView uses).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <vtkCell.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include "dem/io/rve_vtk.hpp"
#include "tests/scratch_dir.hpp"

using namespace talus::dem;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) { return talus::test::fresh_dir("talus_test_dem_io", name); }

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
  writer.write(0.25, p, L, L);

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
  ASSERT_NE(lattice->GetComponentName(2), nullptr);
  EXPECT_STREQ(lattice->GetComponentName(2), "xz");
  EXPECT_STREQ(lattice->GetComponentName(3), "yx");
  EXPECT_EQ(grid->GetFieldData()->GetArray("TimeValue")->GetTuple1(0), 0.25);
  // The active scalar is the speed |v| (not the constant diameter of a monodisperse packing).
  ASSERT_NE(pd->GetScalars(), nullptr);
  EXPECT_STREQ(pd->GetScalars()->GetName(), "speed");
  EXPECT_DOUBLE_EQ(pd->GetScalars()->GetTuple1(1), std::sqrt(1.5 * 1.5 + 2.0 * 2.0 + 0.25 * 0.25));
  EXPECT_EQ(pd->GetScalars()->GetTuple1(0), 0.0);
  ASSERT_NE(pd->GetVectors(), nullptr);
  EXPECT_STREQ(pd->GetVectors()->GetName(), "velocity");
}

// Corners of hexahedron `c` of a box file, as a 3 x 8 matrix.
Eigen::Matrix<double, 3, 8> corners_of(vtkUnstructuredGrid* box, vtkIdType c) {
  vtkCell* cell = box->GetCell(c);
  Eigen::Matrix<double, 3, 8> out;
  for (int k = 0; k < 8; ++k) box->GetPoint(cell->GetPointId(k), out.col(k).data());
  return out;
}

TEST(RveVtk, BoxFileHoldsTheAdaptiveCuboidAndThePeriodicCell) {
  const fs::path dir = fresh_dir("box");
  io::RveVtkWriter writer(dir.string());
  Mat3 L, cell;
  L << 1.6, 0.3, 1.0, 0.0, 2.0, 0.1, 0.0, 0.0, 2.2;
  cell << 1.6, 0.3, 12.0, 0.0, 2.0, 0.1, 0.0, 0.0, 2.2;  // the same lattice before a re-basis
  writer.write(1.0, three_spheres(), L, cell);
  const auto box = read(dir / "box_000000.vtu");
  ASSERT_EQ(box->GetNumberOfCells(), 2);
  EXPECT_EQ(box->GetCellType(0), VTK_HEXAHEDRON);
  EXPECT_EQ(box->GetCellType(1), VTK_HEXAHEDRON);
  vtkDataArray* kind = box->GetCellData()->GetArray("periodic_cell");
  ASSERT_NE(kind, nullptr);
  EXPECT_EQ(kind->GetTuple1(0), 0.0);
  EXPECT_EQ(kind->GetTuple1(1), 1.0);
  double b[6];
  box->GetCell(0)->GetBounds(b);
  EXPECT_EQ(b[0], -0.8);
  EXPECT_EQ(b[1], 0.8);
  EXPECT_EQ(b[2], -1.0);
  EXPECT_EQ(b[3], 1.0);
  EXPECT_EQ(b[4], -1.1);
  EXPECT_EQ(b[5], 1.1);
  // The cell: corner 0 at -(a1 + a2 + a3)/2, corners 1, 3, 4 one edge a1, a2, a3 from it, corner 6 opposite.
  const auto c = corners_of(box, 1);
  const Vec3 c0 = c.col(0), a1 = c.col(1) - c0, a2 = c.col(3) - c0, a3 = c.col(4) - c0;
  EXPECT_LT((c0 + 0.5 * (cell.col(0) + cell.col(1) + cell.col(2))).norm(), 1e-14);
  EXPECT_LT((a1 - cell.col(0)).norm(), 1e-14);  // round-off of the corner sums, |corner| ~ 7 m
  EXPECT_LT((a2 - cell.col(1)).norm(), 1e-14);
  EXPECT_LT((a3 - cell.col(2)).norm(), 1e-14);
  EXPECT_LT((c.col(6) + c0).norm(), 1e-14);
  // Positive orientation (VTK's hexahedron order): the cell volume comes out positive.
  EXPECT_GT(a1.cross(a2).dot(a3), 0.0);
}

// The cell of an Rve drawn after `steps` of `dt` under the constant simple shear G
// (G G = 0, so F = I + G t exactly), as 8 corners in the lab frame (Q x').
Eigen::Matrix<double, 3, 8> lab_cell_after_shear(const std::string& name, const Mat3& G, int steps, double dt,
                                                 Rve& rve) {
  const fs::path dir = fresh_dir(name);
  rve.advance(G, dt, steps);
  io::RveVtkWriter writer(dir.string());
  writer.write(rve);
  return rve.rotation() * corners_of(read(dir / "box_000000.vtu"), 1);
}

Rve one_sphere_rve() {
  Particles p;
  p.add(Vec3(0.0, 0.0, 0.0), 0.1, 2650.0);
  return Rve(RveParams{}, p, 2.0 * Mat3::Identity());
}

void expect_cell_is(const Eigen::Matrix<double, 3, 8>& c, const Mat3& edges) {
  // Tolerance: 4000 lattice updates of round-off 1e-16 on entries ~ 4 m.
  const Vec3 c0 = c.col(0);
  EXPECT_LT((c.col(1) - c0 - edges.col(0)).norm(), 1e-11);
  EXPECT_LT((c.col(3) - c0 - edges.col(1)).norm(), 1e-11);
  EXPECT_LT((c.col(4) - c0 - edges.col(2)).norm(), 1e-11);
}

// Upper shear dv_x/dz = 0.5 1/s for 4 s (gamma = 2): Q = I, the cell drawn is F L0, its
// top face moved 4 m along x.
TEST(RveVtk, CellOfAnRveIsItsStartingCellDeformed) {
  Mat3 G = Mat3::Zero();
  G(0, 2) = 0.5;
  Rve rve = one_sphere_rve();
  const auto c = lab_cell_after_shear("rve_cell_upper", G, 4000, 1e-3, rve);
  EXPECT_TRUE(rve.rotation().isIdentity(0.0));
  expect_cell_is(c, (Mat3::Identity() + 4.0 * G) * 2.0);  // F = I + G t, t = 4 s
  EXPECT_NEAR(c.col(4)(0) - c.col(0)(0), 4.0, 1e-11);
}

// Lower shear dv_z/dx = 0.5 1/s to gamma = 2: the RVE frame turns and the box is re-based
// (near gamma = 0.88), yet Q times the cell drawn is still F L0.
TEST(RveVtk, CellOfARebasedRveIsStillItsStartingCellDeformed) {
  Mat3 G = Mat3::Zero();
  G(2, 0) = 0.5;
  Rve rve = one_sphere_rve();
  const auto c = lab_cell_after_shear("rve_cell_lower", G, 4000, 1e-3, rve);
  EXPECT_GT(rve.rebases(), 0u);
  expect_cell_is(c, (Mat3::Identity() + 4.0 * G) * 2.0);  // F = I + G t, t = 4 s
}

TEST(RveVtk, CollectionListsOutputsByTime) {
  const fs::path dir = fresh_dir("collection");
  io::RveVtkWriter writer(dir.string());
  const Mat3 L = 2.0 * Mat3::Identity();
  for (int k = 0; k < 3; ++k) writer.write(0.5 * k, three_spheres(), L, L);
  const std::string pvd = text_of(dir / "rve.pvd");
  EXPECT_NE(pvd.find("timestep=\"0\" group=\"\" part=\"0\" file=\"rve_000000.vtu\""), std::string::npos) << pvd;
  EXPECT_NE(pvd.find("timestep=\"0.5\" group=\"\" part=\"0\" file=\"rve_000001.vtu\""), std::string::npos) << pvd;
  EXPECT_NE(pvd.find("timestep=\"1\" group=\"\" part=\"0\" file=\"rve_000002.vtu\""), std::string::npos) << pvd;
  EXPECT_NE(text_of(dir / "box.pvd").find("file=\"box_000002.vtu\""), std::string::npos);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(read(dir / ("rve_00000" + std::to_string(k) + ".vtu"))->GetNumberOfPoints(), 3);
}
