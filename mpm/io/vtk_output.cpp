#include "mpm/io/vtk_output.hpp"

#include <cstdio>
#include <fstream>
#include <iomanip>
#include <regex>
#include <sstream>
#include <stdexcept>

#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkIntArray.h>
#include <vtkMPIController.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkRectilinearGrid.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPUnstructuredGridWriter.h>
#include <vtkXMLRectilinearGridWriter.h>

namespace talus::mpm::io {

namespace fs = std::filesystem;

struct VtkMpiSession::Impl {
  vtkMPIController* controller = nullptr;
};

VtkMpiSession::VtkMpiSession() : impl_(std::make_unique<Impl>()) {
  impl_->controller = vtkMPIController::New();
  impl_->controller->Initialize(nullptr, nullptr, /*initializedExternally=*/1);
  vtkMultiProcessController::SetGlobalController(impl_->controller);
}

VtkMpiSession::~VtkMpiSession() {
  vtkMultiProcessController::SetGlobalController(nullptr);
  impl_->controller->Finalize(/*finalizedExternally=*/1);
  impl_->controller->Delete();
}

namespace {

constexpr const char* kTensorComponents[9] = {"xx", "xy", "xz", "yx", "yy", "yz", "zx", "zy", "zz"};

// VTK 9.1's parallel writer leaves component names out of the .pvtu, and its
// reader (ParaView's) takes each array's metadata from there: add them to the
// <PDataArray> of every tensor field. The .pvtu is XML only (pieces hold the data).
void name_pvtu_tensor_components(const fs::path& pvtu, const std::vector<Field>& fields) {
  std::string text;
  {
    std::ifstream in(pvtu);
    std::stringstream s;
    s << in.rdbuf();
    text = s.str();
  }
  for (const auto& f : fields) {
    if (f.components != 9) continue;
    const std::string tag = "Name=\"" + f.name + "\" NumberOfComponents=\"9\"";
    const auto at = text.find(tag);
    if (at == std::string::npos) throw std::runtime_error(pvtu.string() + ": no PDataArray for field '" + f.name + "'");
    std::string names;
    for (int c = 0; c < 9; ++c) names += " ComponentName" + std::to_string(c) + "=\"" + kTensorComponents[c] + "\"";
    text.insert(at + tag.size(), names);
  }
  const fs::path tmp = pvtu.string() + ".tmp";
  std::ofstream(tmp) << text;
  fs::rename(tmp, pvtu);
}

vtkNew<vtkDoubleArray> make_array(const Field& f, std::size_t entries, const std::string& where) {
  if (f.components < 1 || f.values.size() != entries * static_cast<std::size_t>(f.components))
    throw std::invalid_argument(where + ": field '" + f.name + "' has " + std::to_string(f.values.size()) +
                                " values, expected " + std::to_string(entries) + " x " +
                                std::to_string(f.components));
  vtkNew<vtkDoubleArray> a;
  a->SetName(f.name.c_str());
  a->SetNumberOfComponents(f.components);
  if (f.components == 9)  // a 3x3 tensor, row-major (Field): ParaView then lists stress_xy, not stress_1
    for (int c = 0; c < 9; ++c) a->SetComponentName(c, kTensorComponents[c]);
  a->SetNumberOfTuples(static_cast<vtkIdType>(entries));
  std::copy(f.values.begin(), f.values.end(), a->GetPointer(0));
  return a;
}

}  // namespace

void write_points_pvtu(const fs::path& pvtu, std::span<const double> positions,
                       const std::vector<Field>& fields, const std::vector<IntField>& int_fields) {
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  auto* controller = vtkMultiProcessController::GetGlobalController();
  if (size > 1 && (controller == nullptr || controller->GetNumberOfProcesses() != size))
    throw std::logic_error("write_points_pvtu: no VtkMpiSession is alive; the .pvtu would list one piece only");
  if (positions.size() % 3 != 0) throw std::invalid_argument("write_points_pvtu: positions must be n*3");
  const std::size_t n = positions.size() / 3;

  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(n));
  std::copy(positions.begin(), positions.end(), static_cast<double*>(points->GetVoidPointer(0)));
  vtkNew<vtkUnstructuredGrid> grid;
  grid->SetPoints(points);
  // One VTK_VERTEX per point: without cells the parallel writer treats the piece as empty.
  grid->Allocate(static_cast<vtkIdType>(n));
  for (vtkIdType i = 0; i < static_cast<vtkIdType>(n); ++i) grid->InsertNextCell(VTK_VERTEX, 1, &i);
  for (const auto& f : fields) grid->GetPointData()->AddArray(make_array(f, n, pvtu.string()));
  for (const auto& f : int_fields) {
    if (f.values.size() != n)
      throw std::invalid_argument(pvtu.string() + ": field '" + f.name + "' has wrong length");
    vtkNew<vtkIntArray> a;
    a->SetName(f.name.c_str());
    a->SetNumberOfTuples(static_cast<vtkIdType>(n));
    std::copy(f.values.begin(), f.values.end(), a->GetPointer(0));
    grid->GetPointData()->AddArray(a);
  }

  vtkNew<vtkXMLPUnstructuredGridWriter> writer;
  if (controller != nullptr) writer->SetController(controller);
  writer->SetInputData(grid);
  writer->SetFileName(pvtu.string().c_str());
  writer->SetNumberOfPieces(size);
  writer->SetStartPiece(rank);
  writer->SetEndPiece(rank);
  writer->SetUseSubdirectory(true);  // pieces in <name>/, keeps the output folder readable
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();  // raw binary: smaller and faster than base64
  writer->SetCompressorTypeToNone();
  if (writer->Write() != 1) throw std::runtime_error("cannot write " + pvtu.string());
  if (rank == 0) name_pvtu_tensor_components(pvtu, fields);  // rank 0 wrote the .pvtu in Write()
}

void write_grid_vtr(const fs::path& vtr, std::array<double, 3> origin, std::array<double, 3> spacing,
                    std::array<int, 3> nodes, const std::vector<Field>& node_fields) {
  vtkNew<vtkRectilinearGrid> grid;
  grid->SetDimensions(nodes[0], nodes[1], nodes[2]);
  vtkNew<vtkDoubleArray> coords[3];
  for (int d = 0; d < 3; ++d) {
    // Named: VTK names an unnamed array after its address, so identical runs would differ byte for byte.
    coords[d]->SetName(std::string(1, static_cast<char>('x' + d)).c_str());
    coords[d]->SetNumberOfTuples(nodes[d]);
    for (int i = 0; i < nodes[d]; ++i) coords[d]->SetValue(i, origin[d] + i * spacing[d]);
  }
  grid->SetXCoordinates(coords[0]);
  grid->SetYCoordinates(coords[1]);
  grid->SetZCoordinates(coords[2]);
  const std::size_t count = static_cast<std::size_t>(nodes[0]) * nodes[1] * nodes[2];
  for (const auto& f : node_fields) grid->GetPointData()->AddArray(make_array(f, count, vtr.string()));
  vtkNew<vtkXMLRectilinearGridWriter> writer;
  writer->SetInputData(grid);
  writer->SetFileName(vtr.string().c_str());
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  writer->SetCompressorTypeToNone();
  if (writer->Write() != 1) throw std::runtime_error("cannot write " + vtr.string());
}

PvdSeries::PvdSeries(fs::path pvd) : pvd_(std::move(pvd)) {}

void PvdSeries::load_existing(double up_to) {
  entries_.clear();
  std::ifstream in(pvd_);
  if (!in) return;
  // We wrote this file ourselves: one <DataSet timestep=".." ... file=".."/> per line.
  static const std::regex line(R"re(<DataSet\s+timestep="([^"]+)"[^>]*\sfile="([^"]+)")re");
  std::string text;
  while (std::getline(in, text)) {
    std::smatch m;
    if (!std::regex_search(text, m, line)) continue;
    const double t = std::stod(m[1].str());
    if (t <= up_to) entries_.emplace_back(t, m[2].str());
  }
}

void PvdSeries::add(double time, const std::string& file) {
  // A file written again (a restart from an earlier checkpoint reuses its numbers) holds the new time only.
  std::erase_if(entries_, [&](const auto& e) { return e.second == file; });
  entries_.emplace_back(time, file);
  write();
}

void PvdSeries::write() const {
  const fs::path tmp = pvd_.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << "<?xml version=\"1.0\"?>\n"
        << "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n";
    out << std::setprecision(17);
    for (const auto& [t, file] : entries_)
      out << "    <DataSet timestep=\"" << t << "\" group=\"\" part=\"0\" file=\"" << file << "\"/>\n";
    out << "  </Collection>\n</VTKFile>\n";
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, pvd_);
}

}  // namespace talus::mpm::io
