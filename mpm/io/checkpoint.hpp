// HDF5 checkpoints of a distributed MPM run: one file, written collectively by all
// ranks (parallel HDF5, MPI-IO). It holds each rank's packed points (every field
// and the material state, the exact bytes MaterialPoints::pack writes) so that a
// restart continues bit for bit, plus readable per-point datasets for users and
// for comparing runs (h5py: f["points/position"]). HDF5 headers stay in checkpoint.cpp.
//
// Layout: root attributes (format, version, dimension, time, steps, dt, counters,
// ranks, points, reason, scene), /packed/bytes (uint8), /packed/offsets (ranks+1),
// /packed/counts (points per rank), /points/{id,rank,mass,volume,position,velocity,stress}.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include <mpi.h>

namespace talus::mpm::io {

// A checkpoint that cannot be read; what() names the file and what is wrong.
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CheckpointHeader {
  int dimension = 0;
  double time = 0;               // s
  std::uint64_t steps = 0;
  double dt = 0;                 // s, last step
  std::uint64_t next_output = 0;      // number of the next ParaView output (points_NNNNN)
  std::uint64_t next_checkpoint = 0;  // number of the next interval checkpoint (checkpoint_NNNNN.h5)
  int ranks = 0;                 // ranks that wrote the file
  std::uint64_t points = 0;      // all ranks
  std::string reason;            // "interval", "final", "trouble: ..."
  std::string scene;             // the full scene (Scene::to_toml) of the run
};

// This rank's points in readable form (slot order); D = dimension.
struct CheckpointView {
  std::span<const std::uint64_t> id;
  std::span<const double> mass, volume;  // kg, m^3 (2D: per metre)
  std::span<const double> position;      // D per point, m
  std::span<const double> velocity;      // D per point, m/s
  std::span<const double> stress;        // 9 per point, Pa, column-major 3x3
};

// Collective on `comm`: writes `file` via `file`.tmp and a rename, so a crash never
// leaves a half-written checkpoint under the real name. `packed` is this rank's
// MaterialPoints::pack image of all its points (`local_points` of them).
void write_checkpoint(MPI_Comm comm, const std::filesystem::path& file, CheckpointHeader header,
                      std::span<const std::byte> packed, std::uint64_t local_points, const CheckpointView& view);

// The readable per-point datasets, in file order (rank slabs one after the other).
struct CheckpointPoints {
  CheckpointHeader header;
  std::vector<std::uint64_t> id;
  std::vector<std::int32_t> rank;
  std::vector<double> mass, volume, position, velocity, stress;
};

struct RestartImages {
  CheckpointHeader header;
  // /points/*, every row checked like scene input (finite; mass, volume > 0; ids
  // unique; rank < ranks). The packed points of images[k] must equal rows
  // first_row[k], first_row[k] + 1, ... (both are written in slot order).
  CheckpointPoints table;
  std::vector<std::uint64_t> first_row;
  // pack() images this rank should unpack: its own slab when the rank count is the
  // same as the writer's (bitwise continuation), else writer slabs j with
  // j % ranks == rank (then re-balance).
  std::vector<std::vector<std::byte>> images;
  bool same_ranks = false;
};

// The file numbers of `header` against its clock: next_output >= 1 (output 0 is the start),
// next_checkpoint >= 1, neither past steps + 1 (at most one a step). Empty when they fit, else
// what does not (naming the attribute).
std::string numbering_disagreement(const CheckpointHeader& header);

// Collective on `comm`. Throws CheckpointError naming the file and the problem
// (missing, not HDF5, not a talus checkpoint, wrong version, inconsistent sizes).
RestartImages read_checkpoint(MPI_Comm comm, const std::filesystem::path& file);

// Serial: the readable per-point datasets (checked as above), sorted by id (tests and tools).
CheckpointPoints read_checkpoint_points(const std::filesystem::path& file);

}  // namespace talus::mpm::io
