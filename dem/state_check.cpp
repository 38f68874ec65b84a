#include "dem/state_check.hpp"

#include "dem/rve_state_fields.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "text/number_text.hpp"

namespace talus::dem {
namespace {

// Past 2^48 steps t + dt no longer adds up (a double has 52 bits); no real run gets there.
constexpr std::uint64_t kMaxCount = std::uint64_t{1} << 48;

std::string g(double v) { return text::number_text(v, 4); }

[[noreturn]] void refuse(const std::string& field, const std::string& what) {
  throw std::invalid_argument("'" + field + "' " + what);
}

// The checks of one field, by its type and invariant (rve_state_fields.hpp).
struct FieldCheck {
  const FieldInfo& info;
  StateNames names;
  bool restore;
  const std::string& prefix;
  std::size_t particles;

  [[noreturn]] void refuse(const std::string& what) const {
    const std::string name = names == StateNames::files ? "'" + std::string(info.name) + "'" : info.title;
    throw std::invalid_argument(prefix + name + " " + what);
  }
  void length(std::size_t n) const {
    if (restore && info.extent == Extent::particles && n != particles)
      refuse("does not match the particles: " + std::to_string(n) + " entries for " + std::to_string(particles) +
             " particles");
  }

  void operator()(const std::vector<Vec3>& v) const {
    length(v.size());
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!v[i].allFinite())
        refuse((info.extent == Extent::list ? "of entry " : "of particle ") + std::to_string(i) + " is not finite");
  }
  void operator()(const std::vector<double>& v) const {
    length(v.size());
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!(v[i] > 0) || !std::isfinite(v[i]))
        refuse("of particle " + std::to_string(i) + " is " + g(v[i]) + " " + info.unit + ", not a finite value > 0");
  }
  void operator()(const Vec3& v) const {
    if (!v.allFinite()) refuse("is not finite");
  }
  void operator()(const Mat3& m) const {
    if (info.invariant == Invariant::rotation) return rotation(m);
    if (!m.allFinite()) refuse("is not finite");
    if (info.invariant != Invariant::lattice) return;
    if (m(1, 0) != 0 || m(2, 0) != 0 || m(2, 1) != 0) refuse("is not upper triangular");
    if (!(m(0, 0) > 0 && m(1, 1) > 0 && m(2, 2) > 0))
      refuse("has a diagonal entry <= 0 (det = " + g(m.determinant()) + " m^3, a cell needs det > 0)");
  }
  // Orthonormal to 1e-12: advance() keeps |QᵀQ − I| near 1e-15 (Newton-Schulz).
  void rotation(const Mat3& q) const {
    if (!restore) {
      if (!q.allFinite()) refuse("is not finite");
      return;
    }
    if (!q.allFinite() || !((q.transpose() * q - Mat3::Identity()).cwiseAbs().maxCoeff() <= 1e-12))
      refuse("is not orthonormal (|QᵀQ − I| > 1e-12)");
    if (!(q.determinant() > 0)) refuse("is a reflection (det < 0)");
  }
  void operator()(const IMat3& b) const {
    if (restore && b.determinant() != 1) refuse("does not have det = 1");
  }
  void operator()(std::uint64_t n) const {
    if (n > kMaxCount) refuse("is " + std::to_string(n) + ", more than 2^48");
  }
  void operator()(double t) const {
    if (!std::isfinite(t) || t < 0) refuse("is " + g(t) + " s, not a finite time >= 0");
  }
  void operator()(bool) const {}
  void operator()(const std::vector<TangentialHistory>& h) const {
    for (std::size_t k = 0; k < h.size(); ++k) {
      if (restore && !(h[k].i < h[k].j && h[k].j < particles))
        refuse("entry " + std::to_string(k) + " names the pair (" + std::to_string(h[k].i) + ", " +
               std::to_string(h[k].j) + "), not i < j < " + std::to_string(particles));
      if (!h[k].force.allFinite()) refuse("entry " + std::to_string(k) + " has a non-finite force");
    }
  }
  void operator()(const EnergyLedger& e) const {
    for (const LedgerTerm& term : ledger_terms) {
      const double v = e.*term.value;
      const std::string name = names == StateNames::files ? "'" + std::string(term.name) + "'" : term.name;
      if (!std::isfinite(v)) throw std::invalid_argument(prefix + name + " is not finite");
      if (term.non_negative && v < 0)
        throw std::invalid_argument(prefix + name + " is " + g(v) + " J, but a kinetic or stored energy is >= 0");
    }
  }
};

// What relates fields to each other.
void counters(const Rve::State& s) {
  // frame_step() re-bases at most once per step.
  if (s.rebases > s.steps)
    refuse("rebases", "is " + std::to_string(s.rebases) + ", more than the " + std::to_string(s.steps) + " steps");
  if ((s.steps == 0) != (s.time == 0))
    refuse("time", "(" + g(s.time) + " s) and 'steps' (" + std::to_string(s.steps) +
                       ") disagree: one is zero, the other not");
}

// Largest |a_i| w_i over the particles, and which.
template <class Weight>
std::pair<double, std::size_t> largest(const std::vector<Vec3>& a, const Weight& w) {
  std::pair<double, std::size_t> out{0.0, 0};
  for (std::size_t i = 0; i < a.size(); ++i)
    if (const double v = a[i].norm() * w(i); v > out.first) out = {v, i};
  return out;
}

void bounded(const std::pair<double, std::size_t>& travel, double limit, const char* field, const std::string& what,
             double dt) {
  if (travel.first <= limit) return;
  refuse(field, "of particle " + std::to_string(travel.second) + " " + what + " " + g(travel.first) +
                    " m in one step of " + g(dt) + " s, more than the " + g(limit) +
                    " m the run's high-rate guard allows (the file is corrupt or was edited)");
}

}  // namespace

void check_state_fields(const Rve::State& s, StateNames names, bool restore, const std::string& prefix) {
  for_each_state_field(s, [&](const FieldInfo& info, const auto& value) {
    FieldCheck{info, names, restore, prefix, s.particles.size()}(value);
  });
}

void check_state_values(const Rve::State& s) {
  check_state_fields(s, StateNames::files, false);
  counters(s);
}

void check_param_values(const RveParams& params) {
  const ContactParams& c = params.contact;
  if (!(c.kn > 0) || !std::isfinite(c.kn)) refuse("params/kn", "is " + g(c.kn) + ", not a finite stiffness > 0");
  const std::pair<const char*, double> rest[] = {{"params/kt", c.kt},
                                                 {"params/friction", c.friction},
                                                 {"params/normal_damping", c.normal_damping},
                                                 {"params/tangential_damping", c.tangential_damping},
                                                 {"params/rolling_friction", c.rolling_friction},
                                                 {"params/rolling_damping", c.rolling_damping},
                                                 {"params/damping", params.damping},
                                                 {"params/skin", params.skin}};
  for (const auto& [field, v] : rest)
    if (!(v >= 0) || !std::isfinite(v)) refuse(field, "is " + g(v) + ", not a finite value >= 0");
}

void check_state_rates(const Rve::State& s, double dt) {
  const Particles& p = s.particles;
  if (p.radius.empty() || !(dt > 0)) return;
  const std::size_t n = p.size();
  if (p.v.size() != n || p.omega.size() != n || p.force.size() != n || p.torque.size() != n || p.mass.size() != n ||
      p.inertia.size() != n)
    return;  // Rve::restore() names the mismatch
  const double r_min = *std::min_element(p.radius.begin(), p.radius.end());
  const double limit = Rve::flow_step_limit * r_min;
  // Call after check_state_values (a NaN compares false and would slip through here).
  bounded(largest(p.v, [&](std::size_t) { return dt; }), limit, "particles/v", "(the peculiar velocity c) moves it",
          dt);
  bounded(largest(p.force, [&](std::size_t i) { return 0.5 * dt * dt / p.mass[i]; }), 2 * limit, "particles/force",
          "kicks it by", dt);
  bounded(largest(p.omega, [&](std::size_t i) { return p.radius[i] * dt; }), 4 * limit, "particles/omega",
          "turns its surface by", dt);
  bounded(largest(p.torque, [&](std::size_t i) { return 0.5 * dt * dt * p.radius[i] / p.inertia[i]; }), 8 * limit,
          "particles/torque", "kicks its surface by", dt);
}

}  // namespace talus::dem
