// Runs a program as a child process with a time limit, for the fuzz tests: how it
// ended (exit code, signal, or killed at the limit) and what it wrote to stderr.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace talus::fuzz {

struct Outcome {
  bool timed_out = false;  // still running at the limit: killed with its process group
  int signal = 0;          // the signal that ended it (0: it exited)
  int exit_code = -1;      // when it exited
  std::string stderr_text;
  std::string describe() const;  // "exit 2", "signal 11 (Segmentation fault)", "hang (killed after 20 s)"
};

// argv[0] is the program's path. stdin and stdout are /dev/null; stderr goes to
// `stderr_file` (kept beside the input, for reproducing a finding).
Outcome run_with_limit(const std::vector<std::string>& argv, const std::filesystem::path& stderr_file,
                       double limit_seconds);

}  // namespace talus::fuzz
