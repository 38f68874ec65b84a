#include "mpm/parallel/parallel_keys.hpp"

namespace talus::mpm::parallel {

void add_parallel_keys(scene::Schema& s) {
  using scene::Kind;
  s.add({.path = "parallel.rebalance_every", .kind = Kind::integer, .unit = "steps",
         .help = "Steps between cost-based re-partitions of the material points across MPI ranks "
                 "(space-filling-curve order, equal cost per rank); 0 = partition once at the start",
         .default_value = "100", .min = 0});
}

}  // namespace talus::mpm::parallel
