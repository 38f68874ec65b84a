// A prepared packing read back (the cache `talus run` and `talus prepare` share)
// is checked against what it can be checked against: its measured values are
// recomputed from its stored particles and lattice, and its particles against
// the keys it records (count, diameter range, density). A file that disagrees
// was edited or is corrupt; a run from it would carry wrong physics silently.
#pragma once

#include <string>

#include "coupling/prepared_packing.hpp"

namespace talus::coupling {

// Empty when the packing agrees with itself, else what disagrees (naming the
// measured/ dataset or the recorded key, the stored and the recomputed value).
// `rerun_probe` = false leaves out the modulus probe, the one costly check (~10^3
// RVE steps: 0.1 s of 100 spheres), for readers of which one runs it for all.
std::string prepared_packing_disagreement(const PreparedPacking& packing, bool rerun_probe = true);
// The modulus probe alone, on the stored state as the full check runs it.
std::string modulus_probe_disagreement(const PreparedPacking& packing);

}  // namespace talus::coupling
