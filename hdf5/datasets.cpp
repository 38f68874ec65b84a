#include "hdf5/datasets.hpp"

#include <algorithm>

namespace talus::hdf5 {

namespace {

[[noreturn]] void fail(const std::string& what) { throw Error(what); }

hsize_t count_of(const Dims& dims) {
  hsize_t n = 1;
  for (hsize_t d : dims) n *= d;
  return n;
}

// A string type of `size` bytes (at least one), null padded or null terminated.
hid_t string_type(std::size_t size, bool null_terminated) {
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, std::max<std::size_t>(size, 1));
  H5Tset_strpad(type, null_terminated ? H5T_STR_NULLTERM : H5T_STR_NULLPAD);
  return type;
}

}  // namespace

// ---- writing ----

void write_array(hid_t loc, const std::string& name, hid_t mem_type, hid_t file_type, const void* data,
                 const Dims& dims) {
  Handle space(dims.empty() ? H5Screate(H5S_SCALAR) : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
               H5Sclose);
  Handle links(H5Pcreate(H5P_LINK_CREATE), H5Pclose);  // "particles/x" creates "particles"
  H5Pset_create_intermediate_group(links.get(), 1);
  Handle set(H5Dcreate2(loc, name.c_str(), file_type, space.get(), links.get(), H5P_DEFAULT, H5P_DEFAULT), H5Dclose);
  if (!set.ok()) fail("cannot create dataset '" + name + "' (does it exist already?)");
  if (count_of(dims) > 0 && H5Dwrite(set.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    fail("cannot write dataset '" + name + "'");
}

void write_double(hid_t loc, const std::string& name, double v) {
  write_array(loc, name, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, &v, {});
}

void write_u64(hid_t loc, const std::string& name, std::uint64_t v) {
  write_array(loc, name, H5T_NATIVE_UINT64, H5T_STD_U64LE, &v, {});
}

void write_doubles(hid_t loc, const std::string& name, const std::vector<double>& v) {
  write_array(loc, name, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, v.data(), {v.size()});
}

void write_rows3(hid_t loc, const std::string& name, const double* data, std::size_t rows) {
  write_array(loc, name, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, data, {rows, 3});
}

void write_string(hid_t loc, const std::string& name, const std::string& text) {
  const Handle type(string_type(text.size(), false), H5Tclose);
  const std::string padded = text.empty() ? std::string(1, '\0') : text;
  write_array(loc, name, type.get(), type.get(), padded.data(), {});
}

void write_attribute(hid_t loc, const char* name, hid_t mem_type, hid_t file_type, const void* value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attr(H5Acreate2(loc, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!attr.ok()) fail(std::string("cannot create attribute '") + name + "'");
  if (H5Awrite(attr.get(), mem_type, value) < 0) fail(std::string("cannot write attribute '") + name + "'");
}

void write_attribute_int(hid_t loc, const char* name, int v) {
  write_attribute(loc, name, H5T_NATIVE_INT, H5T_STD_I32LE, &v);
}

void write_attribute_string(hid_t loc, const char* name, const std::string& text, bool null_terminated) {
  const Handle type(string_type(text.size(), null_terminated), H5Tclose);
  const std::string padded = text.empty() ? std::string(1, '\0') : text;
  write_attribute(loc, name, type.get(), type.get(), padded.data());
}

hid_t create_group(hid_t loc, const char* name) {
  const hid_t g = H5Gcreate2(loc, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (g < 0) fail(std::string("cannot create group '") + name + "' (does it exist already?)");
  return g;
}

// ---- reading ----

bool has_link(hid_t loc, const std::string& path) { return H5Lexists(loc, path.c_str(), H5P_DEFAULT) > 0; }

bool has_attribute(hid_t loc, const char* name) { return H5Aexists(loc, name) > 0; }

hid_t open_dataset(hid_t loc, const std::string& path) {
  std::size_t pos = 0;
  while ((pos = path.find('/', pos)) != std::string::npos) {
    const std::string parent = path.substr(0, pos);
    if (!has_link(loc, parent)) fail("missing group '" + parent + "'");
    ++pos;
  }
  if (!has_link(loc, path)) fail("missing dataset '" + path + "'");
  const hid_t set = H5Dopen2(loc, path.c_str(), H5P_DEFAULT);
  if (set < 0) fail("'" + path + "' is not a readable dataset");
  return set;
}

Dims dims_of(hid_t set) {
  Handle space(H5Dget_space(set), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  Dims dims(static_cast<std::size_t>(rank > 0 ? rank : 0));
  if (rank > 0) H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return dims;
}

std::string dims_text(const Dims& dims) {
  if (dims.empty()) return "scalar";
  std::string s;
  for (std::size_t k = 0; k < dims.size(); ++k) s += (k ? " x " : "") + std::to_string(dims[k]);
  return s;
}

void read_array(hid_t loc, const std::string& path, H5T_class_t cls, hid_t mem_type, void* out, const Dims& expected) {
  Handle set(open_dataset(loc, path), H5Dclose);
  Handle type(H5Dget_type(set.get()), H5Tclose);
  if (H5Tget_class(type.get()) != cls)
    fail("dataset '" + path + "' has the wrong type (expected " + (cls == H5T_FLOAT ? "floating point" : "integer") +
         ")");
  const Dims dims = dims_of(set.get());
  if (dims != expected) fail("dataset '" + path + "' has shape " + dims_text(dims) + ", expected " + dims_text(expected));
  if (count_of(dims) > 0 && H5Dread(set.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out) < 0)
    fail("cannot read dataset '" + path + "' (corrupt file?)");
}

hsize_t leading_length(hid_t loc, const std::string& path) {
  Handle set(open_dataset(loc, path), H5Dclose);
  const Dims dims = dims_of(set.get());
  if (dims.empty()) fail("dataset '" + path + "' is a scalar, expected an array");
  return dims[0];
}

double read_double(hid_t loc, const std::string& path) {
  double v = 0.0;
  read_array(loc, path, H5T_FLOAT, H5T_NATIVE_DOUBLE, &v, {});
  return v;
}

std::uint64_t read_u64(hid_t loc, const std::string& path) {
  std::uint64_t v = 0;
  read_array(loc, path, H5T_INTEGER, H5T_NATIVE_UINT64, &v, {});
  return v;
}

std::vector<double> read_doubles(hid_t loc, const std::string& path, hsize_t n) {
  std::vector<double> v(n);
  read_array(loc, path, H5T_FLOAT, H5T_NATIVE_DOUBLE, v.data(), {n});
  return v;
}

void read_rows3(hid_t loc, const std::string& path, double* out, hsize_t rows) {
  read_array(loc, path, H5T_FLOAT, H5T_NATIVE_DOUBLE, out, {rows, 3});
}

std::string read_string(hid_t loc, const std::string& path) {
  Handle set(open_dataset(loc, path), H5Dclose);
  const FixedString s = read_fixed_string(set.get(), false);
  if (s.status == FixedString::Status::not_fixed_string) fail("dataset '" + path + "' is not a fixed-length string");
  if (s.status == FixedString::Status::unreadable) fail("cannot read dataset '" + path + "' (corrupt file?)");
  return s.text;
}

void read_attribute(hid_t loc, const char* name, hid_t mem_type, void* value) {
  if (!has_attribute(loc, name)) fail(std::string("missing attribute '") + name + "'");
  Handle attr(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose);
  if (!attr.ok() || H5Aread(attr.get(), mem_type, value) < 0)
    fail(std::string("cannot read attribute '") + name + "'");
}

int read_attribute_int(hid_t loc, const char* name) {
  int v = 0;
  read_attribute(loc, name, H5T_NATIVE_INT, &v);
  return v;
}

FixedString read_attribute_string(hid_t loc, const char* name) {
  if (!has_attribute(loc, name)) fail(std::string("missing attribute '") + name + "'");
  Handle attr(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose);
  return read_fixed_string(attr.get(), true);
}

}  // namespace talus::hdf5
