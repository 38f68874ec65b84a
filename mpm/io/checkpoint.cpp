#include "mpm/io/checkpoint.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <span>
#include <tuple>
#include <utility>

#include <hdf5.h>

#include "hdf5/datasets.hpp"
#include "text/number_text.hpp"

namespace talus::mpm::io {

namespace fs = std::filesystem;

namespace {

constexpr const char* kFormat = "talus-mpm-checkpoint";
constexpr int kVersion = 1;

using hdf5::Handle;

[[noreturn]] void fail(const fs::path& file, const std::string& what) {
  throw CheckpointError("checkpoint " + file.string() + ": " + what);
}

void check(herr_t status, const fs::path& file, const std::string& what) {
  if (status < 0) fail(file, what);
}

void quiet_hdf5() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

// ---- attributes (collective in parallel HDF5: every rank writes the same value) ----
// The shared helpers (hdf5/datasets.hpp) name the attribute; the file goes in front.
template <class F>
auto naming(const fs::path& file, const F& f) {
  return hdf5::naming_errors(f, [&](const char* what) { fail(file, what); });
}

template <typename T>
void write_attr(hid_t loc, const char* name, hid_t type, const T& value, const fs::path& file) {
  naming(file, [&] { hdf5::write_attribute(loc, name, type, type, &value); });
}

void write_attr_string(hid_t loc, const char* name, const std::string& value, const fs::path& file) {
  naming(file, [&] { hdf5::write_attribute_string(loc, name, value); });
}

template <typename T>
T read_attr(hid_t loc, const char* name, hid_t type, const fs::path& file) {
  T value{};
  naming(file, [&] { hdf5::read_attribute(loc, name, type, &value); });
  return value;
}

std::string read_attr_string(hid_t loc, const char* name, const fs::path& file) {
  const hdf5::FixedString value = naming(file, [&] { return hdf5::read_attribute_string(loc, name); });
  if (value.status == hdf5::FixedString::Status::not_fixed_string)
    fail(file, std::string("attribute '") + name + "' is not a fixed-length string");
  if (value.status != hdf5::FixedString::Status::ok) fail(file, std::string("cannot read attribute '") + name + "'");
  return value.text;
}

// ---- datasets: a global array of `rows` x cols, each rank writes its rows ----
void write_rows(hid_t file_id, const char* name, hid_t type, std::uint64_t rows, std::uint64_t first_row,
                std::uint64_t local_rows, std::vector<hsize_t> cols, const void* data, const fs::path& file) {
  std::vector<hsize_t> dims{rows};
  dims.insert(dims.end(), cols.begin(), cols.end());
  const int rank = static_cast<int>(dims.size());
  Handle filespace(H5Screate_simple(rank, dims.data(), nullptr), H5Sclose);
  Handle dset(H5Dcreate2(file_id, name, type, filespace, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose);
  if (!dset.ok()) fail(file, std::string("cannot create dataset ") + name);
  std::vector<hsize_t> start(dims.size(), 0), count = dims;
  start[0] = first_row;
  count[0] = local_rows;
  Handle memspace(H5Screate_simple(rank, count.data(), nullptr), H5Sclose);
  if (local_rows == 0) {
    H5Sselect_none(filespace);
    H5Sselect_none(memspace);
  } else {
    check(H5Sselect_hyperslab(filespace, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr), file,
          std::string("bad selection in ") + name);
  }
  Handle dxpl(H5Pcreate(H5P_DATASET_XFER), H5Pclose);
  H5Pset_dxpl_mpio(dxpl, H5FD_MPIO_COLLECTIVE);
  static const double dummy = 0;  // a valid pointer for ranks that write nothing
  check(H5Dwrite(dset, type, memspace, filespace, dxpl, local_rows == 0 ? &dummy : data), file,
        std::string("cannot write dataset ") + name);
}

// Size of the first dimension of dataset `name` (and its total element count).
std::pair<hsize_t, hsize_t> dataset_extent(hid_t file_id, const char* name, const fs::path& file) {
  if (H5Lexists(file_id, name, H5P_DEFAULT) <= 0) fail(file, std::string("dataset '") + name + "' is missing");
  Handle dset(H5Dopen2(file_id, name, H5P_DEFAULT), H5Dclose);
  Handle space(H5Dget_space(dset), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space);
  if (rank < 1) return {0, 0};
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  hsize_t total = 1;
  for (hsize_t d : dims) total *= d;
  return {dims[0], total};
}

template <typename T>
std::vector<T> read_all(hid_t file_id, const char* name, hid_t type, const fs::path& file) {
  const auto [rows, total] = dataset_extent(file_id, name, file);
  (void)rows;
  std::vector<T> out(total);
  Handle dset(H5Dopen2(file_id, name, H5P_DEFAULT), H5Dclose);
  if (total > 0) check(H5Dread(dset, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()), file,
                       std::string("cannot read dataset ") + name);
  return out;
}

std::vector<std::byte> read_bytes(hid_t file_id, std::uint64_t first, std::uint64_t count, const fs::path& file) {
  std::vector<std::byte> out(count);
  Handle dset(H5Dopen2(file_id, "/packed/bytes", H5P_DEFAULT), H5Dclose);
  Handle filespace(H5Dget_space(dset), H5Sclose);
  hsize_t start = first, n = count;
  Handle memspace(H5Screate_simple(1, &n, nullptr), H5Sclose);
  if (count == 0) return out;
  check(H5Sselect_hyperslab(filespace, H5S_SELECT_SET, &start, nullptr, &n, nullptr), file, "bad selection in /packed/bytes");
  check(H5Dread(dset, H5T_NATIVE_UINT8, memspace, filespace, H5P_DEFAULT, out.data()), file, "cannot read /packed/bytes");
  return out;
}

CheckpointHeader read_header(hid_t file_id, const fs::path& file) {
  if (H5Aexists(file_id, "format") <= 0 || read_attr_string(file_id, "format", file) != kFormat)
    fail(file, "not a talus MPM checkpoint (root attribute format != \"talus-mpm-checkpoint\")");
  const int version = read_attr<int>(file_id, "version", H5T_NATIVE_INT, file);
  if (version != kVersion)
    fail(file, "checkpoint format version " + std::to_string(version) + ", this talus reads version " +
                   std::to_string(kVersion));
  CheckpointHeader h;
  h.dimension = read_attr<int>(file_id, "dimension", H5T_NATIVE_INT, file);
  h.time = read_attr<double>(file_id, "time", H5T_NATIVE_DOUBLE, file);
  h.steps = read_attr<std::uint64_t>(file_id, "steps", H5T_NATIVE_UINT64, file);
  h.dt = read_attr<double>(file_id, "dt", H5T_NATIVE_DOUBLE, file);
  h.next_output = read_attr<std::uint64_t>(file_id, "next_output", H5T_NATIVE_UINT64, file);
  h.next_checkpoint = read_attr<std::uint64_t>(file_id, "next_checkpoint", H5T_NATIVE_UINT64, file);
  h.ranks = read_attr<int>(file_id, "ranks", H5T_NATIVE_INT, file);
  h.points = read_attr<std::uint64_t>(file_id, "points", H5T_NATIVE_UINT64, file);
  h.reason = read_attr_string(file_id, "reason", file);
  h.scene = read_attr_string(file_id, "scene", file);
  if (h.dimension != 2 && h.dimension != 3) fail(file, "dimension " + std::to_string(h.dimension) + " is not 2 or 3");
  if (h.ranks < 1) fail(file, "ranks attribute < 1");
  // Read like scene input: a clock a run could not have reached is refused, not run
  // (NaN ends a run at once, -1 runs it past its duration). 2^48 steps: see scene/budget.hpp.
  constexpr std::uint64_t kMaxSteps = std::uint64_t{1} << 48;
  if (!std::isfinite(h.time) || h.time < 0) fail(file, "time attribute is not a finite time >= 0");
  if (h.steps > kMaxSteps) fail(file, "steps attribute is more than 2^48");
  if ((h.steps == 0) != (h.time == 0)) fail(file, "time and steps attributes disagree (one is zero, the other not)");
  // dt is the last step of the writing process: 0 when it failed in its first step.
  if (!std::isfinite(h.dt) || h.dt < 0) fail(file, "dt attribute is not a finite step >= 0");
  if (h.next_output > (std::uint64_t{1} << 53) || h.next_checkpoint > (std::uint64_t{1} << 53))
    fail(file, "next_output or next_checkpoint attribute is beyond 2^53");
  if (h.points == 0) fail(file, "points attribute is 0");
  return h;
}

std::string g(double v) { return text::number_text(v, 4); }

// Every row of the /points datasets read like scene input; a message names the
// dataset, the point and the file.
void check_points_table(const CheckpointPoints& t, const fs::path& file) {
  const std::size_t n = t.id.size();
  const auto D = static_cast<std::size_t>(t.header.dimension);
  if (n != t.header.points || t.rank.size() != n || t.mass.size() != n || t.volume.size() != n ||
      t.position.size() != n * D || t.velocity.size() != n * D || t.stress.size() != n * 9)
    fail(file, "the /points datasets do not all hold the " + std::to_string(t.header.points) +
                   " points of the points attribute (" + std::to_string(D) + " position and velocity components, 9 "
                   "stress components each)");
  auto point = [&](std::size_t r) { return "point " + std::to_string(t.id[r]) + " (row " + std::to_string(r) + ")"; };
  std::vector<std::uint64_t> sorted = t.id;
  std::sort(sorted.begin(), sorted.end());
  if (const auto dup = std::adjacent_find(sorted.begin(), sorted.end()); dup != sorted.end())
    fail(file, "dataset /points/id holds the id " + std::to_string(*dup) + " twice (ids are unique)");
  for (std::size_t r = 0; r < n; ++r) {
    if (t.rank[r] < 0 || t.rank[r] >= t.header.ranks)
      fail(file, "dataset /points/rank: " + point(r) + " is on rank " + std::to_string(t.rank[r]) + " of " +
                     std::to_string(t.header.ranks));
    for (const auto& [name, v, unit] : {std::tuple{"/points/mass", t.mass[r], "kg"}, {"/points/volume", t.volume[r], "m^3"}})
      if (!(v > 0) || !std::isfinite(v))
        fail(file, std::string("dataset ") + name + ": " + point(r) + " has " + g(v) + " " + unit +
                       ", not a finite value > 0");
    const std::pair<const char*, std::span<const double>> vectors[] = {
        {"/points/position", {t.position.data() + r * D, D}},
        {"/points/velocity", {t.velocity.data() + r * D, D}},
        {"/points/stress", {t.stress.data() + r * 9, 9}}};
    for (const auto& [name, values] : vectors)
      for (double v : values)
        if (!std::isfinite(v)) fail(file, std::string("dataset ") + name + ": " + point(r) + " holds " + g(v));
  }
}

CheckpointPoints read_points_table(hid_t f, const CheckpointHeader& header, const fs::path& file) {
  CheckpointPoints t;
  t.header = header;
  t.id = read_all<std::uint64_t>(f, "/points/id", H5T_NATIVE_UINT64, file);
  t.rank = read_all<std::int32_t>(f, "/points/rank", H5T_NATIVE_INT32, file);
  t.mass = read_all<double>(f, "/points/mass", H5T_NATIVE_DOUBLE, file);
  t.volume = read_all<double>(f, "/points/volume", H5T_NATIVE_DOUBLE, file);
  t.position = read_all<double>(f, "/points/position", H5T_NATIVE_DOUBLE, file);
  t.velocity = read_all<double>(f, "/points/velocity", H5T_NATIVE_DOUBLE, file);
  t.stress = read_all<double>(f, "/points/stress", H5T_NATIVE_DOUBLE, file);
  check_points_table(t, file);
  return t;
}

void check_openable(const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) fail(file, "no such file");
  if (!fs::is_regular_file(file, ec)) fail(file, "not a regular file");
  quiet_hdf5();
  if (H5Fis_hdf5(file.string().c_str()) <= 0) fail(file, "not an HDF5 file (truncated or another format)");
}

}  // namespace

std::string numbering_disagreement(const CheckpointHeader& h) {
  // Outputs: output 0 at the start, then at most one per step; interval checkpoints: numbered
  // from 1, at most one per step. Their times are not stored: a restart may change the intervals
  // (app/output_series.hpp), so the numbers bound the steps, not the clock.
  const double steps = static_cast<double>(h.steps);
  if (h.next_output < 1)
    return "attribute next_output = 0 is behind the schedule: a run writes its output 0 at the start";
  if (h.next_checkpoint < 1) return "attribute next_checkpoint = 0: interval checkpoints are numbered from 1";
  if (static_cast<double>(h.next_output) > steps + 1)
    return "attribute next_output = " + std::to_string(h.next_output) + " counts more outputs than the " +
           std::to_string(h.steps) + " steps of the run can have written (at most steps + 1)";
  if (static_cast<double>(h.next_checkpoint) > steps + 1)
    return "attribute next_checkpoint = " + std::to_string(h.next_checkpoint) + " counts more checkpoints than the " +
           std::to_string(h.steps) + " steps of the run can have written (at most steps + 1)";
  return "";
}

void write_checkpoint(MPI_Comm comm, const fs::path& file, CheckpointHeader header, std::span<const std::byte> packed,
                      std::uint64_t local_points, const CheckpointView& view) {
  quiet_hdf5();
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  const int D = header.dimension;
  if (view.id.size() != local_points || view.position.size() != local_points * D ||
      view.velocity.size() != local_points * D || view.stress.size() != local_points * 9 ||
      view.mass.size() != local_points || view.volume.size() != local_points)
    throw std::invalid_argument("write_checkpoint: view sizes do not match local_points");

  // Global sizes and this rank's offsets (rank order).
  const std::uint64_t local_bytes = packed.size();
  std::vector<std::uint64_t> all_points(size), all_bytes(size);
  MPI_Allgather(&local_points, 1, MPI_UINT64_T, all_points.data(), 1, MPI_UINT64_T, comm);
  MPI_Allgather(&local_bytes, 1, MPI_UINT64_T, all_bytes.data(), 1, MPI_UINT64_T, comm);
  std::vector<std::uint64_t> offsets(size + 1, 0);
  for (int r = 0; r < size; ++r) offsets[r + 1] = offsets[r] + all_bytes[r];
  const std::uint64_t first_point = std::accumulate(all_points.begin(), all_points.begin() + rank, std::uint64_t{0});
  const std::uint64_t total_points = std::accumulate(all_points.begin(), all_points.end(), std::uint64_t{0});
  header.ranks = size;
  header.points = total_points;

  const fs::path tmp = file.string() + ".tmp";
  {
    Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    H5Pset_fapl_mpio(fapl, comm, MPI_INFO_NULL);
    Handle f(H5Fcreate(tmp.string().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl), H5Fclose);
    if (!f.ok()) fail(tmp, "cannot create file");
    write_attr_string(f, "format", kFormat, tmp);
    write_attr(f, "version", H5T_NATIVE_INT, kVersion, tmp);
    write_attr(f, "dimension", H5T_NATIVE_INT, header.dimension, tmp);
    write_attr(f, "time", H5T_NATIVE_DOUBLE, header.time, tmp);
    write_attr(f, "steps", H5T_NATIVE_UINT64, header.steps, tmp);
    write_attr(f, "dt", H5T_NATIVE_DOUBLE, header.dt, tmp);
    write_attr(f, "next_output", H5T_NATIVE_UINT64, header.next_output, tmp);
    write_attr(f, "next_checkpoint", H5T_NATIVE_UINT64, header.next_checkpoint, tmp);
    write_attr(f, "ranks", H5T_NATIVE_INT, header.ranks, tmp);
    write_attr(f, "points", H5T_NATIVE_UINT64, header.points, tmp);
    write_attr_string(f, "reason", header.reason, tmp);
    write_attr_string(f, "scene", header.scene, tmp);

    Handle packed_group(H5Gcreate2(f, "packed", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    Handle points_group(H5Gcreate2(f, "points", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    write_rows(f, "/packed/bytes", H5T_NATIVE_UINT8, offsets[size], offsets[rank], local_bytes, {}, packed.data(), tmp);
    // Small tables: rank 0 writes them whole.
    write_rows(f, "/packed/offsets", H5T_NATIVE_UINT64, size + 1, 0, rank == 0 ? size + 1 : 0, {}, offsets.data(), tmp);
    write_rows(f, "/packed/counts", H5T_NATIVE_UINT64, size, 0, rank == 0 ? size : 0, {}, all_points.data(), tmp);

    const hsize_t d = static_cast<hsize_t>(D);
    std::vector<std::int32_t> ranks(local_points, rank);
    write_rows(f, "/points/id", H5T_NATIVE_UINT64, total_points, first_point, local_points, {}, view.id.data(), tmp);
    write_rows(f, "/points/rank", H5T_NATIVE_INT32, total_points, first_point, local_points, {}, ranks.data(), tmp);
    write_rows(f, "/points/mass", H5T_NATIVE_DOUBLE, total_points, first_point, local_points, {}, view.mass.data(), tmp);
    write_rows(f, "/points/volume", H5T_NATIVE_DOUBLE, total_points, first_point, local_points, {}, view.volume.data(), tmp);
    write_rows(f, "/points/position", H5T_NATIVE_DOUBLE, total_points, first_point, local_points, {d},
               view.position.data(), tmp);
    write_rows(f, "/points/velocity", H5T_NATIVE_DOUBLE, total_points, first_point, local_points, {d},
               view.velocity.data(), tmp);
    // Column-major 3x3 stored as [i][j] = sigma(j, i): h5py sees f["points/stress"][p] as sigma^T;
    // sigma is symmetric for every material here, so rows and columns agree.
    write_rows(f, "/points/stress", H5T_NATIVE_DOUBLE, total_points, first_point, local_points, {3, 3},
               view.stress.data(), tmp);
  }
  MPI_Barrier(comm);  // every rank has closed the file
  int ok = 1;
  std::string message;
  if (rank == 0) {
    std::error_code ec;
    fs::rename(tmp, file, ec);
    if (ec) {
      ok = 0;
      message = ec.message();
    }
  }
  MPI_Bcast(&ok, 1, MPI_INT, 0, comm);
  if (!ok) fail(file, "cannot rename from " + tmp.string() + (message.empty() ? "" : ": " + message));
}

RestartImages read_checkpoint(MPI_Comm comm, const fs::path& file) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  check_openable(file);
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  H5Pset_fapl_mpio(fapl, comm, MPI_INFO_NULL);
  Handle f(H5Fopen(file.string().c_str(), H5F_ACC_RDONLY, fapl), H5Fclose);
  if (!f.ok()) fail(file, "HDF5 cannot open it (damaged file?)");
  RestartImages out;
  out.header = read_header(f, file);
  const auto offsets = read_all<std::uint64_t>(f, "/packed/offsets", H5T_NATIVE_UINT64, file);
  const auto counts = read_all<std::uint64_t>(f, "/packed/counts", H5T_NATIVE_UINT64, file);
  const auto [bytes, bytes_total] = dataset_extent(f, "/packed/bytes", file);
  (void)bytes_total;
  const auto writers = static_cast<std::size_t>(out.header.ranks);
  if (offsets.size() != writers + 1 || counts.size() != writers)
    fail(file, "/packed/offsets or /packed/counts does not match ranks = " + std::to_string(writers));
  if (offsets.front() != 0 || offsets.back() != bytes || !std::is_sorted(offsets.begin(), offsets.end()))
    fail(file, "/packed/offsets is inconsistent with /packed/bytes (" + std::to_string(bytes) + " bytes)");
  if (std::accumulate(counts.begin(), counts.end(), std::uint64_t{0}) != out.header.points)
    fail(file, "/packed/counts does not sum to the points attribute");
  out.same_ranks = static_cast<int>(writers) == size;
  out.table = read_points_table(f, out.header, file);
  for (std::size_t j = static_cast<std::size_t>(rank); j < writers; j += static_cast<std::size_t>(size)) {
    out.images.push_back(read_bytes(f, offsets[j], offsets[j + 1] - offsets[j], file));
    out.first_row.push_back(std::accumulate(counts.begin(), counts.begin() + static_cast<std::ptrdiff_t>(j),
                                            std::uint64_t{0}));
  }
  return out;
}

CheckpointPoints read_checkpoint_points(const fs::path& file) {
  check_openable(file);
  Handle f(H5Fopen(file.string().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!f.ok()) fail(file, "HDF5 cannot open it (damaged file?)");
  const CheckpointPoints raw = read_points_table(f, read_header(f, file), file);
  const std::size_t n = raw.id.size();
  const std::size_t D = static_cast<std::size_t>(raw.header.dimension);
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return raw.id[a] < raw.id[b]; });
  CheckpointPoints out;
  out.header = raw.header;
  for (std::size_t k : order) {
    out.id.push_back(raw.id[k]);
    out.rank.push_back(raw.rank[k]);
    out.mass.push_back(raw.mass[k]);
    out.volume.push_back(raw.volume[k]);
    for (std::size_t d = 0; d < D; ++d) out.position.push_back(raw.position[k * D + d]);
    for (std::size_t d = 0; d < D; ++d) out.velocity.push_back(raw.velocity[k * D + d]);
    for (std::size_t c = 0; c < 9; ++c) out.stress.push_back(raw.stress[k * 9 + c]);
  }
  return out;
}

}  // namespace talus::mpm::io
