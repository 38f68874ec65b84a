#include "dem/state_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace talus::dem {
namespace {

// Past 2^48 steps t + dt no longer adds up (a double has 52 bits); no real run gets there.
constexpr std::uint64_t kMaxCount = std::uint64_t{1} << 48;

std::string g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

[[noreturn]] void refuse(const std::string& field, const std::string& what) {
  throw std::invalid_argument("'" + field + "' " + what);
}

void finite_vectors(const std::vector<Vec3>& v, const char* field) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!v[i].allFinite()) refuse(field, "of particle " + std::to_string(i) + " is not finite");
}

void positive_scalars(const std::vector<double>& v, const char* field, const char* unit) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!(v[i] > 0) || !std::isfinite(v[i]))
      refuse(field, "of particle " + std::to_string(i) + " is " + g(v[i]) + " " + unit + ", not a finite value > 0");
}

void lattice(const Mat3& L, const char* field) {
  if (!L.allFinite()) refuse(field, "is not finite");
  if (L(1, 0) != 0 || L(2, 0) != 0 || L(2, 1) != 0) refuse(field, "is not upper triangular");
  if (!(L(0, 0) > 0 && L(1, 1) > 0 && L(2, 2) > 0))
    refuse(field, "has a diagonal entry <= 0 (det = " + g(L.determinant()) + " m^3, a cell needs det > 0)");
}

void energies(const EnergyLedger& e) {
  const std::pair<const char*, double> all[] = {
      {"energy_imposed_work", e.imposed_work}, {"energy_kinetic", e.kinetic}, {"energy_stored", e.stored},
      {"energy_friction", e.friction},         {"energy_dashpot", e.dashpot}, {"energy_damping", e.damping},
      {"energy_kinetic0", e.kinetic0},         {"energy_stored0", e.stored0},  {"energy_rolling", e.rolling}};
  for (const auto& [field, v] : all)
    if (!std::isfinite(v)) refuse(field, "is not finite");
  // Sums of squares and of spring energies; the dissipations are differences that round-off may make negative.
  for (const auto& [field, v] : {all[1], all[2], all[6], all[7]})
    if (v < 0) refuse(field, "is " + g(v) + " J, but a kinetic or stored energy is >= 0");
}

void counters(const Rve::State& s) {
  if (s.steps > kMaxCount) refuse("steps", "is " + std::to_string(s.steps) + ", more than 2^48");
  if (s.neighbour_builds > kMaxCount)
    refuse("neighbour_builds", "is " + std::to_string(s.neighbour_builds) + ", more than 2^48");
  // frame_step() re-bases at most once per step.
  if (s.rebases > s.steps)
    refuse("rebases", "is " + std::to_string(s.rebases) + ", more than the " + std::to_string(s.steps) + " steps");
  if (!std::isfinite(s.time) || s.time < 0) refuse("time", "is " + g(s.time) + " s, not a finite time >= 0");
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

void check_state_values(const Rve::State& s) {
  const Particles& p = s.particles;
  finite_vectors(p.x, "particles/x");
  finite_vectors(p.v, "particles/v");
  finite_vectors(p.omega, "particles/omega");
  finite_vectors(p.force, "particles/force");
  finite_vectors(p.torque, "particles/torque");
  finite_vectors(s.x_at_build, "x_at_build");
  positive_scalars(p.radius, "particles/radius", "m");
  positive_scalars(p.mass, "particles/mass", "kg");
  positive_scalars(p.inertia, "particles/inertia", "kg m^2");
  lattice(s.L, "L");
  lattice(s.L0, "L0");
  lattice(s.L_at_build, "L_at_build");
  if (!s.Q.allFinite()) refuse("Q", "is not finite");
  if (!s.Q0.allFinite()) refuse("Q0", "is not finite");
  for (std::size_t k = 0; k < s.history.size(); ++k)
    if (!s.history[k].force.allFinite()) refuse("history/force", "of entry " + std::to_string(k) + " is not finite");
  for (std::size_t k = 0; k < s.rolling.size(); ++k)
    if (!s.rolling[k].allFinite()) refuse("history/rolling", "of entry " + std::to_string(k) + " is not finite");
  energies(s.energy);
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
