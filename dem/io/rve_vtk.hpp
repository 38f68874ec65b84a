// ParaView output of one RVE: per output a .vtu of the particles (one VTK_VERTEX
// cell per particle; point data speed (active scalar), radius, diameter, velocity,
// angular_velocity, id) and a .vtu of two hexahedra, the adaptive box and the
// periodic cell (cell data periodic_cell = 0 / 1), listed by time in rve.pvd and
// box.pvd. Coordinates are the RVE frame (the box is the cuboid centred on 0).
// VTK headers stay in rve_vtk.cpp.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "dem/rve.hpp"

namespace talus::dem::io {

class RveVtkWriter {
 public:
  // `dir` must exist. Files: DIR/rve_NNNNNN.vtu, DIR/box_NNNNNN.vtu, DIR/rve.pvd, DIR/box.pvd.
  explicit RveVtkWriter(std::string dir);

  // One output at simulated time `time` (s); `L` is the lattice (m), `cell` the
  // periodic cell drawn (m, columns = its edge vectors, centred on 0). Rewrites
  // both .pvd files, so an interrupted run still opens in ParaView.
  void write(double time, const Particles& particles, const Mat3& L, const Mat3& cell);
  // The cell of an Rve is its starting cell deformed, F L0, in the RVE frame
  // (Qᵀ F L0 = L B⁻¹): it shows the whole shear although L is re-based, and
  // overlays the particles (also in the RVE frame).
  void write(const Rve& rve) {
    write(rve.time(), rve.particles(), rve.lattice(),
          rve.rotation().transpose() * rve.deformation_gradient() * rve.reference_lattice());
  }

  // The (time, file) entries of a collection written by write() (DIR/rve.pvd or
  // DIR/box.pvd). Throws std::runtime_error naming the file if it cannot be read
  // or is not such a collection.
  using Entries = std::vector<std::pair<double, std::string>>;
  static Entries read_collection(const std::string& pvd_path);

  // Continues a series (a restart): the collections start from these entries
  // and the next write() gets index particle_files.size(). Files are untouched
  // until that write().
  void resume(Entries particle_files, Entries box_files);

  // File names (relative to dir) written so far, in order.
  const std::vector<std::pair<double, std::string>>& particle_files() const { return particle_files_; }
  int outputs() const { return static_cast<int>(particle_files_.size()); }

 private:
  std::string dir_;
  std::vector<std::pair<double, std::string>> particle_files_, box_files_;
};

}  // namespace talus::dem::io
