// Reading a fixed-length string (dataset or attribute), the form every talus file
// writes its text in: one reader for the I/O libraries, each of which words its
// own error around the status.
#pragma once

#include <string>

#include <hdf5.h>

#include "hdf5/handle.hpp"

namespace talus::hdf5 {

struct FixedString {
  enum class Status { ok, not_fixed_string, unreadable };
  Status status = Status::unreadable;
  std::string text;  // up to the first NUL (the padding); "" unless ok
};

// `object` an open dataset (attribute = false) or attribute (attribute = true).
inline FixedString read_fixed_string(hid_t object, bool attribute) {
  FixedString out;
  Handle type(attribute ? H5Aget_type(object) : H5Dget_type(object), H5Tclose);
  if (!type.ok() || H5Tget_class(type) != H5T_STRING || H5Tis_variable_str(type) > 0) {
    out.status = FixedString::Status::not_fixed_string;
    return out;
  }
  std::string s(H5Tget_size(type), '\0');
  const herr_t rc =
      attribute ? H5Aread(object, type, s.data()) : H5Dread(object, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, s.data());
  if (rc < 0) return out;  // unreadable
  s.resize(s.find('\0') == std::string::npos ? s.size() : s.find('\0'));
  out.status = FixedString::Status::ok;
  out.text = std::move(s);
  return out;
}

}  // namespace talus::hdf5
