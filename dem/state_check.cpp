#include "dem/state_check.hpp"

#include "dem/rve_state_fields.hpp"

#include "dem/contact/contact_model.hpp"
#include "dem/lattice.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <variant>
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

// One bound of check_state_rates(): the largest |a_i| w_i(dt) over the particles,
// a travel in one step (m), against `factor` x the high-rate guard's flow_step_limit r_min.
struct RateBound {
  const char* field;
  std::vector<Vec3> Particles::*value;
  double factor;
  const char* what;
  double (*weight)(const Particles& p, std::size_t i, double dt);
};

// The factors are those of check_state_rates()'s comment in state_check.hpp.
constexpr RateBound rate_bounds[] = {
    {"particles/v", &Particles::v, 1.0, "(the peculiar velocity c) moves it",
     [](const Particles&, std::size_t, double dt) { return dt; }},
    {"particles/force", &Particles::force, 2.0, "kicks it by",
     [](const Particles& p, std::size_t i, double dt) { return 0.5 * dt * dt / p.mass[i]; }},
    {"particles/omega", &Particles::omega, 4.0, "turns its surface by",
     [](const Particles& p, std::size_t i, double dt) { return p.radius[i] * dt; }},
    {"particles/torque", &Particles::torque, 8.0, "kicks its surface by",
     [](const Particles& p, std::size_t i, double dt) { return 0.5 * dt * dt * p.radius[i] / p.inertia[i]; }},
};

void check_rate(const RateBound& b, const Particles& p, double limit, double dt) {
  const std::vector<Vec3>& a = p.*b.value;
  double travel = 0.0;
  std::size_t at = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (const double v = a[i].norm() * b.weight(p, i, dt); v > travel) travel = v, at = i;
  if (travel <= b.factor * limit) return;
  refuse(b.field, "of particle " + std::to_string(at) + " " + b.what + " " + g(travel) + " m in one step of " + g(dt) +
                      " s, more than the " + g(b.factor * limit) +
                      " m the run's high-rate guard allows (the file is corrupt or was edited)");
}

// ---- springs (check_state_springs) ----

// Round-off of one cap (a product and a square root): far below any edit worth making.
constexpr double kCapRoundOff = 1e-9;
// Round-off of a branch vector through the image, relative to the box (coordinates within it).
constexpr double kOverlapRoundOff = 1e-12;

// The laws' coefficients the bounds need, out of the variant slots.
struct SpringLaws {
  const contact::ContactModel model;
  double mu = 0.0, gamma_t = 0.0, gamma_n = 0.0, mu_r = 0.0;
  bool tangential = false, rolling = false;
  explicit SpringLaws(const ContactParams& c) : model(contact::contact_model(c)) {
    if (const auto* t = std::get_if<contact::HistoryTangential>(&model.tangential))
      tangential = true, mu = t->friction, gamma_t = t->gamma_t;
    if (const auto* d = std::get_if<contact::NormalDashpot>(&model.dashpot)) gamma_n = d->gamma_n;
    if (const auto* r = std::get_if<contact::RollingSpring>(&model.rolling)) rolling = true, mu_r = r->mu_r;
  }
  double elastic(double delta) const {
    return delta > 0 ? std::visit([delta](const auto& n) { return n.force(delta); }, model.normal) : 0.0;
  }
};

// The branch vector from i to j through the nearest image (the one a touching pair
// touches through: the box is at least 2 r_c along every axis), computed as the pair loop does.
Vec3 nearest_branch(const Vec3& xi, const Vec3& xj, const Mat3& Lr) {
  Vec3 d = xj - xi;
  Image base;
  for (int a = 2; a >= 0; --a) {
    base[a] = -static_cast<int>(std::lround(d[a] / Lr(a, a)));
    d += base[a] * Lr.col(a);
  }
  Vec3 best = d;
  for (int a = -1; a <= 1; ++a)
    for (int b = -1; b <= 1; ++b)
      for (int c = -1; c <= 1; ++c) {
        const Vec3 l = xj + image_shift(Lr, base + Image(a, b, c)) - xi;
        if (l.squaredNorm() < best.squaredNorm()) best = l;
      }
  return best;
}

// The largest relative speed of the pair's contact points at the force evaluation
// (m/s): the stored speeds less the half kick after it, the mean flow across |l|,
// x 2 for the drag and SLLOD terms of that kick (each at most the speed itself). A spin moves
// a sphere's surface tangentially only, so the normal speed (`spins` false) leaves it out.
double contact_speed(const Particles& p, std::size_t i, std::size_t j, double dist, double dt, double flow_rate,
                     bool spins) {
  double v = flow_rate * dist;
  for (const std::size_t k : {i, j}) {
    v += p.v[k].norm() + 0.5 * dt * p.force[k].norm() / p.mass[k];
    if (spins) v += p.radius[k] * (p.omega[k].norm() + 0.5 * dt * p.torque[k].norm() / p.inertia[k]);
  }
  return 2.0 * v;
}

struct SpringCheck {
  const Rve::State& s;
  const SpringLaws& laws;
  double dt, flow_rate, slack;
  Mat3 Lr;

  void operator()(std::size_t k) const {
    const Particles& p = s.particles;
    const TangentialHistory& h = s.history[k];
    const Vec3 l = nearest_branch(p.x[h.i], p.x[h.j], Lr);
    const double dist = l.norm(), delta = p.radius[h.i] + p.radius[h.j] - dist;
    const double speed = contact_speed(p, h.i, h.j, dist, dt, flow_rate, true);
    // An approach closing r_i + r_j in one step passes the spheres through each other (the
    // overlap guard stops at 0.5 r_min): the bound when the flow rate is not known.
    const double approach =
        std::min(contact_speed(p, h.i, h.j, dist, dt, flow_rate, false), (p.radius[h.i] + p.radius[h.j]) / dt);
    const bool touching = delta + slack > 0;
    const double fn = laws.elastic(delta + slack) + (touching && laws.gamma_n > 0 ? laws.gamma_n * approach : 0.0);
    const std::string entry = "entry " + std::to_string(k) + " (pair " + std::to_string(h.i) + ", " +
                              std::to_string(h.j) + ")";
    const double ft = h.force.norm();
    if (!laws.tangential && ft > 0)
      refuse("history", entry + " holds a tangential spring of " + g(ft) +
                            " N, but contact.tangential = none keeps none (the file is corrupt or was edited)");
    const double dashpot_t = laws.gamma_t > 0 ? laws.gamma_t * speed : 0.0;  // the sticking spring's excess
    const double cap_t = touching ? laws.mu * fn * (1 + kCapRoundOff) + dashpot_t : 0.0;
    if (ft > cap_t)
      refuse("history", entry + " holds |f_t| = " + g(ft) + " N, " + bound_text(touching, delta, cap_t, "mu f_n", "N"));
    if (!laws.rolling || s.rolling.size() != s.history.size()) return;  // restore() names a count mismatch
    const double mr = s.rolling[k].norm();
    const double cap_r = touching ? laws.mu_r * contact::rolling_radius(p.radius[h.i], p.radius[h.j]) * fn *
                                        (1 + kCapRoundOff)
                                  : 0.0;
    if (mr > cap_r)
      refuse("history/rolling", entry + " holds |M_r| = " + g(mr) + " N m, " +
                                    bound_text(touching, delta, cap_r, "mu_r R_r f_n", "N m"));
  }

  std::string bound_text(bool touching, double delta, double cap, const char* what, const char* unit) const {
    if (!touching)
      return "but the pair does not touch at the stored positions (gap " + g(-delta) +
             " m) and the contact law releases a spring as its contact opens (the file is corrupt or was edited)";
    const bool damped = laws.gamma_n > 0 || laws.gamma_t > 0;
    return "more than the " + std::string(what) + " = " + g(cap) + " " + unit + " the contact law allows at the overlap " +
           g(delta) + " m of the stored positions" + (damped ? " (with the dashpots' largest share)" : "") +
           " (the file is corrupt or was edited)";
  }
};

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
  const double limit = Rve::flow_step_limit * *std::min_element(p.radius.begin(), p.radius.end());
  // Call after check_state_values (a NaN compares false and would slip through here).
  for (const RateBound& b : rate_bounds) check_rate(b, p, limit, dt);
}

void check_state_springs(const Rve::State& s, const RveParams& params, double dt, double flow_rate) {
  const Particles& p = s.particles;
  const std::size_t n = p.size();
  if (n == 0 || !(dt > 0) || p.x.size() != n || p.v.size() != n || p.omega.size() != n || p.force.size() != n ||
      p.torque.size() != n || p.mass.size() != n || p.inertia.size() != n)
    return;  // Rve::restore() names the mismatch
  const SpringLaws laws(params.contact);
  // The imaging lattice of the pair loop: L reduced as at the last neighbour build.
  const Mat3 Lr = reduced_lattice(s.L, reduction_of(s.L_at_build));
  const SpringCheck check{s, laws, dt, flow_rate, kOverlapRoundOff * Lr.cwiseAbs().maxCoeff(), Lr};
  for (std::size_t k = 0; k < s.history.size(); ++k)
    if (s.history[k].i < s.history[k].j && s.history[k].j < n) check(k);  // other pairs: restore() names them
}

}  // namespace talus::dem
