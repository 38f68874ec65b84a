// Continuing a `talus rve` run from its checkpoint (--restart): the checkpoint's RVE
// checked against the scene, the output schedule the run goes on with, and what is
// kept of the stress.csv rows and ParaView entries it wrote. Beside the command
// rather than in dem/io: the rules compare scenes (app's schema), parameters by
// their scene keys (coupling/) and the command's own files; dem/io holds the record
// itself (dem::io::RveRunRecord, stored in the checkpoint's run/ group).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "app/rve_scene.hpp"
#include "dem/io/rve_hdf5.hpp"
#include "dem/io/rve_vtk.hpp"
#include "dem/rve.hpp"

namespace talus::app {

// Output k (checkpoint k) ends at the DEM step nearest to k output.every
// (k output.checkpoint_every) after the schedule origin; the last output ends
// exactly at the duration.
struct Schedule {
  std::uint64_t step0 = 0;  // origin: 0 for a run from the start, the checkpoint for a restart that changes dt
  double time0 = 0.0;       // s
  double dt = 0.0;
  std::uint64_t total = 0;  // the last step (of the whole run, restarts included)

  std::uint64_t step_of(std::uint64_t k, double period) const {
    return step0 + static_cast<std::uint64_t>(std::llround(static_cast<double>(k) * period / dt));
  }
  // Smallest k >= 1 whose step lies past `step`.
  std::uint64_t first_after(double period, std::uint64_t step) const {
    const double since = static_cast<double>(step - step0) * dt;
    auto k = static_cast<std::uint64_t>(std::max(1.0, std::floor(since / period) - 1.0));
    while (step_of(k, period) <= step) ++k;
    return k;
  }
};

// What a restart found of the run it continues, read before anything is written.
struct Continuation {
  dem::io::RveRunRecord record;
  std::string csv_kept;  // header + rows with t <= checkpoint time ("" = no stress.csv yet)
  dem::io::RveVtkWriter::Entries particle_files, box_files;  // .pvd entries kept
  std::vector<std::filesystem::path> dropped_files;                        // .vtu files past the checkpoint
};

// The RVE of checkpoint `file`, checked against the scene: the stored scene must agree
// with it in every key but loading.* and output.*, and the stored parameters and
// particles must be what that scene makes. Fills cont.record.
dem::Rve restored_rve(const RveScene& rs, const std::string& file, Continuation& cont);

// The output schedule of the run (cont.record's origin), refusing one that overflows or
// cannot finish; `restart` is "" for a run from the start.
Schedule plan_schedule(const scene::Scene& scene, const dem::Rve& rve, const Continuation& cont,
                       const std::string& restart, double critical_dt);

// What a restart keeps of the directory it writes into: stress.csv rows and ParaView
// entries up to the checkpoint. In the checkpoint's own directory the rows the run
// wrote must still be there (a deleted or emptied stress.csv is refused).
// Fills cont.csv_kept and the kept and dropped ParaView entries.
void read_earlier_output(const std::filesystem::path& dir, const dem::Rve& rve, bool vtk, bool own_directory,
                         const std::string& restart, Continuation& cont);

}  // namespace talus::app
