#include "mpm/parallel/parallel_keys.hpp"

namespace talus::mpm::parallel {

void add_parallel_keys(scene::Schema& s) {
  using scene::Kind;
  s.add({.path = "parallel.rebalance_every", .kind = Kind::integer, .unit = "steps",
         .help = "Steps between cost-based re-partitions of the material points across MPI ranks "
                 "(space-filling-curve order, equal cost per rank); 0 = partition once at the start",
         .default_value = "100", .min = 0});
  s.add({.path = "parallel.rank_cpu", .kind = Kind::boolean,
         .help = "Measure each rank's CPU seconds in its MPM steps outside the collective points (summary.json "
                 "rank_compute_cpu_seconds, compute_imbalance: the load balance, which a loaded machine's wall times "
                 "hide); a diagnostic, off by default: its clock reads are system calls where a loaded machine "
                 "preempts the run, so the wall seconds per phase then book part of the RVE time as communication",
         .default_value = "false"});
}

}  // namespace talus::mpm::parallel
