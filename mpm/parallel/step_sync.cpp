#include "mpm/parallel/step_sync.hpp"

#include <limits>

namespace talus::mpm::parallel {

namespace {
// {-flag, value} reduced with MPI_MIN: the minimum of -flag is -1 when any rank is in trouble.
double sync(MPI_Comm comm, bool trouble, double value, bool& any_trouble) {
  double local[2] = {trouble ? -1.0 : 0.0, value}, global[2] = {0, 0};
  MPI_Allreduce(local, global, 2, MPI_DOUBLE, MPI_MIN, comm);
  any_trouble = global[0] < 0;
  return global[1];
}
}  // namespace

double StepSync::min(double value) {
  if (size_ == 1) return value;
  bool trouble = false;
  const double m = sync(comm_, false, value, trouble);
  if (trouble) throw RemoteTrouble();
  return m;
}

void StepSync::report_trouble() {
  if (size_ == 1) return;
  bool trouble = false;
  (void)sync(comm_, true, std::numeric_limits<double>::infinity(), trouble);
}

}  // namespace talus::mpm::parallel
