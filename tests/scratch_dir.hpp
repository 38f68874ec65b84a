// The folder a test writes its files in: under the system's temp directory, one per
// test executable (keyed by its path), so that two checkouts' ctest runs on one machine
// never share, clean or edit each other's files.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <system_error>

namespace talus::test {

inline std::filesystem::path scratch_dir(const std::string& name) {
  static const std::string key = [] {
    std::error_code ec;  // (no /proc: one folder per name, as before)
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    return std::to_string(std::hash<std::string>{}(exe.string()));
  }();
  return std::filesystem::temp_directory_path() / (name + "_" + key);
}

// `scratch_dir(name) / sub` emptied: removed with what it held, its parent made, itself
// absent (a command's --out: a refused run must not create it).
inline std::filesystem::path fresh_out(const std::string& name, const std::string& sub) {
  const std::filesystem::path dir = scratch_dir(name) / sub;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir.parent_path());
  return dir;
}

// The same folder, emptied and made.
inline std::filesystem::path fresh_dir(const std::string& name, const std::string& sub) {
  const std::filesystem::path dir = fresh_out(name, sub);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace talus::test
