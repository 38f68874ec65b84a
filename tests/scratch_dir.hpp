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

}  // namespace talus::test
