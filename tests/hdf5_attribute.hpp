// A scalar double attribute of an HDF5 file's root (a checkpoint's time, dt...), for the
// command tests; NaN when the file or the attribute cannot be read.
#pragma once

#include <hdf5.h>

#include <cmath>
#include <filesystem>

namespace talus::test {

inline double hdf5_attribute(const std::filesystem::path& file, const char* name) {
  double value = NAN;
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return value;
  const hid_t a = H5Aopen(f, name, H5P_DEFAULT);
  if (a >= 0) H5Aread(a, H5T_NATIVE_DOUBLE, &value), H5Aclose(a);
  H5Fclose(f);
  return value;
}

}  // namespace talus::test
