// Looking inside material points: the RVE particles of the points a scene selects
// (output.rve_points by id, output.rve_near by position) as one ParaView series per
// point, DIR/rve_point_<id>/rve.pvd and box.pvd, at every output of `talus run`, and
// a stress.csv with the columns of `talus rve` (each row averaged over the substeps of
// the MPM step that ends at the output).
// The rank that holds a point writes its files (points migrate between outputs).
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <mpi.h>

#include "mpm/material_points.hpp"

namespace talus::app {

// A selection that names no RVE-backed point: `key` is the scene key at fault.
class RvePointSelectionError : public std::runtime_error {
 public:
  RvePointSelectionError(std::string key, const std::string& what) : std::runtime_error(what), key(std::move(key)) {}
  std::string key;
};

struct RvePointSelection {
  std::vector<std::uint64_t> ids;  // output.rve_points
  std::vector<double> near;        // output.rve_near, D values per position
};

// A restart into its own directory `out` at checkpoint time `t` (s): every per-point series
// there (rve_point_<id>/) must be the run's up to t, as talus rve checks its own: stress.csv
// with talus rve's header and well-formed rows (numbers, the header's column count, time in
// order), one row for each rve.pvd entry at 0 < t' <= t (the two are written together), a
// readable rve.pvd. Returns what is wrong ("" when nothing), naming the file.
std::string rve_point_series_disagreement(const std::filesystem::path& out, double t);

template <int D>
class RvePointOutput {
 public:
  explicit RvePointOutput(RvePointSelection selection) : selection_(std::move(selection)) {}
  // Collective: resolves each position to the nearest RVE-backed point (its id);
  // an id that names no RVE-backed point, or a position with none to be near, throws
  // RvePointSelectionError (talus run calls this while validating, for exit 2).
  void resolve(const mpm::MaterialPoints<D>& points, MPI_Comm comm);
  // Each rank writes the selected points it holds, at simulated time `time` (s).
  void write(const mpm::MaterialPoints<D>& points, double time, const std::filesystem::path& out);
  const std::vector<std::uint64_t>& ids() const { return ids_; }

 private:
  // Appends `row` to point `id`'s stress.csv (header and kept rows first, see .cpp).
  void append_stress_row(const std::filesystem::path& file, std::uint64_t id, double time, const std::string& row);
  RvePointSelection selection_;
  std::vector<std::uint64_t> ids_;
  std::vector<std::uint64_t> csv_started_;  // points whose stress.csv this rank has opened (sorted)
};

}  // namespace talus::app
