#include "app/rve_point_output.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <cstdlib>
#include <fstream>
#include <string>
#include <limits>
#include <stdexcept>

#include "app/rve_stress_csv.hpp"
#include "coupling/dem_rve_material.hpp"
#include "dem/io/rve_vtk.hpp"
#include "mpm/time_reached.hpp"

namespace talus::app {

namespace fs = std::filesystem;

namespace {
const coupling::RvePointState* rve_of(const std::unique_ptr<mpm::MaterialState>& s) {
  return dynamic_cast<const coupling::RvePointState*>(s.get());
}
}  // namespace

namespace {

std::size_t columns(const std::string& line) { return static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) + 1; }

// Rows of `csv` with a time the clock t (s) has reached, each checked; throws naming the file and the row.
std::size_t rows_up_to(const fs::path& csv, double t) {
  std::ifstream in(csv);
  std::string line;
  const std::string header = kRveStressHeader;
  if (!std::getline(in, line) || line != header)
    throw std::runtime_error("'" + csv.string() + "' does not start with the stress.csv header of talus rve");
  std::size_t rows = 0, number = 1;
  double last = -std::numeric_limits<double>::infinity();
  while (std::getline(in, line)) {
    ++number;
    if (in.eof()) break;  // no newline: a row cut short by a kill, necessarily after the checkpoint
    std::istringstream fields(line);
    std::string field;
    double time = std::nan("");
    bool numbers = columns(line) == columns(header);
    for (std::size_t c = 0; numbers && std::getline(fields, field, ','); ++c) {
      char* end = nullptr;
      const double v = std::strtod(field.c_str(), &end);
      numbers = !field.empty() && end != field.c_str() && *end == '\0';
      if (c == 0) time = v;
    }
    if (!numbers || !(time > last))
      throw std::runtime_error("'" + csv.string() + "' line " + std::to_string(number) +
                               " is not a stress.csv row of this run (" +
                               (numbers ? "time not after the row before" : "not " + std::to_string(columns(header)) +
                                                                                " numbers") + "): '" + line.substr(0, 80) + "'");
    last = time;
    if (!mpm::time_reached(t, time)) break;  // rows are in time order: the rest is past the checkpoint
    ++rows;
  }
  return rows;
}

}  // namespace

std::string rve_point_series_disagreement(const fs::path& out, double t) {
  std::error_code ec;
  if (!fs::is_directory(out, ec)) return "";
  try {
    for (const auto& entry : fs::directory_iterator(out)) {
      const fs::path dir = entry.path();
      if (!entry.is_directory() || dir.filename().string().rfind("rve_point_", 0) != 0) continue;
      std::size_t outputs = 0;  // rve.pvd entries after the start, up to the checkpoint
      if (fs::exists(dir / "rve.pvd"))
        for (const auto& e : dem::io::RveVtkWriter::read_collection((dir / "rve.pvd").string()))
          outputs += e.first > 0 && mpm::time_reached(t, e.first);
      const std::size_t rows = fs::exists(dir / "stress.csv") ? rows_up_to(dir / "stress.csv", t) : 0;
      if (rows != outputs)
        return "'" + (dir / "stress.csv").string() + "' " +
               (fs::exists(dir / "stress.csv") ? "holds " + std::to_string(rows) + " rows" : std::string("is missing")) +
               " up to the checkpoint time, but '" + (dir / "rve.pvd").string() + "' lists " +
               std::to_string(outputs) + " outputs after the start (missing, emptied or another run's files)";
    }
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

template <int D>
void RvePointOutput<D>::resolve(const mpm::MaterialPoints<D>& points, MPI_Comm comm) {
  ids_ = selection_.ids;
  for (std::size_t k = 0; k + D <= selection_.near.size(); k += D) {
    struct { double distance; int rank; } mine{std::numeric_limits<double>::infinity(), 0}, best{};
    MPI_Comm_rank(comm, &mine.rank);
    std::uint64_t id = 0;
    for (std::size_t p = 0; p < points.size(); ++p) {
      if (!rve_of(points.state_object[p])) continue;
      double d2 = 0;
      for (int d = 0; d < D; ++d) d2 += (points.x(p)[d] - selection_.near[k + std::size_t(d)]) * (points.x(p)[d] - selection_.near[k + std::size_t(d)]);
      if (d2 < mine.distance) mine.distance = d2, id = points.id[p];
    }
    MPI_Allreduce(&mine, &best, 1, MPI_DOUBLE_INT, MPI_MINLOC, comm);
    if (!std::isfinite(best.distance)) throw RvePointSelectionError("output.rve_near", "the scene has no RVE-backed point (no material of type dem_rve in a body)");
    MPI_Bcast(&id, 1, MPI_UINT64_T, best.rank, comm);
    ids_.push_back(id);
  }
  std::sort(ids_.begin(), ids_.end());
  ids_.erase(std::unique(ids_.begin(), ids_.end()), ids_.end());
  // Every selected id must be an RVE-backed point somewhere.
  for (std::uint64_t id : ids_) {
    int here = 0, anywhere = 0;
    for (std::size_t p = 0; p < points.size(); ++p) here |= points.id[p] == id && rve_of(points.state_object[p]);
    MPI_Allreduce(&here, &anywhere, 1, MPI_INT, MPI_MAX, comm);
    if (!anywhere)
      throw RvePointSelectionError("output.rve_points", "no RVE-backed material point has id " + std::to_string(id) +
                                                          " (ids count the points of all bodies from 0, in body order)");
  }
}

template <int D>
void RvePointOutput<D>::write(const mpm::MaterialPoints<D>& points, double time, const fs::path& out) {
  for (std::size_t p = 0; p < points.size(); ++p) {
    if (!std::binary_search(ids_.begin(), ids_.end(), points.id[p])) continue;
    const coupling::RvePointState* s = rve_of(points.state_object[p]);
    const fs::path dir = out / ("rve_point_" + std::to_string(points.id[p]));
    fs::create_directories(dir);
    // The series goes on from its files (the point may have been written by another
    // rank last time); entries past `time` belong to a run that was restarted earlier.
    dem::io::RveVtkWriter writer(dir.string());
    dem::io::RveVtkWriter::Entries particles, boxes;
    auto kept = [&](const fs::path& pvd, dem::io::RveVtkWriter::Entries& into) {
      if (!fs::exists(pvd)) return;
      for (auto& e : dem::io::RveVtkWriter::read_collection(pvd.string()))
        if (e.first < time) into.push_back(std::move(e));
    };
    kept(dir / "rve.pvd", particles);
    kept(dir / "box.pvd", boxes);
    if (particles.size() != boxes.size()) particles.clear(), boxes.clear();
    writer.resume(std::move(particles), std::move(boxes));
    const dem::Rve& rve = s->rve();
    writer.write(time, rve.particles(), rve.lattice(),
                 rve.rotation().transpose() * rve.deformation_gradient() * rve.reference_lattice());
    // A row once the point has been updated (the t = 0 output has no stress average yet).
    if (s->average.steps > 0)
      append_stress_row(dir / "stress.csv", points.id[p], time, rve_stress_row(time, rve, s->average));
  }
}

template <int D>
void RvePointOutput<D>::append_stress_row(const fs::path& file, std::uint64_t id, double time, const std::string& row) {
  const auto at = std::lower_bound(csv_started_.begin(), csv_started_.end(), id);
  if (at == csv_started_.end() || *at != id) {
    // First row of this point on this rank: keep the file's rows before `time` (another
    // rank's, or a restarted run's up to its checkpoint), drop those of a run continued earlier.
    csv_started_.insert(at, id);
    std::string kept = std::string(kRveStressHeader) + "\n";
    if (std::ifstream in(file); in) {
      std::string line;
      std::getline(in, line);
      while (std::getline(in, line))
        if (!line.empty() && std::strtod(line.c_str(), nullptr) < time) kept += line + "\n";
    }
    const fs::path tmp = file.string() + ".tmp";
    std::ofstream(tmp) << kept;
    fs::rename(tmp, file);
  }
  std::ofstream(file, std::ios::app) << row;
}

template class RvePointOutput<2>;
template class RvePointOutput<3>;

}  // namespace talus::app
