// ParaView output of an MPM scene: material points as a parallel .pvtu (one
// piece per rank), the background grid as a .vtr, and .pvd time series that
// tie the outputs together. VTK headers stay in vtk_output.cpp (slow to compile).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <mpi.h>

namespace talus::mpm::io {

// A named point (or node) field: `components` doubles per entry, entry-major
// (entry i occupies values[i*components .. i*components+components)). Nine
// components are a 3x3 tensor, row-major: written with the VTK component names
// xx, xy, xz, yx, yy, yz, zx, zy, zz.
struct Field {
  std::string name;
  int components = 1;
  std::span<const double> values;
};

// A named integer field with one value per entry (e.g. the owning rank).
struct IntField {
  std::string name;
  std::span<const std::int32_t> values;
};

// Makes a vtkMPIController on MPI_COMM_WORLD the global VTK controller for its
// lifetime. VTK's parallel XML writer lists every rank's piece in the .pvtu only
// when such a controller is global (design.md), so hold one between MPI_Init and
// MPI_Finalize whenever write_points_pvtu runs on more than one rank.
class VtkMpiSession {
 public:
  VtkMpiSession();
  ~VtkMpiSession();
  VtkMpiSession(const VtkMpiSession&) = delete;
  VtkMpiSession& operator=(const VtkMpiSession&) = delete;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Writes this rank's material points as piece `rank` of `pvtu` (collective on
// MPI_COMM_WORLD). Pieces go to <pvtu without extension>/<stem>_<rank>.vtu and
// rank 0 writes the .pvtu naming every rank's piece. positions: n*3 (m; 2D
// scenes pass z = 0). Every point is one VTK_VERTEX cell, which the parallel
// writer needs to count a piece as non-empty. Every rank must hold >= 1 point
// (VTK drops empty pieces from the .pvtu; the partitioner guarantees this).
void write_points_pvtu(const std::filesystem::path& pvtu, std::span<const double> positions,
                       const std::vector<Field>& fields, const std::vector<IntField>& int_fields);

// Writes a structured grid with `nodes[d]` nodes along axis d (1 along z for 2D)
// at origin + i*spacing (m) as a .vtr, with node fields. Serial: call from one rank.
void write_grid_vtr(const std::filesystem::path& vtr, std::array<double, 3> origin,
                    std::array<double, 3> spacing, std::array<int, 3> nodes,
                    const std::vector<Field>& node_fields);

// A ParaView collection (.pvd): one dataset per output time. Rewritten whole
// (write-then-rename) after every add, so the file on disk is always complete.
class PvdSeries {
 public:
  explicit PvdSeries(std::filesystem::path pvd);
  // Re-reads the entries of an existing file (a restarted run) and keeps those
  // with time <= `up_to` (s); a missing file gives an empty series.
  void load_existing(double up_to);
  // Adds `file` (relative to the .pvd's directory) at `time` (s), in place of an entry
  // naming the same file, and rewrites: each file is listed once.
  void add(double time, const std::string& file);
  std::size_t size() const { return entries_.size(); }

 private:
  void write() const;
  std::filesystem::path pvd_;
  std::vector<std::pair<double, std::string>> entries_;
};

}  // namespace talus::mpm::io
