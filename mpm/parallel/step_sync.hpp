// Agreement across ranks inside a time step, so that one rank's failure (a point
// leaving the grid, a NaN stress) stops every rank instead of leaving the others
// blocked in the next MPI_Allreduce.
//
// Protocol: every collective point of a step (each Solver hook call and one call
// after step() returns) starts with the same small MPI_Allreduce carrying a
// trouble flag. A rank that caught an error calls report_trouble() exactly once;
// that call matches the other ranks' next collective point, where they see the
// flag and throw RemoteTrouble. All ranks then leave the step together.
// On one rank there is nobody to tell: no collective is made (on a loaded machine each
// one can cost a time slice, as Open MPI yields the CPU while it waits).
#pragma once

#include <stdexcept>

#include <mpi.h>

namespace talus::mpm::parallel {

// Thrown on a healthy rank when another rank reported trouble.
class RemoteTrouble : public std::runtime_error {
 public:
  RemoteTrouble() : std::runtime_error("another MPI rank stopped with an error") {}
};

class StepSync {
 public:
  explicit StepSync(MPI_Comm comm) : comm_(comm) { MPI_Comm_size(comm_, &size_); }
  // Collective point: minimum of `value` over ranks; throws RemoteTrouble when a rank reported trouble.
  double min(double value);
  // Collective point without a value (hooks, end of step); throws RemoteTrouble likewise.
  void check() { (void)min(0.0); }
  // Called once by a rank that caught an error (not a RemoteTrouble): matches the
  // other ranks' next collective point.
  void report_trouble();

 private:
  MPI_Comm comm_;
  int size_ = 1;
};

}  // namespace talus::mpm::parallel
