// RVE state in HDF5: everything an Rve needs to continue bitwise identically
// (Rve::State + RveParams). No HDF5 header here: a group is passed as its
// hid_t held in an int64_t, so the coupling can write thousands of RVEs into
// sub-groups of one checkpoint file per rank.
//
// Layout of one RVE group (row-major matrices, lab = RVE-frame components); the
// state's datasets are those of the field table dem/rve_state_fields.hpp (its
// names, units, shapes and the version that added each):
//   attribute format = "talus.rve_state", attribute version = 5 (3 and 4 still read;
//     versions 1 and 2 are refused)
//   params/{normal, tangential, damping_reference} (strings)
//   params/{kn, kt, friction, normal_damping, tangential_damping, damping, skin} (scalars)
//   params/rolling (string), params/{rolling_friction, rolling_damping} (scalars),
//     params/{rotation, reynolds_stress} (uint64 0/1): the effects; absent (older files) = defaults
//   particles/{x, v, omega, force, torque} (N x 3), particles/{radius, mass, inertia} (N);
//     v the peculiar velocity c', omega the spin relative to the frame (Rve::State)
//   L, Q, L0, Q0, L_at_build (3 x 3), basis (3 x 3, int64), rebases (uint64), x_at_build (N x 3)
//   history/{i, j} (K, uint32), history/force (K x 3)
//   time (s), steps, neighbour_builds (uint64)
//   energy_{imposed_work, kinetic, stored, friction, dashpot, damping, kinetic0, stored0} (J, EnergyLedger)
//   frame_spin (3, rad/s), frame_spin_known (uint8) (version 4)
//   history/rolling (K x 3, N m; empty without rolling resistance), energy_rolling (J) (version 5)
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

#include "dem/rve.hpp"

namespace talus::dem::io {

// A bad, corrupt or incomplete state file; what() names the file and the dataset.
class RveStateError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RveSnapshot {
  RveParams params;
  Rve::State state;
};

// Writes into the open HDF5 group `group` (a hid_t); creates the datasets above.
// `where` names the group in error messages (e.g. "ckpt.h5:/rve/17").
void write_rve_state(std::int64_t group, const RveParams& params, const Rve::State& state,
                     const std::string& where);
// Reads a group written by write_rve_state. Throws RveStateError naming `where`
// and the missing or malformed dataset.
RveSnapshot read_rve_state(std::int64_t group, const std::string& where);

// One RVE per file, at the root group. Overwrites `path` atomically (written to
// path + ".tmp" then renamed) so a crash never leaves a half-written checkpoint.
void write_rve_file(const std::string& path, const RveParams& params, const Rve::State& state);
RveSnapshot read_rve_file(const std::string& path);

// What `talus rve` needs beyond the RVE to continue a run: group run/ of its
// checkpoint file (run/scene string, run/outputs uint64, run/schedule_step
// uint64, run/schedule_time, run/scheduled_time, run/last_row_time double). Output k of the
// run ends at DEM step schedule_step + round(k every / dt), aimed at time
// schedule_time + k every: (0, 0) for a run from the start, moved to the
// restart point when a restart changes dt.
struct RveRunRecord {
  std::string scene_toml;           // the full scene as run (defaults included)
  std::uint64_t outputs = 0;        // stress.csv rows written up to this state
  std::uint64_t schedule_step = 0;  // origin of the output schedule, DEM steps
  double schedule_time = 0.0;       // and s
  double scheduled_time = 0.0;      // the time the schedule aimed at for the last output, s
  double last_row_time = -1.0;      // time of the last stress.csv row, s (< 0: none yet)
};

struct RveCheckpoint {
  RveSnapshot rve;
  RveRunRecord run;
};

// One RVE at the root group plus the run record, written atomically like
// write_rve_file (read_rve_file reads such a file too, ignoring run/).
void write_rve_checkpoint(const std::string& path, const RveParams& params, const Rve::State& state,
                          const RveRunRecord& run);
// Throws RveStateError naming `path` (missing, corrupt, no run/ group...).
RveCheckpoint read_rve_checkpoint(const std::string& path);

// Convenience on a live Rve.
inline void save_rve(const std::string& path, const Rve& rve) {
  write_rve_file(path, rve.params(), rve.state());
}
inline Rve load_rve(const std::string& path) {
  RveSnapshot s = read_rve_file(path);
  return Rve::restore(std::move(s.params), s.state);
}

}  // namespace talus::dem::io
