// A scalar attribute of an HDF5 file's root (a checkpoint's time, dt, next_output, a
// state's format version), read or overwritten in place, for the tests that check
// what a file holds or what an edited one is refused for.
#pragma once

#include <hdf5.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <type_traits>

namespace talus::test {

// NaN when the file or the attribute cannot be read.
inline double hdf5_attribute(const std::filesystem::path& file, const char* name) {
  double value = NAN;
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return value;
  const hid_t a = H5Aopen(f, name, H5P_DEFAULT);
  if (a >= 0) H5Aread(a, H5T_NATIVE_DOUBLE, &value), H5Aclose(a);
  H5Fclose(f);
  return value;
}

// Overwrites the existing root attribute `name` with `value` (converted to the
// attribute's own type by HDF5); false when the file or the attribute is not there
// or the write fails.
template <class T>
bool set_hdf5_attribute(const std::filesystem::path& file, const char* name, T value) {
  static_assert(std::is_same_v<T, double> || std::is_same_v<T, int> || std::is_same_v<T, std::uint64_t>);
  const hid_t type = std::is_same_v<T, double> ? H5T_NATIVE_DOUBLE
                     : std::is_same_v<T, int>  ? H5T_NATIVE_INT
                                               : H5T_NATIVE_UINT64;
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (f < 0) return false;
  const hid_t a = H5Aopen(f, name, H5P_DEFAULT);
  const bool ok = a >= 0 && H5Awrite(a, type, &value) >= 0;
  if (a >= 0) H5Aclose(a);
  return H5Fclose(f) >= 0 && ok;
}

}  // namespace talus::test
