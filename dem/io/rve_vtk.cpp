#include "dem/io/rve_vtk.hpp"

#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>

#include <vtkCellArray.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIdTypeArray.h>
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
  double rows[9];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) rows[3 * r + c] = L(r, c);
  lattice->InsertNextTuple(rows);
  grid->GetFieldData()->AddArray(lattice);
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

void RveVtkWriter::write(double time, const Particles& particles, const Mat3& L) {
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
    pd->SetActiveScalars("diameter");
    pd->SetActiveVectors("velocity");
    add_field_data(grid, time, L);
    write_grid(grid, dir_ + "/" + particle_name);
  }
  {  // the adaptive box [-Lxx/2, Lxx/2) x [-Lyy/2, Lyy/2) x [-Lzz/2, Lzz/2), one hexahedron
    const double hx = 0.5 * L(0, 0), hy = 0.5 * L(1, 1), hz = 0.5 * L(2, 2);
    const double corners[8][3] = {{-hx, -hy, -hz}, {hx, -hy, -hz}, {hx, hy, -hz}, {-hx, hy, -hz},
                                  {-hx, -hy, hz},  {hx, -hy, hz},  {hx, hy, hz},  {-hx, hy, hz}};
    vtkNew<vtkPoints> points;
    points->SetDataTypeToDouble();
    for (const auto& c : corners) points->InsertNextPoint(c);
    vtkNew<vtkUnstructuredGrid> grid;
    grid->SetPoints(points);
    const vtkIdType hex[8] = {0, 1, 2, 3, 4, 5, 6, 7};
    grid->InsertNextCell(VTK_HEXAHEDRON, 8, hex);
    add_field_data(grid, time, L);
    write_grid(grid, dir_ + "/" + box_name);
  }
  particle_files_.emplace_back(time, particle_name);
  box_files_.emplace_back(time, box_name);
  write_pvd(dir_ + "/rve.pvd", particle_files_);
  write_pvd(dir_ + "/box.pvd", box_files_);
}

}  // namespace talus::dem::io
