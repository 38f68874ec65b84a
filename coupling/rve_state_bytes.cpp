#include "coupling/rve_state_bytes.hpp"

#include "dem/rve_state_fields.hpp"

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

namespace talus::coupling {
namespace {

constexpr std::uint64_t kMagic = 0x74616c7573525645ull;  // "talusRVE"
// 2: Q0 (the initial frame); 3: the energy ledger; 4 on: dem/rve_state_fields.hpp (3 still reads).
constexpr std::uint64_t kVersion = dem::state_version;

template <class T>
void put(std::vector<std::byte>& out, const T* data, std::size_t count) {
  const std::uint64_t n = count;
  const auto* nb = reinterpret_cast<const std::byte*>(&n);
  out.insert(out.end(), nb, nb + sizeof n);
  const auto* b = reinterpret_cast<const std::byte*>(data);
  out.insert(out.end(), b, b + count * sizeof(T));
}
template <class T>
void put_one(std::vector<std::byte>& out, const T& v) { put(out, &v, 1); }
template <class T>
void put_vec(std::vector<std::byte>& out, const std::vector<T>& v) { put(out, v.data(), v.size()); }

struct Reader {
  std::span<const std::byte>& in;
  std::uint64_t count(const char* field, std::size_t element) {
    std::uint64_t n = 0;
    if (in.size() < sizeof n) throw std::runtime_error(std::string("RVE state image ends before ") + field);
    std::memcpy(&n, in.data(), sizeof n);
    in = in.subspan(sizeof n);
    if (n > in.size() / element)
      throw std::runtime_error(std::string("RVE state image: ") + field + " claims " + std::to_string(n) +
                               " elements, more than the " + std::to_string(in.size()) + " bytes left");
    return n;
  }
  template <class T>
  void take(T* data, std::uint64_t n) {
    if (n == 0) return;  // an empty vector's data() may be null, which memcpy must not get
    std::memcpy(static_cast<void*>(data), in.data(), n * sizeof(T));  // Eigen types: plain doubles inside
    in = in.subspan(n * sizeof(T));
  }
  template <class T>
  std::vector<T> vec(const char* field) {
    std::vector<T> v(count(field, sizeof(T)));
    take(v.data(), v.size());
    return v;
  }
  template <class T>
  T one(const char* field) {
    if (count(field, sizeof(T)) != 1) throw std::runtime_error(std::string("RVE state image: ") + field + " is not one value");
    T v;
    take(&v, 1);
    return v;
  }
};

// Each field in the order of the tables: vectors as a count and their
// elements, every other value as a count of one.
template <class T>
void put_field(std::vector<std::byte>& out, const std::vector<T>& v) { put_vec(out, v); }
template <class T>
void put_field(std::vector<std::byte>& out, const T& v) { put_one(out, v); }
template <class T>
void take_field(Reader& r, const char* field, std::vector<T>& v, std::uint64_t) { v = r.vec<T>(field); }
template <class T>
void take_field(Reader& r, const char* field, T& v, std::uint64_t) { v = r.one<T>(field); }
// Before version 5 the ledger had no rolling work: eight doubles, read as the defaults had it.
struct LedgerV3 {
  double imposed_work, kinetic, stored, friction, dashpot, damping, kinetic0, stored0;
};
void take_field(Reader& r, const char* field, dem::EnergyLedger& e, std::uint64_t version) {
  if (version >= 5) {
    e = r.one<dem::EnergyLedger>(field);
    return;
  }
  const LedgerV3 o = r.one<LedgerV3>(field);
  e = dem::EnergyLedger{};
  e.imposed_work = o.imposed_work, e.kinetic = o.kinetic, e.stored = o.stored, e.friction = o.friction;
  e.dashpot = o.dashpot, e.damping = o.damping, e.kinetic0 = o.kinetic0, e.stored0 = o.stored0;
}

}  // namespace

void pack_rve_state(const dem::Rve::State& s, std::vector<std::byte>& out) {
  put_one(out, kMagic);
  put_one(out, kVersion);
  dem::for_each_state_field(s, [&](const dem::FieldInfo&, const auto& value) { put_field(out, value); });
}

dem::Rve::State unpack_rve_state(std::span<const std::byte>& in) {
  Reader r{in};
  if (r.one<std::uint64_t>("magic") != kMagic) throw std::runtime_error("not an RVE state image (bad magic word)");
  const auto version = r.one<std::uint64_t>("version");
  if (version < dem::oldest_state_version || version > kVersion)
    throw std::runtime_error("RVE state image version " + std::to_string(version) + " (this talus reads " +
                             std::to_string(dem::oldest_state_version) + " to " + std::to_string(kVersion) + ")");
  dem::Rve::State s;
  dem::for_each_state_field(s, [&](const dem::FieldInfo& info, auto& value) {
    if (version >= static_cast<std::uint64_t>(info.since)) take_field(r, info.name, value, version);
  });
  return s;  // Rve::restore() checks every invariant of the content
}

}  // namespace talus::coupling
