// Wall-clock durations for progress lines and projections (the one ETA formatter).
#pragma once

#include <string>

namespace talus::app {

// "42s", "3m07s", "2h05m", "41d03h", "3.2e+05 years"; "?" for a negative or non-finite value.
std::string duration_text(double seconds);

}  // namespace talus::app
