// Scene keys of the MPI distribution (`parallel.*`), declared beside the code that
// reads them; app/run_command.cpp adds them to the MPM schema.
#pragma once

#include "scene/schema.hpp"

namespace talus::mpm::parallel {

void add_parallel_keys(scene::Schema& schema);

}  // namespace talus::mpm::parallel
