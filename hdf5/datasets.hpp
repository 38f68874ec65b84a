// Reading and writing the datasets and attributes of talus's HDF5 files: the one
// helper set of the I/O libraries (dem/io, coupling/io, mpm/io), which alone include
// it (it includes hdf5.h; keep it out of other translation units: compile time).
// A failure throws hdf5::Error naming the dataset or attribute; each file format
// catches it at its entry points and names its file (and group) in front.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <hdf5.h>

#include "hdf5/fixed_string.hpp"
#include "hdf5/handle.hpp"

namespace talus::hdf5 {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Runs `f`; an Error it throws goes to `fail`, which throws the format's own error
// naming its file in front (should `fail` return, the Error goes on).
template <class F, class Fail>
auto naming_errors(const F& f, const Fail& fail) {
  try {
    return f();
  } catch (const Error& e) {
    fail(e.what());
    throw;
  }
}

using Dims = std::vector<hsize_t>;  // empty: a scalar

// ---- writing (datasets are created, never overwritten: an existing name is an error) ----

// A dataset of `dims` from `data` (mem_type in memory, file_type on disk); a name with
// slashes creates the groups it passes through.
void write_array(hid_t loc, const std::string& name, hid_t mem_type, hid_t file_type, const void* data,
                 const Dims& dims);
void write_double(hid_t loc, const std::string& name, double v);
void write_u64(hid_t loc, const std::string& name, std::uint64_t v);
void write_doubles(hid_t loc, const std::string& name, const std::vector<double>& v);
// An N x 3 dataset of doubles from `rows` packed triples.
void write_rows3(hid_t loc, const std::string& name, const double* data, std::size_t rows);
// A fixed-length, null-padded string (no HDF5 heap); "" is stored as one NUL.
void write_string(hid_t loc, const std::string& name, const std::string& text);

// Scalar attributes. The RVE state's format attribute has been null-terminated (its size
// the text's length) since version 1: `null_terminated` keeps its files as they were.
void write_attribute(hid_t loc, const char* name, hid_t mem_type, hid_t file_type, const void* value);
void write_attribute_int(hid_t loc, const char* name, int v);
void write_attribute_string(hid_t loc, const char* name, const std::string& text, bool null_terminated = false);

// A new group (an existing name is an error); the caller closes it (Handle with H5Gclose).
hid_t create_group(hid_t loc, const char* name);

// ---- reading ----

bool has_link(hid_t loc, const std::string& path);
bool has_attribute(hid_t loc, const char* name);
// Opens `path` ("a/b") below `loc`, checking every link so the message names what is missing.
hid_t open_dataset(hid_t loc, const std::string& path);
// The shape of an open dataset, and as text ("scalar", "7 x 3").
Dims dims_of(hid_t set);
std::string dims_text(const Dims& dims);
// Reads a dataset of shape `expected` and type class `cls` into `out` (product of dims values).
void read_array(hid_t loc, const std::string& path, H5T_class_t cls, hid_t mem_type, void* out, const Dims& expected);
// Length of the first dimension (to size the other datasets against it).
hsize_t leading_length(hid_t loc, const std::string& path);
double read_double(hid_t loc, const std::string& path);
std::uint64_t read_u64(hid_t loc, const std::string& path);
std::vector<double> read_doubles(hid_t loc, const std::string& path, hsize_t n);
void read_rows3(hid_t loc, const std::string& path, double* out, hsize_t rows);
std::string read_string(hid_t loc, const std::string& path);

// Scalar attributes; a missing one is an Error "missing attribute 'name'".
void read_attribute(hid_t loc, const char* name, hid_t mem_type, void* value);
int read_attribute_int(hid_t loc, const char* name);
// FixedString::Status says whether it is a fixed-length string at all.
FixedString read_attribute_string(hid_t loc, const char* name);

}  // namespace talus::hdf5
