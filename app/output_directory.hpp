// The output directory of a run. A fresh run refuses a directory holding files of an
// earlier run (old .vtu files beside new ones, stale checkpoints that would restart
// without complaint) unless --overwrite, which removes exactly the files talus
// writes there and nothing else.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace talus::app {

// The names a command writes: exact names ("summary.json") and prefix*suffix
// patterns ("rve_" ... ".vtu"); a directory matching a pattern belongs too
// (the per-output piece folders of talus run).
struct OutputFiles {
  std::vector<std::string> names;
  std::vector<std::pair<std::string, std::string>> patterns;
  bool owns(const std::string& name) const;
};

// Entries of `dir` that `files` owns, sorted (none when `dir` does not exist).
std::vector<std::filesystem::path> owned_entries(const std::filesystem::path& dir, const OutputFiles& files);

// Validation of a fresh run into `dir`: throws InputError naming the directory and
// an earlier file when `dir` holds any and `overwrite` is false.
void check_fresh_output(const std::filesystem::path& dir, const OutputFiles& files, bool overwrite);

// Removes every entry of `dir` that `files` owns (the --overwrite of a fresh run).
void remove_owned(const std::filesystem::path& dir, const OutputFiles& files);

}  // namespace talus::app
