#include "coupling/io/prepared_packing_hdf5.hpp"

#include <hdf5.h>

#include "hdf5/fixed_string.hpp"
#include "hdf5/handle.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <utility>

#include "coupling/prepared_packing_check.hpp"
#include "dem/io/rve_hdf5.hpp"

namespace talus::coupling::io {
namespace {

constexpr const char* kFormat = "talus.prepared_packing";
constexpr int kVersion = 1;

using hdf5::Handle;
using hdf5::QuietErrors;

[[noreturn]] void fail(const std::string& file, const std::string& what) {
  throw PreparedPackingError("packing file '" + file + "': " + what);
}

// A string type of `size` bytes, null padded (fixed length: no HDF5 heap).
hid_t string_type(std::size_t size) {
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, std::max<std::size_t>(size, 1));
  H5Tset_strpad(type, H5T_STR_NULLPAD);
  return type;
}

void write_double(hid_t loc, const char* name, double v, const std::string& file) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle set(H5Dcreate2(loc, name, H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose);
  if (!set.ok() || H5Dwrite(set.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &v) < 0)
    fail(file, std::string("cannot write dataset '") + name + "'");
}

void write_text(hid_t loc, const char* name, const std::string& text, const std::string& file) {
  const Handle type(string_type(text.size()), H5Tclose);
  const std::string padded = text.empty() ? std::string(1, '\0') : text;
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle set(H5Dcreate2(loc, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose);
  if (!set.ok() || H5Dwrite(set.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, padded.data()) < 0)
    fail(file, std::string("cannot write dataset '") + name + "'");
}

void write_attributes(hid_t loc) {
  const Handle type(string_type(std::string(kFormat).size()), H5Tclose);
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle format(H5Acreate2(loc, "format", type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  H5Awrite(format.get(), type.get(), kFormat);
  Handle version(H5Acreate2(loc, "version", H5T_STD_I32LE, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  H5Awrite(version.get(), H5T_NATIVE_INT, &kVersion);
}

hid_t open_dataset(hid_t loc, const std::string& path, const std::string& file) {
  const auto slash = path.find('/');
  if (slash != std::string::npos && H5Lexists(loc, path.substr(0, slash).c_str(), H5P_DEFAULT) <= 0)
    fail(file, "missing group '" + path.substr(0, slash) + "'");
  if (H5Lexists(loc, path.c_str(), H5P_DEFAULT) <= 0) fail(file, "missing dataset '" + path + "'");
  const hid_t set = H5Dopen2(loc, path.c_str(), H5P_DEFAULT);
  if (set < 0) fail(file, "'" + path + "' is not a readable dataset");
  return set;
}

double read_double(hid_t loc, const std::string& path, const std::string& file) {
  Handle set(open_dataset(loc, path, file), H5Dclose);
  Handle type(H5Dget_type(set.get()), H5Tclose);
  Handle space(H5Dget_space(set.get()), H5Sclose);
  if (H5Tget_class(type.get()) != H5T_FLOAT || H5Sget_simple_extent_ndims(space.get()) != 0)
    fail(file, "dataset '" + path + "' is not a floating-point scalar");
  double v = 0.0;
  if (H5Dread(set.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &v) < 0)
    fail(file, "cannot read dataset '" + path + "' (corrupt file?)");
  return v;
}

std::string read_text(hid_t loc, const std::string& path, const std::string& file) {
  Handle set(open_dataset(loc, path, file), H5Dclose);
  const hdf5::FixedString s = hdf5::read_fixed_string(set.get(), false);
  if (s.status == hdf5::FixedString::Status::not_fixed_string)
    fail(file, "dataset '" + path + "' is not a fixed-length string");
  if (s.status == hdf5::FixedString::Status::unreadable) fail(file, "cannot read dataset '" + path + "' (corrupt file?)");
  return s.text;
}

void check_format(hid_t loc, const std::string& file) {
  if (H5Aexists(loc, "format") <= 0) fail(file, "missing attribute 'format' (not a talus prepared packing)");
  Handle attr(H5Aopen(loc, "format", H5P_DEFAULT), H5Aclose);
  const std::string s = hdf5::read_fixed_string(attr.get(), true).text;  // "" when not a string
  if (s != kFormat) fail(file, "attribute 'format' is '" + s + "', expected '" + kFormat + "'");
  if (H5Aexists(loc, "version") <= 0) fail(file, "missing attribute 'version'");
  int version = 0;
  Handle vattr(H5Aopen(loc, "version", H5P_DEFAULT), H5Aclose);
  H5Aread(vattr.get(), H5T_NATIVE_INT, &version);
  if (version != kVersion)
    fail(file, "format version " + std::to_string(version) + " (this talus reads version " +
                   std::to_string(kVersion) + ")");
}

std::string keys_text(const PreparedPacking& p) {
  std::string text;
  for (const auto& [path, value] : p.keys) text += path + " = " + value + "\n";
  return text;
}

std::vector<std::pair<std::string, std::string>> parse_keys(const std::string& text, const std::string& file) {
  std::vector<std::pair<std::string, std::string>> keys;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const auto eq = line.find(" = ");
    if (eq == 0 || eq == std::string::npos || eq + 3 == line.size())
      fail(file, "dataset 'keys' has a line that is not 'path = value': '" + line + "'");
    keys.emplace_back(line.substr(0, eq), line.substr(eq + 3));
  }
  return keys;
}

// The measured scalars: name, field, and whether a value is physical.
struct Measured {
  const char* name;
  double PreparedPacking::*field;
  bool (*valid)(double);
};
const Measured kMeasured[] = {
    {"solid_density", &PreparedPacking::solid_density, [](double v) { return v > 0; }},
    {"pressure", &PreparedPacking::pressure, [](double v) { return v > 0; }},
    {"porosity", &PreparedPacking::porosity, [](double v) { return v > 0 && v < 1; }},
    {"coordination", &PreparedPacking::coordination, [](double v) { return v >= 0; }},
    {"unbalanced_ratio", &PreparedPacking::unbalanced_ratio, [](double v) { return v >= 0; }},
    {"constrained_modulus", &PreparedPacking::constrained_modulus, [](double v) { return v > 0; }},
    {"dt", &PreparedPacking::dt, [](double v) { return v > 0; }},
};

}  // namespace

void write_prepared_packing(const std::string& path, const PreparedPacking& p) {
  const std::string tmp = path + ".tmp";
  {
    QuietErrors quiet;
    Handle file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    if (!file.ok()) fail(tmp, "cannot create the file");
    write_attributes(file.get());
    {
      Handle rve(H5Gcreate2(file.get(), "rve", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
      dem::io::write_rve_state(rve.get(), p.params, p.state, "'" + tmp + "':/rve");
      Handle measured(H5Gcreate2(file.get(), "measured", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
      for (const Measured& m : kMeasured) write_double(measured.get(), m.name, p.*m.field, tmp);
      write_text(file.get(), "keys", keys_text(p), tmp);
    }
    if (H5Fflush(file.get(), H5F_SCOPE_GLOBAL) < 0) fail(tmp, "cannot write the file");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) fail(path, "cannot rename '" + tmp + "' to it: " + ec.message());
}

PreparedPacking read_prepared_packing(const std::string& path) {
  QuietErrors quiet;
  if (!std::filesystem::exists(path)) fail(path, "does not exist (make it with talus prepare)");
  if (H5Fis_hdf5(path.c_str()) <= 0) fail(path, "is not an HDF5 file (corrupt or truncated?)");
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.ok()) fail(path, "cannot be opened (corrupt or truncated?)");
  check_format(file.get(), path);
  PreparedPacking p;
  if (H5Lexists(file.get(), "rve", H5P_DEFAULT) <= 0) fail(path, "missing group 'rve'");
  {
    Handle rve(H5Gopen2(file.get(), "rve", H5P_DEFAULT), H5Gclose);
    if (!rve.ok()) fail(path, "'rve' is not a readable group");
    try {
      dem::io::RveSnapshot snap = dem::io::read_rve_state(rve.get(), "'" + path + "':/rve");
      p.params = std::move(snap.params);
      p.state = std::move(snap.state);
    } catch (const dem::io::RveStateError& e) {
      throw PreparedPackingError(std::string("packing file: ") + e.what());
    }
  }
  try {
    (void)dem::Rve::restore(p.params, p.state);  // every invariant an RVE relies on
  } catch (const std::invalid_argument& e) {
    fail(path, std::string("group 'rve' holds an invalid RVE state: ") + e.what());
  }
  for (const Measured& m : kMeasured) {
    const double v = read_double(file.get(), std::string("measured/") + m.name, path);
    if (!std::isfinite(v) || !m.valid(v))
      fail(path, "dataset 'measured/" + std::string(m.name) + "' holds an unphysical value " + std::to_string(v));
    p.*m.field = v;
  }
  p.keys = parse_keys(read_text(file.get(), "keys", path), path);
  if (const std::string d = prepared_packing_disagreement(p); !d.empty())
    fail(path, d + " (the file was edited or is corrupt; prepare it again)");
  return p;
}

}  // namespace talus::coupling::io
