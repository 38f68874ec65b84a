#include "dem/io/rve_hdf5.hpp"

#include <hdf5.h>

#include "dem/rve_state_fields.hpp"
#include "dem/state_check.hpp"
#include "hdf5/fixed_string.hpp"
#include "hdf5/handle.hpp"

#include <array>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <utility>
#include <vector>

namespace talus::dem::io {
namespace {

static_assert(sizeof(hid_t) == sizeof(std::int64_t), "hid_t is passed as int64_t");
// std::vector<Vec3> is then one contiguous N x 3 row-major block of doubles.
static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");

constexpr const char* kFormat = "talus.rve_state";
// Version 2 added L0, basis and rebases (the deformation history across
// re-bases); a version-1 file lacks L0, so F could not be recovered: refused.
// Version 3 (SLLOD): particles/v holds the peculiar velocity c' and
// particles/omega the lab spin Qᵀω (version 2 held frame velocities ẋ' and
// frame-relative spins, which would restart with a velocity kick), and Q0 was
// added: version 2 is refused. Version 4 added frame_spin; later versions:
// dem/rve_state_fields.hpp (state_version), which also says what each holds.
constexpr int kVersion = state_version;

using hdf5::Handle;
using hdf5::QuietErrors;

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw RveStateError("RVE state " + where + ": " + what);
}

// ---- writing ----

void write_array(hid_t loc, const std::string& name, hid_t mem_type, hid_t file_type, const void* data,
                 std::vector<hsize_t> dims, const std::string& where) {
  Handle space(dims.empty() ? H5Screate(H5S_SCALAR) : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
               H5Sclose);
  Handle links(H5Pcreate(H5P_LINK_CREATE), H5Pclose);  // "particles/x" creates "particles"
  H5Pset_create_intermediate_group(links.get(), 1);
  Handle set(H5Dcreate2(loc, name.c_str(), file_type, space.get(), links.get(), H5P_DEFAULT, H5P_DEFAULT), H5Dclose);
  if (!set.ok()) fail(where, "cannot create dataset '" + name + "' (does it exist already?)");
  hsize_t n = 1;
  for (hsize_t d : dims) n *= d;
  if (n > 0 && H5Dwrite(set.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    fail(where, "cannot write dataset '" + name + "'");
}

void write_double(hid_t loc, const std::string& name, double v, const std::string& where) {
  write_array(loc, name, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, &v, {}, where);
}

void write_u64(hid_t loc, const std::string& name, std::uint64_t v, const std::string& where) {
  write_array(loc, name, H5T_NATIVE_UINT64, H5T_STD_U64LE, &v, {}, where);
}

void write_vec3s(hid_t loc, const std::string& name, const std::vector<Vec3>& v, const std::string& where) {
  write_array(loc, name, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, v.empty() ? nullptr : v.data()->data(), {v.size(), 3},
              where);
}

void write_doubles(hid_t loc, const std::string& name, const std::vector<double>& v, const std::string& where) {
  write_array(loc, name, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, v.data(), {v.size()}, where);
}

void write_mat3(hid_t loc, const std::string& name, const Mat3& m, const std::string& where) {
  std::array<double, 9> rows{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) rows[static_cast<std::size_t>(3 * r + c)] = m(r, c);
  write_array(loc, name, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, rows.data(), {3, 3}, where);
}

void write_string(hid_t loc, const std::string& name, const std::string& s, const std::string& where) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), s.empty() ? 1 : s.size());
  H5Tset_strpad(type.get(), H5T_STR_NULLPAD);
  const std::string padded = s.empty() ? std::string(1, '\0') : s;
  write_array(loc, name, type.get(), type.get(), padded.data(), {}, where);
}

void write_attribute_string(hid_t loc, const char* name, const std::string& s) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), s.size());
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attr(H5Acreate2(loc, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  H5Awrite(attr.get(), type.get(), s.data());
}

void write_attribute_int(hid_t loc, const char* name, int v) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attr(H5Acreate2(loc, name, H5T_STD_I32LE, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  H5Awrite(attr.get(), H5T_NATIVE_INT, &v);
}

hid_t make_group(hid_t loc, const char* name, const std::string& where) {
  const hid_t g = H5Gcreate2(loc, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (g < 0) fail(where, std::string("cannot create group '") + name + "' (does it exist already?)");
  return g;
}

// ---- reading ----

// Opens `path` ("a/b") below `loc`, checking every link so the message names what is missing.
hid_t open_dataset(hid_t loc, const std::string& path, const std::string& where) {
  std::size_t pos = 0;
  while ((pos = path.find('/', pos)) != std::string::npos) {
    const std::string parent = path.substr(0, pos);
    if (H5Lexists(loc, parent.c_str(), H5P_DEFAULT) <= 0) fail(where, "missing group '" + parent + "'");
    ++pos;
  }
  if (H5Lexists(loc, path.c_str(), H5P_DEFAULT) <= 0) fail(where, "missing dataset '" + path + "'");
  const hid_t set = H5Dopen2(loc, path.c_str(), H5P_DEFAULT);
  if (set < 0) fail(where, "'" + path + "' is not a readable dataset");
  return set;
}

std::vector<hsize_t> dims_of(hid_t set) {
  Handle space(H5Dget_space(set), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank > 0 ? rank : 0));
  if (rank > 0) H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return dims;
}

std::string dims_text(const std::vector<hsize_t>& dims) {
  if (dims.empty()) return "scalar";
  std::string s;
  for (std::size_t k = 0; k < dims.size(); ++k) s += (k ? " x " : "") + std::to_string(dims[k]);
  return s;
}

// Reads a dataset of the expected shape and type class into `out` (count = product of dims).
void read_array(hid_t loc, const std::string& path, H5T_class_t cls, hid_t mem_type, void* out,
                const std::vector<hsize_t>& expected, const std::string& where) {
  Handle set(open_dataset(loc, path, where), H5Dclose);
  Handle type(H5Dget_type(set.get()), H5Tclose);
  if (H5Tget_class(type.get()) != cls)
    fail(where, "dataset '" + path + "' has the wrong type (expected " +
                    (cls == H5T_FLOAT ? "floating point" : "integer") + ")");
  const auto dims = dims_of(set.get());
  if (dims != expected)
    fail(where, "dataset '" + path + "' has shape " + dims_text(dims) + ", expected " + dims_text(expected));
  hsize_t n = 1;
  for (hsize_t d : dims) n *= d;
  if (n > 0 && H5Dread(set.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out) < 0)
    fail(where, "cannot read dataset '" + path + "' (corrupt file?)");
}

// Length of the first dimension of a dataset (to size the others against it).
hsize_t leading_length(hid_t loc, const std::string& path, const std::string& where) {
  Handle set(open_dataset(loc, path, where), H5Dclose);
  const auto dims = dims_of(set.get());
  if (dims.empty()) fail(where, "dataset '" + path + "' is a scalar, expected an array");
  return dims[0];
}

double read_double(hid_t loc, const std::string& path, const std::string& where) {
  double v = 0.0;
  read_array(loc, path, H5T_FLOAT, H5T_NATIVE_DOUBLE, &v, {}, where);
  return v;
}

std::uint64_t read_u64(hid_t loc, const std::string& path, const std::string& where) {
  std::uint64_t v = 0;
  read_array(loc, path, H5T_INTEGER, H5T_NATIVE_UINT64, &v, {}, where);
  return v;
}

std::vector<Vec3> read_vec3s(hid_t loc, const std::string& path, hsize_t n, const std::string& where) {
  std::vector<Vec3> v(n);
  read_array(loc, path, H5T_FLOAT, H5T_NATIVE_DOUBLE, v.empty() ? nullptr : v.data()->data(), {n, 3}, where);
  return v;
}

std::vector<double> read_doubles(hid_t loc, const std::string& path, hsize_t n, const std::string& where) {
  std::vector<double> v(n);
  read_array(loc, path, H5T_FLOAT, H5T_NATIVE_DOUBLE, v.data(), {n}, where);
  return v;
}

Mat3 read_mat3(hid_t loc, const std::string& path, const std::string& where) {
  std::array<double, 9> rows{};
  read_array(loc, path, H5T_FLOAT, H5T_NATIVE_DOUBLE, rows.data(), {3, 3}, where);
  Mat3 m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = rows[static_cast<std::size_t>(3 * r + c)];
  return m;
}

std::string read_string(hid_t loc, const std::string& path, const std::string& where) {
  Handle set(open_dataset(loc, path, where), H5Dclose);
  const hdf5::FixedString s = hdf5::read_fixed_string(set.get(), false);
  if (s.status == hdf5::FixedString::Status::not_fixed_string)
    fail(where, "dataset '" + path + "' is not a fixed-length string");
  if (s.status == hdf5::FixedString::Status::unreadable) fail(where, "cannot read dataset '" + path + "' (corrupt file?)");
  return s.text;
}

int check_format(hid_t loc, const std::string& where) {
  if (H5Aexists(loc, "format") <= 0) fail(where, "missing attribute 'format' (not a talus RVE state)");
  Handle attr(H5Aopen(loc, "format", H5P_DEFAULT), H5Aclose);
  const hdf5::FixedString format = hdf5::read_fixed_string(attr.get(), true);
  if (format.status == hdf5::FixedString::Status::not_fixed_string) fail(where, "attribute 'format' is not a string");
  const std::string& s = format.text;
  if (s != kFormat) fail(where, "attribute 'format' is '" + s + "', expected '" + kFormat + "'");
  int version = 0;
  if (H5Aexists(loc, "version") <= 0) fail(where, "missing attribute 'version'");
  Handle vattr(H5Aopen(loc, "version", H5P_DEFAULT), H5Aclose);
  H5Aread(vattr.get(), H5T_NATIVE_INT, &version);
  if (version < oldest_state_version || version > kVersion)
    fail(where, "format version " + std::to_string(version) + " (this talus reads versions " +
                    std::to_string(oldest_state_version) + " to " + std::to_string(kVersion) +
                    (version == 2 ? "; version 2 stored frame velocities, version 3 the peculiar velocity c'" : "") +
                    ")");
  return version;
}

// ---- the fields of Rve::State (dem/rve_state_fields.hpp), by type ----

void write_field(hid_t g, const FieldInfo& f, const std::vector<Vec3>& v, const std::string& where) {
  write_vec3s(g, f.name, v, where);
}
void write_field(hid_t g, const FieldInfo& f, const std::vector<double>& v, const std::string& where) {
  write_doubles(g, f.name, v, where);
}
void write_field(hid_t g, const FieldInfo& f, const Mat3& m, const std::string& where) {
  write_mat3(g, f.name, m, where);
}
void write_field(hid_t g, const FieldInfo& f, const IMat3& m, const std::string& where) {
  std::array<std::int64_t, 9> rows{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) rows[static_cast<std::size_t>(3 * r + c)] = m(r, c);
  write_array(g, f.name, H5T_NATIVE_INT64, H5T_STD_I64LE, rows.data(), {3, 3}, where);
}
void write_field(hid_t g, const FieldInfo& f, std::uint64_t v, const std::string& where) {
  write_u64(g, f.name, v, where);
}
void write_field(hid_t g, const FieldInfo& f, double v, const std::string& where) { write_double(g, f.name, v, where); }
void write_field(hid_t g, const FieldInfo& f, bool v, const std::string& where) {
  const std::uint8_t b = v ? 1 : 0;
  write_array(g, f.name, H5T_NATIVE_UINT8, H5T_STD_U8LE, &b, {}, where);
}
void write_field(hid_t g, const FieldInfo& f, const Vec3& v, const std::string& where) {
  write_array(g, f.name, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, v.data(), {3}, where);
}
void write_field(hid_t g, const FieldInfo& f, const std::vector<TangentialHistory>& h, const std::string& where) {
  std::vector<std::uint32_t> i, j;
  std::vector<Vec3> force;
  i.reserve(h.size()), j.reserve(h.size()), force.reserve(h.size());
  for (const TangentialHistory& t : h) i.push_back(t.i), j.push_back(t.j), force.push_back(t.force);
  const std::string group = f.name;
  write_array(g, group + "/i", H5T_NATIVE_UINT32, H5T_STD_U32LE, i.data(), {i.size()}, where);
  write_array(g, group + "/j", H5T_NATIVE_UINT32, H5T_STD_U32LE, j.data(), {j.size()}, where);
  write_vec3s(g, group + "/force", force, where);
}
void write_field(hid_t g, const FieldInfo&, const EnergyLedger& e, const std::string& where) {
  for (const LedgerTerm& term : ledger_terms) write_double(g, term.name, e.*term.value, where);
}

// Reads each type of field; `particles` sizes the per-particle ones.
struct FieldReader {
  hid_t g;
  hsize_t particles;
  const std::string& where;
  int version;  // of the file: a ledger term it predates keeps its default

  hsize_t length(const FieldInfo& f) const {
    return f.extent == Extent::particles ? particles : leading_length(g, f.name, where);
  }
  void operator()(const FieldInfo& f, std::vector<Vec3>& v) const { v = read_vec3s(g, f.name, length(f), where); }
  void operator()(const FieldInfo& f, std::vector<double>& v) const { v = read_doubles(g, f.name, length(f), where); }
  void operator()(const FieldInfo& f, Mat3& m) const { m = read_mat3(g, f.name, where); }
  void operator()(const FieldInfo& f, IMat3& m) const {
    std::array<std::int64_t, 9> rows{};
    read_array(g, f.name, H5T_INTEGER, H5T_NATIVE_INT64, rows.data(), {3, 3}, where);
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) m(r, k) = rows[static_cast<std::size_t>(3 * r + k)];
  }
  void operator()(const FieldInfo& f, std::uint64_t& v) const { v = read_u64(g, f.name, where); }
  void operator()(const FieldInfo& f, double& v) const { v = read_double(g, f.name, where); }
  void operator()(const FieldInfo& f, bool& v) const {
    std::uint8_t b = 0;
    read_array(g, f.name, H5T_INTEGER, H5T_NATIVE_UINT8, &b, {}, where);
    if (b > 1) fail(where, "dataset '" + std::string(f.name) + "' is " + std::to_string(b) + ", not 0 or 1");
    v = b == 1;
  }
  void operator()(const FieldInfo& f, Vec3& v) const {
    read_array(g, f.name, H5T_FLOAT, H5T_NATIVE_DOUBLE, v.data(), {3}, where);
  }
  void operator()(const FieldInfo& f, std::vector<TangentialHistory>& h) const {
    const std::string group = f.name;
    const hsize_t k = leading_length(g, group + "/i", where);
    std::vector<std::uint32_t> i(k), j(k);
    read_array(g, group + "/i", H5T_INTEGER, H5T_NATIVE_UINT32, i.data(), {k}, where);
    read_array(g, group + "/j", H5T_INTEGER, H5T_NATIVE_UINT32, j.data(), {k}, where);
    const std::vector<Vec3> force = read_vec3s(g, group + "/force", k, where);
    h.resize(k);
    for (std::size_t m = 0; m < k; ++m) {
      if (i[m] >= particles || j[m] >= particles)
        fail(where, "dataset '" + group + "/i' or '" + group + "/j' names particle " +
                        std::to_string(std::max(i[m], j[m])) + " of " + std::to_string(particles));
      h[m] = TangentialHistory{i[m], j[m], force[m]};
    }
  }
  void operator()(const FieldInfo&, EnergyLedger& e) const {
    for (const LedgerTerm& term : ledger_terms)
      if (version >= term.since) e.*term.value = read_double(g, term.name, where);
  }
};

const char* reference_name(DampingReference r) { return r == DampingReference::rest ? "rest" : "mean_flow"; }

}  // namespace

void write_rve_state(std::int64_t group, const RveParams& params, const Rve::State& state,
                     const std::string& where) {
  QuietErrors quiet;
  const hid_t g = group;
  write_attribute_string(g, "format", kFormat);
  write_attribute_int(g, "version", kVersion);
  {
    Handle p(make_group(g, "params", where), H5Gclose);
    const ContactParams& c = params.contact;
    write_string(p.get(), "normal", c.normal, where);
    write_double(p.get(), "kn", c.kn, where);
    write_string(p.get(), "tangential", c.tangential, where);
    write_double(p.get(), "kt", c.kt, where);
    write_double(p.get(), "friction", c.friction, where);
    write_double(p.get(), "normal_damping", c.normal_damping, where);
    write_double(p.get(), "tangential_damping", c.tangential_damping, where);
    write_double(p.get(), "damping", params.damping, where);
    write_string(p.get(), "damping_reference", reference_name(params.damping_reference), where);
    write_double(p.get(), "skin", params.skin, where);
    // The effects (added December 2026; a file without them has the defaults: read_rve_state).
    write_string(p.get(), "rolling", c.rolling, where);
    write_double(p.get(), "rolling_friction", c.rolling_friction, where);
    write_double(p.get(), "rolling_damping", c.rolling_damping, where);
    write_u64(p.get(), "rotation", params.rotation ? 1 : 0, where);
    write_u64(p.get(), "reynolds_stress", params.reynolds_stress ? 1 : 0, where);
  }
  for_each_state_field(state, [&](const FieldInfo& info, const auto& value) { write_field(g, info, value, where); });
}

RveSnapshot read_rve_state(std::int64_t group, const std::string& where) {
  QuietErrors quiet;
  const hid_t g = group;
  const int version = check_format(g, where);
  RveSnapshot out;
  RveParams& params = out.params;
  ContactParams& c = params.contact;
  c.normal = read_string(g, "params/normal", where);
  c.kn = read_double(g, "params/kn", where);
  c.tangential = read_string(g, "params/tangential", where);
  c.kt = read_double(g, "params/kt", where);
  c.friction = read_double(g, "params/friction", where);
  c.normal_damping = read_double(g, "params/normal_damping", where);
  c.tangential_damping = read_double(g, "params/tangential_damping", where);
  params.damping = read_double(g, "params/damping", where);
  const std::string ref = read_string(g, "params/damping_reference", where);
  if (ref == "rest") params.damping_reference = DampingReference::rest;
  else if (ref == "mean_flow") params.damping_reference = DampingReference::mean_flow;
  else fail(where, "dataset 'params/damping_reference' is '" + ref + "', expected 'mean_flow' or 'rest'");
  params.skin = read_double(g, "params/skin", where);
  // Effects: absent from files written before they were declared, which ran with the defaults.
  auto present = [&](const char* path) { return H5Lexists(g, path, H5P_DEFAULT) > 0; };
  if (present("params/rolling")) {
    c.rolling = read_string(g, "params/rolling", where);
    c.rolling_friction = read_double(g, "params/rolling_friction", where);
    c.rolling_damping = read_double(g, "params/rolling_damping", where);
    params.rotation = read_u64(g, "params/rotation", where) != 0;
    params.reynolds_stress = read_u64(g, "params/reynolds_stress", where) != 0;
  }

  Rve::State& s = out.state;
  const FieldReader reader{g, leading_length(g, "particles/radius", where), where, version};
  for_each_state_field(s, [&](const FieldInfo& info, auto& value) {
    if (version >= info.since) reader(info, value);
  });
  // Every value read like a scene value (dem/state_check.hpp names the dataset).
  try {
    check_param_values(params);
    check_state_values(s);
  } catch (const std::invalid_argument& bad) {
    fail(where, std::string("dataset ") + bad.what());
  }
  return out;
}

namespace {

// Creates path + ".tmp", lets `fill` write into its root group, then renames it
// over `path`: a crash never leaves a half-written file under the real name.
template <class Fill>
void write_atomically(const std::string& path, const Fill& fill) {
  const std::string tmp = path + ".tmp";
  {
    QuietErrors quiet;
    Handle file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    if (!file.ok()) throw RveStateError("cannot create RVE state file '" + tmp + "'");
    fill(file.get());
    if (H5Fflush(file.get(), H5F_SCOPE_GLOBAL) < 0) throw RveStateError("cannot write RVE state file '" + tmp + "'");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw RveStateError("cannot rename '" + tmp + "' to '" + path + "': " + ec.message());
}

// Opens an existing HDF5 file read-only, or throws naming it.
hid_t open_state_file(const std::string& path) {
  if (!std::filesystem::exists(path)) throw RveStateError("RVE state file '" + path + "' does not exist");
  if (H5Fis_hdf5(path.c_str()) <= 0)
    throw RveStateError("RVE state file '" + path + "' is not an HDF5 file (corrupt or truncated?)");
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) throw RveStateError("cannot open RVE state file '" + path + "' (corrupt or truncated?)");
  return file;
}

}  // namespace

void write_rve_file(const std::string& path, const RveParams& params, const Rve::State& state) {
  write_atomically(path, [&](hid_t file) { write_rve_state(file, params, state, "'" + path + "'"); });
}

RveSnapshot read_rve_file(const std::string& path) {
  QuietErrors quiet;
  Handle file(open_state_file(path), H5Fclose);
  return read_rve_state(file.get(), "'" + path + "'");
}

void write_rve_checkpoint(const std::string& path, const RveParams& params, const Rve::State& state,
                          const RveRunRecord& run) {
  const std::string where = "'" + path + "'";
  write_atomically(path, [&](hid_t file) {
    write_rve_state(file, params, state, where);
    Handle g(make_group(file, "run", where), H5Gclose);
    write_string(g.get(), "scene", run.scene_toml, where);
    write_u64(g.get(), "outputs", run.outputs, where);
    write_u64(g.get(), "schedule_step", run.schedule_step, where);
    write_double(g.get(), "schedule_time", run.schedule_time, where);
    write_double(g.get(), "scheduled_time", run.scheduled_time, where);
    write_double(g.get(), "last_row_time", run.last_row_time, where);
  });
}

namespace {

// The run record is outside input like the state: a schedule origin past the state's
// step would make the output schedule count down through 2^64 (a hang).
void check_run_record(const RveCheckpoint& c, const std::string& where) {
  const Rve::State& s = c.rve.state;
  const RveRunRecord& r = c.run;
  // steps <= 2^48 and a finite time >= 0: checked with the state (check_state_values).
  if (r.schedule_step > s.steps)
    fail(where, "dataset 'run/schedule_step' (" + std::to_string(r.schedule_step) + ") lies past the state's step " +
                    std::to_string(s.steps));
  if (r.outputs > s.steps)
    fail(where, "dataset 'run/outputs' (" + std::to_string(r.outputs) + ") exceeds the state's steps");
  if (!std::isfinite(r.schedule_time) || r.schedule_time < 0 || !std::isfinite(r.scheduled_time) ||
      r.scheduled_time < r.schedule_time)
    fail(where, "datasets 'run/schedule_time' and 'run/scheduled_time' are not times with 0 <= schedule_time <= "
                "scheduled_time");
  // A row is written at the state's time, so none lies past it; < 0 means no row yet.
  if (!std::isfinite(r.last_row_time) || r.last_row_time > s.time)
    fail(where, "dataset 'run/last_row_time' is not a time up to the state's time");
}
}  // namespace

RveCheckpoint read_rve_checkpoint(const std::string& path) {
  QuietErrors quiet;
  Handle file(open_state_file(path), H5Fclose);
  const std::string where = "'" + path + "'";
  RveCheckpoint out;
  out.rve = read_rve_state(file.get(), where);
  if (H5Lexists(file.get(), "run", H5P_DEFAULT) <= 0)
    fail(where, "missing group 'run' (an RVE state, but not a checkpoint written by talus rve)");
  out.run.scene_toml = read_string(file.get(), "run/scene", where);
  out.run.outputs = read_u64(file.get(), "run/outputs", where);
  out.run.schedule_step = read_u64(file.get(), "run/schedule_step", where);
  out.run.schedule_time = read_double(file.get(), "run/schedule_time", where);
  out.run.scheduled_time = read_double(file.get(), "run/scheduled_time", where);
  out.run.last_row_time = read_double(file.get(), "run/last_row_time", where);
  check_run_record(out, where);
  return out;
}

}  // namespace talus::dem::io
