#include "app/output_directory.hpp"

#include <unistd.h>

#include <algorithm>
#include <fstream>

#include "app/commands.hpp"

namespace talus::app {

namespace fs = std::filesystem;

bool OutputFiles::owns(const std::string& name) const {
  if (name == kManifestName || name == std::string(kManifestName) + ".tmp") return true;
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

namespace {

// NAME.tmp of an owned NAME beside a manifest: a file talus was writing (it writes NAME.tmp,
// then renames it) when the run was killed (e.g. mpirun's SIGKILL 1 s after its SIGTERM),
// so no manifest could list it yet.
bool half_written(const fs::path& dir, const std::string& name, const OutputFiles& files) {
  const std::string suffix = ".tmp";
  std::error_code ec;
  return name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0 &&
         files.owns(name.substr(0, name.size() - suffix.size())) && fs::is_regular_file(dir / name, ec) &&
         fs::exists(dir / kManifestName, ec);
}

}  // namespace

std::set<std::string> manifest_entries(const fs::path& dir) {
  std::set<std::string> out;
  std::ifstream in(dir / kManifestName);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#' && line.find('/') == std::string::npos && line != "." && line != "..")
      out.insert(line);  // a name only: a manifest never points outside its folder
  return out;
}

void check_fresh_output(const fs::path& dir, const OutputFiles& files, bool overwrite) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw InputError("output directory " + dir.string() + " is a file, not a directory");
  const auto earlier = owned_entries(dir, files);
  if (earlier.empty()) return;
  if (!overwrite)
    throw InputError("output directory " + dir.string() + " holds an earlier run (" + earlier.front().filename().string() +
                     (earlier.size() > 1 ? " and " + std::to_string(earlier.size() - 1) + " more" : std::string()) +
                     "): choose another --out, continue it with --restart, or start afresh with --overwrite "
                     "(removes the files talus wrote there)");
  const std::set<std::string> listed = manifest_entries(dir);
  std::string foreign;
  int count = 0;
  for (const fs::path& p : earlier) {
    const std::string name = p.filename().string();
    if (name == kManifestName || listed.count(name) || half_written(dir, name, files)) continue;
    if (++count <= 5) foreign += (foreign.empty() ? "" : ", ") + name + (fs::is_directory(p, ec) ? "/" : "");
  }
  if (count > 0)
    throw InputError("output directory " + dir.string() + ": --overwrite removes only what talus wrote there (listed in " +
                     kManifestName + "), but " + foreign + (count > 5 ? " and " + std::to_string(count - 5) + " more" : "") +
                     (count == 1 ? " has" : " have") +
                     " a name talus writes and no talus run wrote " + (count == 1 ? "it" : "them") +
                     ": move or remove " + (count == 1 ? "it" : "them") + " yourself, or choose another --out");
}

void remove_owned(const fs::path& dir, const OutputFiles& files) {
  std::error_code ec;
  for (const fs::path& p : owned_entries(dir, files))
    if (half_written(dir, p.filename().string(), files)) fs::remove(p, ec);
  for (const std::string& name : manifest_entries(dir)) fs::remove_all(dir / name, ec);
  fs::remove(dir / kManifestName, ec);
}

void check_file_writable(const fs::path& file, const std::string& what) {
  std::error_code ec;
  auto refuse = [&](const std::string& why) { throw InputError(what + " '" + file.string() + "' " + why); };
  if (fs::is_directory(file, ec)) refuse("is a directory");
  if (file.filename().empty()) refuse("names no file");
  fs::path dir = fs::absolute(file, ec).parent_path();
  while (!fs::exists(dir, ec) && dir.has_relative_path()) dir = dir.parent_path();
  if (!fs::is_directory(dir, ec)) refuse("cannot be created: '" + dir.string() + "' is a file, not a directory");
  if (::access(dir.c_str(), W_OK) != 0) refuse("cannot be written: '" + dir.string() + "' is not writable");
}

OutputManifest::OutputManifest(fs::path dir, OutputFiles files)
    : dir_(std::move(dir)), files_(std::move(files)), listed_(manifest_entries(dir_)) {
  for (const fs::path& p : owned_entries(dir_, files_)) there_before_.insert(p.filename().string());
}

void OutputManifest::record() const {
  std::set<std::string> now = listed_;
  for (const fs::path& p : owned_entries(dir_, files_)) {
    const std::string name = p.filename().string();
    if (!there_before_.count(name)) now.insert(name);
  }
  now.erase(kManifestName);
  now.erase(std::string(kManifestName) + ".tmp");
  std::error_code ec;
  const fs::path tmp = dir_ / (std::string(kManifestName) + ".tmp");
  {
    std::ofstream out(tmp);
    out << "# What talus wrote in this folder, one name a line: talus --overwrite removes exactly these.\n";
    for (const std::string& name : now)
      if (fs::exists(dir_ / name, ec)) out << name << "\n";
  }
  fs::rename(tmp, dir_ / kManifestName, ec);
}

}  // namespace talus::app
