// The benchmark programs' one command-line helper (bench_rve, bench_point_rve).
#pragma once

#include <cstdlib>
#include <iostream>

namespace talus::bench {

// The value of option argv[a], advancing `a` past it; without one, names `program` and the
// option and exits 2 (bad input).
inline const char* option_value(int argc, char** argv, int& a, const char* program) {
  if (a + 1 >= argc) {
    std::cerr << program << ": " << argv[a] << " needs a value\n";
    std::exit(2);
  }
  return argv[++a];
}

}  // namespace talus::bench
