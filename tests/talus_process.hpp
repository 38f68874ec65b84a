// Runs the talus executable from a test through the shell and captures how it
// ended and what it printed: the one helper of the end-to-end tests (the fuzz
// tests use tests/fuzz/subprocess.hpp instead: argv without a shell, a time
// limit and a process-group kill for hangs).
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace talus::test {

struct TalusResult {
  int exit_code = -1;  // -1: ended by a signal
  std::string output;  // stdout and stderr together
};

inline std::string text_of(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs `'exe' args` (args as shell words, quoted by the caller) in `cwd` (the
// current directory when empty), stdout and stderr into `log`, which it returns.
inline TalusResult run_talus(const std::string& exe, const std::string& args, const std::filesystem::path& log,
                             const std::filesystem::path& cwd = {}) {
  std::filesystem::create_directories(log.parent_path());
  const std::string cd = cwd.empty() ? "" : "cd '" + cwd.string() + "' && ";
  const std::string cmd = cd + "'" + exe + "' " + args + " > '" + log.string() + "' 2>&1";
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, text_of(log)};
}

// The shell words that start `exe` on `ranks` MPI ranks through `mpiexec` (the launcher
// line, e.g. TALUS_MPIEXEC), or `exe` alone for ranks = 0.
inline std::string launch_words(const std::string& mpiexec, int ranks, const std::string& exe) {
  return (ranks > 0 ? mpiexec + " -n " + std::to_string(ranks) + " " : std::string()) + "'" + exe + "'";
}

}  // namespace talus::test
