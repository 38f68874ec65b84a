#include "coupling/rve_state_bytes.hpp"

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

namespace talus::coupling {
namespace {

constexpr std::uint64_t kMagic = 0x74616c7573525645ull;  // "talusRVE"
// 2: Q0 (the initial frame); 3: the energy ledger; 4: rolling springs and work (3 is still read)
constexpr std::uint64_t kVersion = 4;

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

// Version 3's ledger (no rolling work): read as the defaults had it.
struct LedgerV3 {
  double imposed_work, kinetic, stored, friction, dashpot, damping, kinetic0, stored0;
};

}  // namespace

void pack_rve_state(const dem::Rve::State& s, std::vector<std::byte>& out) {
  put_one(out, kMagic);
  put_one(out, kVersion);
  const dem::Particles& p = s.particles;
  put_vec(out, p.x), put_vec(out, p.v), put_vec(out, p.omega), put_vec(out, p.force), put_vec(out, p.torque);
  put_vec(out, p.radius), put_vec(out, p.mass), put_vec(out, p.inertia);
  put_one(out, s.L), put_one(out, s.Q), put_one(out, s.L0), put_one(out, s.Q0), put_one(out, s.basis), put_one(out, s.rebases);
  put_one(out, s.L_at_build);
  put_vec(out, s.x_at_build);
  put_vec(out, s.history);
  put_vec(out, s.rolling);
  put_one(out, s.time), put_one(out, s.steps), put_one(out, s.neighbour_builds);
  put_one(out, s.energy);
}

dem::Rve::State unpack_rve_state(std::span<const std::byte>& in) {
  Reader r{in};
  if (r.one<std::uint64_t>("magic") != kMagic) throw std::runtime_error("not an RVE state image (bad magic word)");
  const auto version = r.one<std::uint64_t>("version");
  if (version != kVersion && version != 3)
    throw std::runtime_error("RVE state image version " + std::to_string(version) + " (this talus reads " +
                             std::to_string(kVersion) + " and 3)");
  dem::Rve::State s;
  dem::Particles& p = s.particles;
  p.x = r.vec<dem::Vec3>("x"), p.v = r.vec<dem::Vec3>("v"), p.omega = r.vec<dem::Vec3>("omega");
  p.force = r.vec<dem::Vec3>("force"), p.torque = r.vec<dem::Vec3>("torque");
  p.radius = r.vec<double>("radius"), p.mass = r.vec<double>("mass"), p.inertia = r.vec<double>("inertia");
  s.L = r.one<dem::Mat3>("L"), s.Q = r.one<dem::Mat3>("Q"), s.L0 = r.one<dem::Mat3>("L0");
  s.Q0 = r.one<dem::Mat3>("Q0");
  s.basis = r.one<dem::IMat3>("basis"), s.rebases = r.one<std::uint64_t>("rebases");
  s.L_at_build = r.one<dem::Mat3>("L_at_build");
  s.x_at_build = r.vec<dem::Vec3>("x_at_build");
  s.history = r.vec<dem::TangentialHistory>("history");
  if (version > 3) s.rolling = r.vec<dem::Vec3>("rolling");
  s.time = r.one<double>("time"), s.steps = r.one<std::uint64_t>("steps");
  s.neighbour_builds = r.one<std::uint64_t>("neighbour_builds");
  if (version == 3) {
    const LedgerV3 e = r.one<LedgerV3>("energy");
    s.energy = {e.imposed_work, e.kinetic, e.stored, e.friction, e.dashpot, e.damping, e.kinetic0, e.stored0, 0.0};
  } else {
    s.energy = r.one<dem::EnergyLedger>("energy");
  }
  return s;  // Rve::restore() checks every invariant of the content
}

}  // namespace talus::coupling
