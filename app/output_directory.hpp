// The output directory of a run. A fresh run refuses a directory holding files of an
// earlier run (old .vtu files beside new ones, stale checkpoints that would restart
// without complaint) unless --overwrite. What talus writes there it lists in the
// directory's manifest (talus_manifest.txt); --overwrite removes exactly what the
// manifest lists, and refuses, naming them, entries that look like talus output but
// that no talus run wrote (a user's points_of_interest/, rve_point_mine/).
#pragma once

#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace talus::app {

// The manifest: one entry name a line (top-level files and folders), '#' comments.
inline constexpr const char* kManifestName = "talus_manifest.txt";

// The names a command writes: exact names ("summary.json") and prefix*suffix
// patterns ("rve_" ... ".vtu"); a directory matching a pattern belongs too
// (the per-output piece folders of talus run). The manifest is always one.
struct OutputFiles {
  std::vector<std::string> names;
  std::vector<std::pair<std::string, std::string>> patterns;
  bool owns(const std::string& name) const;
};

// Entries of `dir` that `files` owns, sorted (none when `dir` does not exist).
std::vector<std::filesystem::path> owned_entries(const std::filesystem::path& dir, const OutputFiles& files);

// The entries the manifest of `dir` lists (empty without one).
std::set<std::string> manifest_entries(const std::filesystem::path& dir);

// Validation of a fresh run into `dir`: throws InputError naming the directory and
// an earlier file when `dir` holds any and `overwrite` is false; with `overwrite`,
// naming every entry `files` owns that the manifest does not list.
void check_fresh_output(const std::filesystem::path& dir, const OutputFiles& files, bool overwrite);

// Removes what the manifest of `dir` lists, the half-written files of `files` a killed
// run left beside it, and the manifest (the --overwrite of a fresh run, after check_fresh_output).
void remove_owned(const std::filesystem::path& dir, const OutputFiles& files);

// Refuses (InputError naming `what` and the path) a file that could not be written
// there: the path is a directory, an ancestor is a file, or the nearest existing
// ancestor is not writable. Creates nothing: checked before long work, so a
// preparation does not end in an unwritable path.
void check_file_writable(const std::filesystem::path& file, const std::string& what);

// The manifest of one run: what the directory's manifest listed when the run began
// plus every entry `files` owns that appeared since (what this run wrote). record()
// rewrites it (atomically); call it after each output or checkpoint.
class OutputManifest {
 public:
  OutputManifest(std::filesystem::path dir, OutputFiles files);
  void record() const;

 private:
  std::filesystem::path dir_;
  OutputFiles files_;
  std::set<std::string> listed_;       // the manifest at the start
  std::set<std::string> there_before_;  // entries present at the start, listed or not
};

}  // namespace talus::app
