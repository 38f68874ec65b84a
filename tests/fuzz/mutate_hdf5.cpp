#include "tests/fuzz/mutate_hdf5.hpp"

#include <cmath>
#include <cstdio>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

#include <hdf5.h>

namespace talus::fuzz {
namespace {

// A dataset (attribute empty) or an attribute of the object at `object`.
struct Target {
  std::string object, attribute;
  std::string name() const { return attribute.empty() ? object : object + " @" + attribute; }
};

herr_t collect_attribute(hid_t, const char* name, const H5A_info_t*, void* data) {
  auto* t = static_cast<std::pair<std::string, std::vector<Target>*>*>(data);
  t->second->push_back({t->first, name});
  return 0;
}

void collect_attributes(hid_t file, const std::string& object, std::vector<Target>& out) {
  const hid_t obj = H5Oopen(file, object.c_str(), H5P_DEFAULT);
  if (obj < 0) return;
  std::pair<std::string, std::vector<Target>*> data{object, &out};
  hsize_t idx = 0;
  H5Aiterate2(obj, H5_INDEX_NAME, H5_ITER_NATIVE, &idx, collect_attribute, &data);
  H5Oclose(obj);
}

struct Visit {
  hid_t file;
  std::vector<Target>* targets;
};

herr_t collect_link(hid_t, const char* name, const H5L_info_t*, void* data) {
  auto* v = static_cast<Visit*>(data);
  const std::string path = std::string("/") + name;
  const hid_t dset = H5Dopen2(v->file, path.c_str(), H5P_DEFAULT);
  if (dset >= 0) {
    v->targets->push_back({path, ""});
    H5Dclose(dset);
  }
  collect_attributes(v->file, path, *v->targets);
  return 0;
}

// The value an element becomes: the edges of the type's range and the
// non-numbers; for integers, doubles are converted by HDF5 (clipped to the range).
double hostile_value(Rng& rng, bool integer) {
  static const double floats[] = {std::nan(""), INFINITY, -INFINITY, 1e308, -1e308, 1e-308, -1.0, 0.0, -0.0, 1e15};
  static const double ints[] = {0.0, -1.0, 1.8446744073709552e19, 9.2233720368547758e18, 4294967296.0, 1e12, 2.0, 3.0};
  return integer ? ints[pick(rng, std::size(ints))] : floats[pick(rng, std::size(floats))];
}

std::string shortest(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

// Shape (empty dims: scalar) and file type of a target.
struct Values {
  hid_t type = -1;             // file type (copied)
  std::vector<hsize_t> dims;   // empty: scalar
  std::size_t count = 1;
};

Values shape_of(hid_t obj, bool attribute) {
  Values v;
  const hid_t space = attribute ? H5Aget_space(obj) : H5Dget_space(obj);
  const int rank = H5Sget_simple_extent_ndims(space);
  v.dims.resize(static_cast<std::size_t>(std::max(rank, 0)));
  if (rank > 0) H5Sget_simple_extent_dims(space, v.dims.data(), nullptr);
  v.count = static_cast<std::size_t>(H5Sget_simple_extent_npoints(space));
  H5Sclose(space);
  v.type = attribute ? H5Aget_type(obj) : H5Dget_type(obj);
  return v;
}

void read_as(hid_t obj, bool attribute, hid_t mem, void* buf) {
  if (attribute) H5Aread(obj, mem, buf);
  else H5Dread(obj, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
}

void write_as(hid_t obj, bool attribute, hid_t mem, const void* buf) {
  if (attribute) H5Awrite(obj, mem, buf);
  else H5Dwrite(obj, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
}

// Replaces dataset `path` by one of the same type with `rows` rows (first dimension),
// filled with the old rows repeated (a plausible-looking lie).
void resize_dataset(hid_t file, const std::string& path, const Values& v, hsize_t rows, std::string& log) {
  const hid_t dset = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
  const std::size_t size = H5Tget_size(v.type);
  std::vector<unsigned char> old(v.count * size);
  if (!old.empty()) H5Dread(dset, v.type, H5S_ALL, H5S_ALL, H5P_DEFAULT, old.data());
  H5Dclose(dset);
  H5Ldelete(file, path.c_str(), H5P_DEFAULT);
  std::vector<hsize_t> dims = v.dims;
  const std::size_t row_bytes = v.dims[0] > 0 ? old.size() / v.dims[0] : 0;
  dims[0] = rows;
  std::vector<unsigned char> data(row_bytes * rows);
  for (std::size_t b = 0; b < data.size() && !old.empty(); ++b) data[b] = old[b % old.size()];
  const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  const hid_t fresh = H5Dcreate2(file, path.c_str(), v.type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (!data.empty()) H5Dwrite(fresh, v.type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data());
  H5Dclose(fresh);
  H5Sclose(space);
  log += "  " + path + " resized from " + std::to_string(v.dims[0]) + " to " + std::to_string(rows) + " rows\n";
}

// Fixed-length string target: its text mutated as TOML and written back at its new length.
void mutate_string(hid_t file, const Target& t, const Values& v, Rng& rng, std::string& log) {
  const hid_t obj = t.attribute.empty() ? H5Dopen2(file, t.object.c_str(), H5P_DEFAULT)
                                        : H5Aopen_by_name(file, t.object.c_str(), t.attribute.c_str(), H5P_DEFAULT, H5P_DEFAULT);
  std::string text(H5Tget_size(v.type) * v.count, '\0');
  read_as(obj, !t.attribute.empty(), v.type, text.data());
  t.attribute.empty() ? H5Dclose(obj) : H5Aclose(obj);
  log += "  string " + t.name() + " mutated:\n";
  text = mutate_toml(text.substr(0, text.find('\0')), rng, log);
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, std::max<std::size_t>(text.size(), 1));
  H5Tset_strpad(type, H5T_STR_NULLPAD);
  const hid_t space = H5Screate(H5S_SCALAR);
  text.resize(std::max<std::size_t>(text.size(), 1));
  if (t.attribute.empty()) {
    H5Ldelete(file, t.object.c_str(), H5P_DEFAULT);
    const hid_t d = H5Dcreate2(file, t.object.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, text.data());
    H5Dclose(d);
  } else {
    const hid_t o = H5Oopen(file, t.object.c_str(), H5P_DEFAULT);
    H5Adelete(o, t.attribute.c_str());
    const hid_t a = H5Acreate2(o, t.attribute.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, type, text.data());
    H5Aclose(a);
    H5Oclose(o);
  }
  H5Sclose(space);
  H5Tclose(type);
}

void mutate_numbers(hid_t file, const Target& t, const Values& v, Rng& rng, std::string& log) {
  const bool attribute = !t.attribute.empty();
  const bool integer = H5Tget_class(v.type) == H5T_INTEGER;
  std::size_t op = pick(rng, 5);
  if (op == 3 && (attribute || v.dims.empty())) op = 4;  // nothing to resize: delete instead
  if (op == 3) {  // rows cut or extended
    const hsize_t n = v.dims[0];
    const hsize_t choices[] = {0, 1, n > 0 ? n - 1 : 2, n + 1, n / 2, 2 * n + 1, 10};
    resize_dataset(file, t.object, v, choices[pick(rng, std::size(choices))], log);
    return;
  }
  if (op == 4) {
    if (attribute) H5Adelete_by_name(file, t.object.c_str(), t.attribute.c_str(), H5P_DEFAULT);
    else H5Ldelete(file, t.object.c_str(), H5P_DEFAULT);
    log += "  " + t.name() + " deleted\n";
    return;
  }
  const hid_t obj = attribute ? H5Aopen_by_name(file, t.object.c_str(), t.attribute.c_str(), H5P_DEFAULT, H5P_DEFAULT)
                              : H5Dopen2(file, t.object.c_str(), H5P_DEFAULT);
  if (v.count == 0) {
    log += "  " + t.name() + " is empty: left alone\n";
  } else if (op == 2) {  // bits of one element flipped, in its stored bytes
    const std::size_t size = H5Tget_size(v.type);
    std::vector<unsigned char> raw(v.count * size);
    read_as(obj, attribute, v.type, raw.data());
    const std::size_t at = pick(rng, raw.size());
    const int bit = static_cast<int>(pick(rng, 8));
    raw[at] = static_cast<unsigned char>(raw[at] ^ (1u << bit));
    write_as(obj, attribute, v.type, raw.data());
    log += "  " + t.name() + ": bit " + std::to_string(bit) + " of byte " + std::to_string(at) + " flipped\n";
  } else {  // one element (op 0) or all (op 1) set to a hostile value
    std::vector<double> values(v.count);
    read_as(obj, attribute, H5T_NATIVE_DOUBLE, values.data());
    const double x = hostile_value(rng, integer);
    const std::size_t at = pick(rng, v.count);
    for (std::size_t i = 0; i < v.count; ++i)
      if (op == 1 || i == at) values[i] = x;
    // Out-of-range integers are clipped by the conversion (HDF5's default), not an error.
    write_as(obj, attribute, H5T_NATIVE_DOUBLE, values.data());
    log += "  " + t.name() + ": " + (op == 1 ? std::string("all ") + std::to_string(v.count) + " values"
                                              : "element " + std::to_string(at)) +
           " set to " + shortest(x) + "\n";
  }
  attribute ? H5Aclose(obj) : H5Dclose(obj);
}

}  // namespace

void mutate_hdf5(const std::filesystem::path& file, Rng& rng, std::string& log) {
  H5E_auto2_t func = nullptr;
  void* client = nullptr;
  H5Eget_auto2(H5E_DEFAULT, &func, &client);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // probing with H5Dopen2 is expected to fail on groups
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (f < 0) {
    H5Eset_auto2(H5E_DEFAULT, func, client);
    throw std::runtime_error("mutate_hdf5: cannot open '" + file.string() + "'");
  }
  std::vector<Target> targets;
  collect_attributes(f, "/", targets);
  Visit visit{f, &targets};
  H5Lvisit(f, H5_INDEX_NAME, H5_ITER_NATIVE, collect_link, &visit);
  const Target t = targets.at(pick(rng, targets.size()));
  const bool attribute = !t.attribute.empty();
  const hid_t obj = attribute ? H5Aopen_by_name(f, t.object.c_str(), t.attribute.c_str(), H5P_DEFAULT, H5P_DEFAULT)
                              : H5Dopen2(f, t.object.c_str(), H5P_DEFAULT);
  Values v = shape_of(obj, attribute);
  attribute ? H5Aclose(obj) : H5Dclose(obj);
  const H5T_class_t cls = H5Tget_class(v.type);
  if (cls == H5T_STRING && H5Tis_variable_str(v.type) <= 0) {
    mutate_string(f, t, v, rng, log);
  } else if (cls == H5T_INTEGER || cls == H5T_FLOAT) {
    mutate_numbers(f, t, v, rng, log);
  } else {
    if (attribute) H5Adelete_by_name(f, t.object.c_str(), t.attribute.c_str(), H5P_DEFAULT);
    else H5Ldelete(f, t.object.c_str(), H5P_DEFAULT);
    log += "  " + t.name() + " deleted\n";
  }
  H5Tclose(v.type);
  H5Fclose(f);
  H5Eset_auto2(H5E_DEFAULT, func, client);
}

namespace {
// The whole dataset as doubles (HDF5 converts), with the open handles to write it back.
struct WholeDataset {
  hid_t file = -1, set = -1;
  std::vector<double> values;
  WholeDataset(const std::filesystem::path& path, const std::string& dataset, unsigned mode) {
    file = H5Fopen(path.c_str(), mode, H5P_DEFAULT);
    set = file < 0 ? -1 : H5Dopen2(file, dataset.c_str(), H5P_DEFAULT);
    if (set < 0) throw std::runtime_error("set_element: no dataset " + dataset + " in " + path.string());
    const hid_t space = H5Dget_space(set);
    values.resize(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
    H5Sclose(space);
    if (H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
      throw std::runtime_error("set_element: cannot read " + dataset);
  }
  ~WholeDataset() {
    if (set >= 0) H5Dclose(set);
    if (file >= 0) H5Fclose(file);
  }
  WholeDataset(const WholeDataset&) = delete;
  WholeDataset& operator=(const WholeDataset&) = delete;
};
}  // namespace

void set_element(const std::filesystem::path& file, const std::string& dataset, std::size_t element, double value) {
  WholeDataset d(file, dataset, H5F_ACC_RDWR);
  if (element >= d.values.size()) throw std::runtime_error("set_element: " + dataset + " is shorter");
  d.values[element] = value;
  if (H5Dwrite(d.set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, d.values.data()) < 0)
    throw std::runtime_error("set_element: cannot write " + dataset);
}

double get_element(const std::filesystem::path& file, const std::string& dataset, std::size_t element) {
  WholeDataset d(file, dataset, H5F_ACC_RDONLY);
  if (element >= d.values.size()) throw std::runtime_error("get_element: " + dataset + " is shorter");
  return d.values[element];
}

}  // namespace talus::fuzz
