#include "dem/io/rve_hdf5.hpp"

#include <hdf5.h>

#include "dem/rve_state_fields.hpp"
#include "dem/state_check.hpp"
#include "hdf5/datasets.hpp"

#include <array>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <utility>
#include <variant>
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

// Runs `f`; a helper's error (hdf5::Error, naming the dataset) gets `where` in front.
template <class F>
auto naming(const std::string& where, const F& f) {
  return hdf5::naming_errors(f, [&](const char* what) { fail(where, what); });
}

// The shared helpers (hdf5/datasets.hpp) throw hdf5::Error naming the dataset; the
// public functions below name the group in front (RveStateError).
using hdf5::has_link;
using hdf5::leading_length;
using hdf5::read_array;
using hdf5::read_double;
using hdf5::read_string;
using hdf5::read_u64;
using hdf5::write_array;
using hdf5::write_double;
using hdf5::write_string;
using hdf5::write_u64;

void write_vec3s(hid_t loc, const std::string& name, const std::vector<Vec3>& v) {
  hdf5::write_rows3(loc, name, v.empty() ? nullptr : v.data()->data(), v.size());
}

void write_mat3(hid_t loc, const std::string& name, const Mat3& m) {
  std::array<double, 9> rows{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) rows[static_cast<std::size_t>(3 * r + c)] = m(r, c);
  write_array(loc, name, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, rows.data(), {3, 3});
}

std::vector<Vec3> read_vec3s(hid_t loc, const std::string& path, hsize_t n) {
  std::vector<Vec3> v(n);
  hdf5::read_rows3(loc, path, v.empty() ? nullptr : v.data()->data(), n);
  return v;
}

Mat3 read_mat3(hid_t loc, const std::string& path) {
  std::array<double, 9> rows{};
  read_array(loc, path, H5T_FLOAT, H5T_NATIVE_DOUBLE, rows.data(), {3, 3});
  Mat3 m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = rows[static_cast<std::size_t>(3 * r + c)];
  return m;
}

int check_format(hid_t loc, const std::string& where) {
  if (!hdf5::has_attribute(loc, "format")) fail(where, "missing attribute 'format' (not a talus RVE state)");
  const hdf5::FixedString format = hdf5::read_attribute_string(loc, "format");
  if (format.status == hdf5::FixedString::Status::not_fixed_string) fail(where, "attribute 'format' is not a string");
  const std::string& s = format.text;
  if (s != kFormat) fail(where, "attribute 'format' is '" + s + "', expected '" + kFormat + "'");
  const int version = hdf5::read_attribute_int(loc, "version");
  if (version < oldest_state_version || version > kVersion)
    fail(where, "format version " + std::to_string(version) + " (this talus reads versions " +
                    std::to_string(oldest_state_version) + " to " + std::to_string(kVersion) +
                    (version == 2 ? "; version 2 stored frame velocities, version 3 the peculiar velocity c'" : "") +
                    ")");
  return version;
}

// ---- the fields of Rve::State (dem/rve_state_fields.hpp), by type ----

void write_field(hid_t g, const FieldInfo& f, const std::vector<Vec3>& v) {
  write_vec3s(g, f.name, v);
}
void write_field(hid_t g, const FieldInfo& f, const std::vector<double>& v) {
  hdf5::write_doubles(g, f.name, v);
}
void write_field(hid_t g, const FieldInfo& f, const Mat3& m) {
  write_mat3(g, f.name, m);
}
void write_field(hid_t g, const FieldInfo& f, const IMat3& m) {
  std::array<std::int64_t, 9> rows{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) rows[static_cast<std::size_t>(3 * r + c)] = m(r, c);
  write_array(g, f.name, H5T_NATIVE_INT64, H5T_STD_I64LE, rows.data(), {3, 3});
}
void write_field(hid_t g, const FieldInfo& f, std::uint64_t v) {
  write_u64(g, f.name, v);
}
void write_field(hid_t g, const FieldInfo& f, double v) { write_double(g, f.name, v); }
void write_field(hid_t g, const FieldInfo& f, bool v) {
  const std::uint8_t b = v ? 1 : 0;
  write_array(g, f.name, H5T_NATIVE_UINT8, H5T_STD_U8LE, &b, {});
}
void write_field(hid_t g, const FieldInfo& f, const Vec3& v) {
  write_array(g, f.name, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, v.data(), {3});
}
void write_field(hid_t g, const FieldInfo& f, const std::vector<TangentialHistory>& h) {
  std::vector<std::uint32_t> i, j;
  std::vector<Vec3> force;
  i.reserve(h.size()), j.reserve(h.size()), force.reserve(h.size());
  for (const TangentialHistory& t : h) i.push_back(t.i), j.push_back(t.j), force.push_back(t.force);
  const std::string group = f.name;
  write_array(g, group + "/i", H5T_NATIVE_UINT32, H5T_STD_U32LE, i.data(), {i.size()});
  write_array(g, group + "/j", H5T_NATIVE_UINT32, H5T_STD_U32LE, j.data(), {j.size()});
  write_vec3s(g, group + "/force", force);
}
void write_field(hid_t g, const FieldInfo&, const EnergyLedger& e) {
  for (const LedgerTerm& term : ledger_terms) write_double(g, term.name, e.*term.value);
}

// Reads each type of field; `particles` sizes the per-particle ones.
struct FieldReader {
  hid_t g;
  hsize_t particles;
  const std::string& where;
  int version;  // of the file: a ledger term it predates keeps its default

  hsize_t length(const FieldInfo& f) const {
    return f.extent == Extent::particles ? particles : leading_length(g, f.name);
  }
  void operator()(const FieldInfo& f, std::vector<Vec3>& v) const { v = read_vec3s(g, f.name, length(f)); }
  void operator()(const FieldInfo& f, std::vector<double>& v) const { v = hdf5::read_doubles(g, f.name, length(f)); }
  void operator()(const FieldInfo& f, Mat3& m) const { m = read_mat3(g, f.name); }
  void operator()(const FieldInfo& f, IMat3& m) const {
    std::array<std::int64_t, 9> rows{};
    read_array(g, f.name, H5T_INTEGER, H5T_NATIVE_INT64, rows.data(), {3, 3});
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) m(r, k) = rows[static_cast<std::size_t>(3 * r + k)];
  }
  void operator()(const FieldInfo& f, std::uint64_t& v) const { v = read_u64(g, f.name); }
  void operator()(const FieldInfo& f, double& v) const { v = read_double(g, f.name); }
  void operator()(const FieldInfo& f, bool& v) const {
    std::uint8_t b = 0;
    read_array(g, f.name, H5T_INTEGER, H5T_NATIVE_UINT8, &b, {});
    if (b > 1) fail(where, "dataset '" + std::string(f.name) + "' is " + std::to_string(b) + ", not 0 or 1");
    v = b == 1;
  }
  void operator()(const FieldInfo& f, Vec3& v) const {
    read_array(g, f.name, H5T_FLOAT, H5T_NATIVE_DOUBLE, v.data(), {3});
  }
  void operator()(const FieldInfo& f, std::vector<TangentialHistory>& h) const {
    const std::string group = f.name;
    const hsize_t k = leading_length(g, group + "/i");
    std::vector<std::uint32_t> i(k), j(k);
    read_array(g, group + "/i", H5T_INTEGER, H5T_NATIVE_UINT32, i.data(), {k});
    read_array(g, group + "/j", H5T_INTEGER, H5T_NATIVE_UINT32, j.data(), {k});
    const std::vector<Vec3> force = read_vec3s(g, group + "/force", k);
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
      if (version >= term.since) e.*term.value = read_double(g, term.name);
  }
};

const char* reference_name(DampingReference r) { return r == DampingReference::rest ? "rest" : "mean_flow"; }

// One stored value of a struct S: its dataset name, unit, member. `effect`: written since the
// effects were declared (December 2026); older files lack it and ran with the default.
template <class S>
struct StoredField {
  const char* name;
  const char* unit;
  std::variant<std::string S::*, double S::*, bool S::*, std::uint64_t S::*, DampingReference S::*> member;
  bool effect = false;
};

// The parameters (group params/): a new one is a line here.
const StoredField<ContactParams> kContactFields[] = {
    {"normal", "law name", &ContactParams::normal},
    {"kn", "N/m (linear) or N/m^1.5 (hertz)", &ContactParams::kn},
    {"tangential", "law name", &ContactParams::tangential},
    {"kt", "N/m", &ContactParams::kt},
    {"friction", "1", &ContactParams::friction},
    {"normal_damping", "N s/m", &ContactParams::normal_damping},
    {"tangential_damping", "N s/m", &ContactParams::tangential_damping},
    {"rolling", "law name", &ContactParams::rolling, true},
    {"rolling_friction", "1", &ContactParams::rolling_friction, true},
    {"rolling_damping", "N m s", &ContactParams::rolling_damping, true},
};
const StoredField<RveParams> kRveFields[] = {
    {"damping", "N s/m", &RveParams::damping},
    {"damping_reference", "mean_flow or rest", &RveParams::damping_reference},
    {"skin", "m", &RveParams::skin},
    {"rotation", "0 or 1", &RveParams::rotation, true},
    {"reynolds_stress", "0 or 1", &RveParams::reynolds_stress, true},
};
// The run record of a talus rve checkpoint (group run/).
const StoredField<RveRunRecord> kRunFields[] = {
    {"scene", "TOML text", &RveRunRecord::scene_toml},
    {"outputs", "rows", &RveRunRecord::outputs},
    {"schedule_step", "DEM steps", &RveRunRecord::schedule_step},
    {"schedule_time", "s", &RveRunRecord::schedule_time},
    {"scheduled_time", "s", &RveRunRecord::scheduled_time},
    {"last_row_time", "s", &RveRunRecord::last_row_time},
};

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};

template <class S, std::size_t N>
void write_fields(hid_t g, const S& s, const StoredField<S> (&fields)[N]) {
  for (const StoredField<S>& f : fields)
    std::visit(Overloaded{[&](std::string S::*m) { write_string(g, f.name, s.*m); },
                          [&](double S::*m) { write_double(g, f.name, s.*m); },
                          [&](bool S::*m) { write_u64(g, f.name, s.*m ? 1 : 0); },
                          [&](std::uint64_t S::*m) { write_u64(g, f.name, s.*m); },
                          [&](DampingReference S::*m) { write_string(g, f.name, reference_name(s.*m)); }},
               f.member);
}

// Reads `fields` from group/ (`effects`: the file has the effect fields).
template <class S, std::size_t N>
void read_fields(hid_t g, const std::string& group, S& s, const StoredField<S> (&fields)[N], bool effects,
                 const std::string& where) {
  for (const StoredField<S>& f : fields) {
    if (f.effect && !effects) continue;
    const std::string path = group + "/" + f.name;
    std::visit(Overloaded{[&](std::string S::*m) { s.*m = read_string(g, path); },
                          [&](double S::*m) { s.*m = read_double(g, path); },
                          [&](bool S::*m) { s.*m = read_u64(g, path) != 0; },
                          [&](std::uint64_t S::*m) { s.*m = read_u64(g, path); },
                          [&](DampingReference S::*m) {
                            const std::string ref = read_string(g, path);
                            if (ref == "rest") s.*m = DampingReference::rest;
                            else if (ref == "mean_flow") s.*m = DampingReference::mean_flow;
                            else fail(where, "dataset '" + path + "' is '" + ref + "', expected 'mean_flow' or 'rest'");
                          }},
               f.member);
  }
}

void write_params(hid_t g, const RveParams& params) {
  Handle p(hdf5::create_group(g, "params"), H5Gclose);
  write_fields(p.get(), params.contact, kContactFields);
  write_fields(p.get(), params, kRveFields);
}

RveParams read_params(hid_t g, const std::string& where) {
  RveParams params;
  // Effects: absent from files written before they were declared, which ran with the defaults.
  const bool effects = has_link(g, "params/rolling");
  read_fields(g, "params", params.contact, kContactFields, effects, where);
  read_fields(g, "params", params, kRveFields, effects, where);
  return params;
}

}  // namespace

void write_rve_state(std::int64_t group, const RveParams& params, const Rve::State& state,
                     const std::string& where) {
  QuietErrors quiet;
  const hid_t g = group;
  naming(where, [&] {
    hdf5::write_attribute_string(g, "format", kFormat, /*null_terminated=*/true);
    hdf5::write_attribute_int(g, "version", kVersion);
    write_params(g, params);
    for_each_state_field(state, [&](const FieldInfo& info, const auto& value) { write_field(g, info, value); });
  });
}

RveSnapshot read_rve_state(std::int64_t group, const std::string& where) {
  QuietErrors quiet;
  const hid_t g = group;
  const int version = naming(where, [&] { return check_format(g, where); });
  RveSnapshot out;
  naming(where, [&] {
    out.params = read_params(g, where);
    const FieldReader reader{g, leading_length(g, "particles/radius"), where, version};
    for_each_state_field(out.state, [&](const FieldInfo& info, auto& value) {
      if (version >= info.since) reader(info, value);
    });
  });
  // Every value read like a scene value (dem/state_check.hpp names the dataset).
  try {
    check_param_values(out.params);
    check_state_values(out.state);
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
    naming(where, [&] {
      Handle g(hdf5::create_group(file, "run"), H5Gclose);
      write_fields(g.get(), run, kRunFields);
    });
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
  if (!has_link(file.get(), "run"))
    fail(where, "missing group 'run' (an RVE state, but not a checkpoint written by talus rve)");
  naming(where, [&] { read_fields(file.get(), "run", out.run, kRunFields, true, where); });
  check_run_record(out, where);
  return out;
}

}  // namespace talus::dem::io
