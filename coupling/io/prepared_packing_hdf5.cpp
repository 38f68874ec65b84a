#include "coupling/io/prepared_packing_hdf5.hpp"

#include <hdf5.h>

#include "hdf5/datasets.hpp"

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

// The shared helpers (hdf5/datasets.hpp) throw hdf5::Error naming the dataset; the
// public functions name the file in front (PreparedPackingError).
template <class F>
auto naming(const std::string& file, const F& f) {
  return hdf5::naming_errors(f, [&](const char* what) { fail(file, what); });
}

void check_format(hid_t loc, const std::string& file) {
  if (!hdf5::has_attribute(loc, "format")) fail(file, "missing attribute 'format' (not a talus prepared packing)");
  const std::string s = hdf5::read_attribute_string(loc, "format").text;  // "" when not a string
  if (s != kFormat) fail(file, "attribute 'format' is '" + s + "', expected '" + kFormat + "'");
  const int version = naming(file, [&] { return hdf5::read_attribute_int(loc, "version"); });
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
    naming(tmp, [&] {
      hdf5::write_attribute_string(file.get(), "format", kFormat);
      hdf5::write_attribute_int(file.get(), "version", kVersion);
      Handle rve(hdf5::create_group(file.get(), "rve"), H5Gclose);
      dem::io::write_rve_state(rve.get(), p.params, p.state, "'" + tmp + "':/rve");
      Handle measured(hdf5::create_group(file.get(), "measured"), H5Gclose);
      for (const Measured& m : kMeasured) hdf5::write_double(measured.get(), m.name, p.*m.field);
      hdf5::write_string(file.get(), "keys", keys_text(p));
    });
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
  if (!hdf5::has_link(file.get(), "rve")) fail(path, "missing group 'rve'");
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
    const double v = naming(path, [&] { return hdf5::read_double(file.get(), std::string("measured/") + m.name); });
    if (!std::isfinite(v) || !m.valid(v))
      fail(path, "dataset 'measured/" + std::string(m.name) + "' holds an unphysical value " + std::to_string(v));
    p.*m.field = v;
  }
  p.keys = parse_keys(naming(path, [&] { return hdf5::read_string(file.get(), "keys"); }), path);
  if (const std::string d = prepared_packing_disagreement(p); !d.empty())
    fail(path, d + " (the file was edited or is corrupt; prepare it again)");
  return p;
}

}  // namespace talus::coupling::io
