#include "app/output_directory.hpp"

#include <algorithm>

#include "app/commands.hpp"

namespace talus::app {

namespace fs = std::filesystem;

bool OutputFiles::owns(const std::string& name) const {
  if (std::find(names.begin(), names.end(), name) != names.end()) return true;
  for (const auto& [prefix, suffix] : patterns)
    if (name.size() >= prefix.size() + suffix.size() && name.compare(0, prefix.size(), prefix) == 0 &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
      return true;
  return false;
}

std::vector<fs::path> owned_entries(const fs::path& dir, const OutputFiles& files) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (files.owns(entry.path().filename().string())) out.push_back(entry.path());
  std::sort(out.begin(), out.end());
  return out;
}

void check_fresh_output(const fs::path& dir, const OutputFiles& files, bool overwrite) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw InputError("output directory " + dir.string() + " is a file, not a directory");
  if (overwrite) return;
  const auto earlier = owned_entries(dir, files);
  if (earlier.empty()) return;
  throw InputError("output directory " + dir.string() + " holds an earlier run (" + earlier.front().filename().string() +
                   (earlier.size() > 1 ? " and " + std::to_string(earlier.size() - 1) + " more" : std::string()) +
                   "): choose another --out, continue it with --restart, or start afresh with --overwrite "
                   "(removes the files talus writes there)");
}

void remove_owned(const fs::path& dir, const OutputFiles& files) {
  for (const fs::path& p : owned_entries(dir, files)) fs::remove_all(p);
}

}  // namespace talus::app
