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
std::string prepared_packing_disagreement(const PreparedPacking& packing);

}  // namespace talus::coupling
