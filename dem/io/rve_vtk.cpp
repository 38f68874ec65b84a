#include "dem/io/rve_vtk.hpp"

#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIdTypeArray.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridWriter.h>

namespace talus::dem::io {
namespace {

vtkNew<vtkDoubleArray> vector_array(const char* name, const std::vector<Vec3>& v) {
  vtkNew<vtkDoubleArray> a;
  a->SetName(name);
  a->SetNumberOfComponents(3);
  a->SetNumberOfTuples(static_cast<vtkIdType>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) a->SetTuple(static_cast<vtkIdType>(i), v[i].data());
  return a;
}

vtkNew<vtkDoubleArray> scalar_array(const char* name, const std::vector<double>& v, double scale = 1.0) {
  vtkNew<vtkDoubleArray> a;
  a->SetName(name);
  a->SetNumberOfTuples(static_cast<vtkIdType>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) a->SetValue(static_cast<vtkIdType>(i), scale * v[i]);
  return a;
}

// VTK component names of a 3x3 tensor stored row-major, so ParaView lists
// lattice_xz rather than lattice_2.
void name_tensor_components(vtkDoubleArray* a) {
  static const char* const names[9] = {"xx", "xy", "xz", "yx", "yy", "yz", "zx", "zy", "zz"};
  for (int c = 0; c < 9; ++c) a->SetComponentName(c, names[c]);
}

// Time and the full lattice travel as field data, so a reader sees L (with the
// accumulated shear Lxz) although the box drawn is the adaptive cuboid.
void add_field_data(vtkUnstructuredGrid* grid, double time, const Mat3& L) {
  vtkNew<vtkDoubleArray> t;
  t->SetName("TimeValue");
  t->InsertNextValue(time);
  grid->GetFieldData()->AddArray(t);
  vtkNew<vtkDoubleArray> lattice;
  lattice->SetName("lattice");  // row-major L, columns = lattice vectors a1 a2 a3
  lattice->SetNumberOfComponents(9);
  name_tensor_components(lattice);
  double rows[9];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) rows[3 * r + c] = L(r, c);
  lattice->InsertNextTuple(rows);
  grid->GetFieldData()->AddArray(lattice);
}

// Adds the parallelepiped spanned by the columns of `edges`, centred on 0, as one
// VTK_HEXAHEDRON (corner order: the face -a3/2 counter-clockwise, then +a3/2).
void add_hexahedron(vtkUnstructuredGrid* grid, vtkPoints* points, const Mat3& edges) {
  static const double signs[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                                     {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};
  vtkIdType hex[8];
  for (int k = 0; k < 8; ++k) {
    const Vec3 corner = 0.5 * edges * Vec3(signs[k][0], signs[k][1], signs[k][2]);
    hex[k] = points->InsertNextPoint(corner.data());
  }
  grid->InsertNextCell(VTK_HEXAHEDRON, 8, hex);
}

void write_grid(vtkUnstructuredGrid* grid, const std::string& path) {
  vtkNew<vtkXMLUnstructuredGridWriter> writer;
  writer->SetFileName(path.c_str());
  writer->SetInputData(grid);
  writer->SetDataModeToAppended();  // compact binary, zlib-compressed by default
  if (writer->Write() != 1) throw std::runtime_error("cannot write ParaView file '" + path + "'");
}

void write_pvd(const std::string& path, const std::vector<std::pair<double, std::string>>& files) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    out << "<?xml version=\"1.0\"?>\n"
           "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
           "  <Collection>\n";
    char time[32];
    for (const auto& [t, name] : files) {
      std::snprintf(time, sizeof time, "%.17g", t);
      out << "    <DataSet timestep=\"" << time << "\" group=\"\" part=\"0\" file=\"" << name << "\"/>\n";
    }
    out << "  </Collection>\n</VTKFile>\n";
    if (!out) throw std::runtime_error("cannot write ParaView collection '" + tmp + "'");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw std::runtime_error("cannot rename '" + tmp + "' to '" + path + "'");
}

}  // namespace

RveVtkWriter::RveVtkWriter(std::string dir) : dir_(std::move(dir)) {}

RveVtkWriter::Entries RveVtkWriter::read_collection(const std::string& pvd_path) {
  std::ifstream in(pvd_path);
  if (!in) throw std::runtime_error("cannot read ParaView collection '" + pvd_path + "'");
  std::stringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  if (s.find("<VTKFile type=\"Collection\"") == std::string::npos || s.find("</VTKFile>") == std::string::npos)
    throw std::runtime_error("'" + pvd_path + "' is not a complete ParaView collection (.pvd)");
  // The lines write_pvd() writes: timestep printed with %.17g, so it reads back exactly.
  static const std::regex entry(R"re(<DataSet timestep="([^"]+)" group="" part="0" file="([^"]+)"/>)re");
  Entries out;
  for (auto it = std::sregex_iterator(s.begin(), s.end(), entry); it != std::sregex_iterator(); ++it) {
    std::size_t used = 0;
    double t = 0.0;
    try {
      t = std::stod((*it)[1].str(), &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != (*it)[1].str().size()) throw std::runtime_error("bad timestep '" + (*it)[1].str() + "' in '" + pvd_path + "'");
    out.emplace_back(t, (*it)[2].str());
  }
  return out;
}

void RveVtkWriter::resume(Entries particle_files, Entries box_files) {
  particle_files_ = std::move(particle_files);
  box_files_ = std::move(box_files);
}

void RveVtkWriter::write(double time, const Particles& particles, const Mat3& L, const Mat3& cell) {
  char index[16];
  std::snprintf(index, sizeof index, "%06d", outputs());
  const std::string particle_name = std::string("rve_") + index + ".vtu";
  const std::string box_name = std::string("box_") + index + ".vtu";

  {  // particles: one vertex cell each, so every ParaView filter sees them
    const auto n = static_cast<vtkIdType>(particles.size());
    vtkNew<vtkPoints> points;
    points->SetDataTypeToDouble();
    points->SetNumberOfPoints(n);
    for (vtkIdType i = 0; i < n; ++i) points->SetPoint(i, particles.x[static_cast<std::size_t>(i)].data());
    vtkNew<vtkCellArray> cells;
    cells->AllocateExact(n, n);
    for (vtkIdType i = 0; i < n; ++i) cells->InsertNextCell(1, &i);
    vtkNew<vtkUnstructuredGrid> grid;
    grid->SetPoints(points);
    grid->SetCells(VTK_VERTEX, cells);
    vtkPointData* pd = grid->GetPointData();
    // The active scalar: what a user colours by first (radius and diameter are
    // constant in a monodisperse packing).
    std::vector<double> speed(particles.size());
    for (std::size_t i = 0; i < speed.size(); ++i) speed[i] = particles.v[i].norm();
    pd->AddArray(scalar_array("speed", speed));
    pd->AddArray(scalar_array("radius", particles.radius));
    // Glyph with the default sphere (radius 0.5) scaled by "diameter" draws true sizes.
    pd->AddArray(scalar_array("diameter", particles.radius, 2.0));
    pd->AddArray(vector_array("velocity", particles.v));
    pd->AddArray(vector_array("angular_velocity", particles.omega));
    vtkNew<vtkIdTypeArray> id;
    id->SetName("id");
    id->SetNumberOfTuples(n);
    for (vtkIdType i = 0; i < n; ++i) id->SetValue(i, i);
    pd->AddArray(id);
    pd->SetActiveScalars("speed");
    pd->SetActiveVectors("velocity");
    add_field_data(grid, time, L);
    write_grid(grid, dir_ + "/" + particle_name);
  }
  {  // the adaptive box [-Lxx/2, Lxx/2) x [-Lyy/2, Lyy/2) x [-Lzz/2, Lzz/2) and the periodic cell
    vtkNew<vtkPoints> points;
    points->SetDataTypeToDouble();
    vtkNew<vtkUnstructuredGrid> grid;
    grid->SetPoints(points);
    add_hexahedron(grid, points, L.diagonal().asDiagonal().toDenseMatrix());
    add_hexahedron(grid, points, cell);
    vtkNew<vtkIntArray> kind;
    kind->SetName("periodic_cell");  // 0: the adaptive box, 1: the periodic cell
    kind->InsertNextValue(0);
    kind->InsertNextValue(1);
    grid->GetCellData()->AddArray(kind);
    grid->GetCellData()->SetActiveScalars("periodic_cell");
    add_field_data(grid, time, L);
    write_grid(grid, dir_ + "/" + box_name);
  }
  particle_files_.emplace_back(time, particle_name);
  box_files_.emplace_back(time, box_name);
  write_pvd(dir_ + "/rve.pvd", particle_files_);
  write_pvd(dir_ + "/box.pvd", box_files_);
}

}  // namespace talus::dem::io
