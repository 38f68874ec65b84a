// Agreement on an error outside the time step (validation, start-up): every rank
// passes its own error or "", all get the same answer and can stop together.
#pragma once

#include <string>

#include <mpi.h>

namespace talus::mpm::parallel {

// Collective: the first non-empty `local_error` over ranks (lowest rank wins, prefixed
// "(rank N) " when N > 0), or "" when every rank passed "".
std::string first_error(MPI_Comm comm, const std::string& local_error);

}  // namespace talus::mpm::parallel
