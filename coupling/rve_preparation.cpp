#include "coupling/rve_preparation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

namespace talus::coupling {

using dem::Mat3;
using dem::Rve;
using dem::StressAverage;

namespace {

// Time unit of the preparation: half a period of the stiffest contact mode of
// the lightest pair, t_c = π/ω = (π/2) × the critical step 2/ω.
double contact_time(const Rve& rve) { return 0.5 * std::numbers::pi * rve.critical_time_step(); }

constexpr double kChunk = 0.5;      // contact times per advance() call: the servo updates this often
constexpr int kWindowChunks = 20;   // chunks per convergence window (10 contact times)
constexpr double kProgressSeconds = 1.0;  // wall time between progress lines
// Servo gain: the fraction of the pressure error the servo corrects per contact
// time (relaxation in 5 t_c or slower, about a wave's crossing of a 5-diameter
// box). Measured on 100 spheres: 0.1 and 0.2 give the same porosity to 1e-3.
constexpr double kGain = 0.2;
// Closing-speed cap: the box side changes by at most this × d̄ per contact time.
constexpr double kMaxClosing = 0.01;
// Compaction ends at this × the unbalanced-ratio tolerance (and p at p0).
constexpr double kCompactionBalance = 10.0;

double pressure_of(const StressAverage& a) { return -(a.contact.trace() + a.reynolds.trace()) / 3.0; }

// 2 Σr³ / Σr²: the diameter a contact sees on average (contacts go as a sphere's surface), m.
double contact_diameter(const Rve& rve) {
  double r2 = 0.0, r3 = 0.0;
  for (double r : rve.particles().radius) r2 += r * r, r3 += r * r * r;
  return 2.0 * r3 / r2;
}

double mean_diameter(const Rve& rve) {
  double sum = 0.0;
  for (double r : rve.particles().radius) sum += 2.0 * r;
  return sum / static_cast<double>(rve.particles().size());
}

double solid_density(const dem::Particles& p) {
  double m = 0.0, v = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    m += p.mass[i], v += 4.0 / 3.0 * std::numbers::pi * p.radius[i] * p.radius[i] * p.radius[i];
  return m / v;
}

int steps_of(double duration, double dt) { return std::max(1, static_cast<int>(std::lround(duration / dt))); }

// Isotropic servo: ∇v = ε̇ I with ε̇ = gain (p − p0) / (S t_c), S = dp/dε the
// affine (upper-bound) stiffness of the current contacts, Σ_c k l² / (3V) with
// N_c contacts of the mean force f̄ = 3 V p_c / (N_c l̄) and stiffness k(f̄)
// (linear k_n; Hertz 1.5 k_n^(2/3) f̄^(1/3)). So the pressure error relaxes in
// t_c / gain or slower once jammed. Until then the affine S overrates the
// stiffness of a packing that can still rearrange, so it is scaled by p/p0.
// |ε̇| is capped by the compaction inertial number, ε̇ d̄ √(ρ_s/p0) ≤ I_max, and
// so that the box closes at most kMaxClosing d̄ per contact time (a loose
// packing has S = 0 and goes at the cap).
struct Servo {
  double p0 = 0.0, t_c = 0.0, d_mean = 0.0, l_contact = 0.0;
  bool hertz = true;
  double kn = 0.0;
  double inertial_rate = 0.0;  // I_max / (d̄ √(ρ_s/p0)), 1/s

  double rate(const Rve& rve, const StressAverage& a) const {
    const double V = rve.volume();
    const double cap = std::min(inertial_rate, kMaxClosing * d_mean / (std::cbrt(V) * t_c));
    const double p = pressure_of(a), p_contact = -a.contact.trace() / 3.0;
    const double n_c = static_cast<double>(a.contacts);
    double stiffness = 0.0;
    if (n_c > 0 && p_contact > 0) {
      const double f = 3.0 * V * p_contact / (n_c * l_contact);
      const double k = hertz ? 1.5 * std::cbrt(kn * kn * f) : kn;
      stiffness = n_c * k * l_contact * l_contact / (3.0 * V) * std::clamp(p / p0, 0.0, 1.0);
    }
    if (!(stiffness > 0)) return p < p0 ? -cap : cap;
    return std::clamp(kGain * (p - p0) / (stiffness * t_c), -cap, cap);
  }
};

// One servo-controlled stage: advances `rve` a window at a time until the
// window's mean pressure is within tolerance of p0 and the last step's
// unbalanced ratio below its tolerance, or throws past the time budget.
PreparationStatus run_stage(Rve& rve, const Servo& servo, const PreparationSettings& s, double dt,
                            const std::string& phase, double ratio_tolerance,
                            const std::function<void(const std::string&)>& progress) {
  const int chunk = steps_of(kChunk * servo.t_c, dt);
  PreparationStatus st;
  st.phase = phase;
  double rate = 0.0;
  auto last_line = std::chrono::steady_clock::now();
  for (;;) {
    double p_sum = 0.0;
    StressAverage last;
    for (int c = 0; c < kWindowChunks; ++c) {
      last = rve.advance(rate * Mat3::Identity(), dt, chunk);
      p_sum += pressure_of(last);
      rate = servo.rate(rve, last);
    }
    st.time = rve.time();
    st.pressure = p_sum / kWindowChunks;
    st.unbalanced_ratio = unbalanced_ratio(rve, last.contact);
    st.porosity = rve.porosity();
    st.coordination = rve.coordination();
    st.strain_rate = rate;
    const bool done = std::abs(st.pressure - s.pressure) <= s.pressure_tolerance * s.pressure &&
                      st.unbalanced_ratio < ratio_tolerance;
    const auto now = std::chrono::steady_clock::now();
    if (progress && (done || std::chrono::duration<double>(now - last_line).count() >= kProgressSeconds)) {
      progress(st.text(s.pressure));
      last_line = now;
    }
    if (done) return st;
    if (rve.time() >= s.max_time) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "%.4g s", s.max_time);
      throw PreparationError("preparation.max_time",
                             "the preparation did not converge within preparation.max_time = " + std::string(buf) +
                                 " of DEM time; reached " + st.text(s.pressure),
                             st);
    }
  }
}

// M = Δσ_zz / Δε_zz of a copy strained uniaxially (lateral strain zero) by
// −strain over 50 t_c, then held 20 t_c; σ_zz averaged over 10 t_c before and
// after, Δε_zz = ln(Lzz/Lzz0). The copy is discarded.
double constrained_modulus(const Rve& relaxed, double dt, double strain, double t_c) {
  Rve probe = Rve::restore(relaxed.params(), relaxed.state());
  auto zz = [](const StressAverage& a) { return a.contact(2, 2) + a.reynolds(2, 2); };
  const double before = zz(probe.advance(Mat3::Zero(), dt, steps_of(10 * t_c, dt)));
  const double lzz0 = probe.lattice()(2, 2);
  const int ramp = steps_of(50 * t_c, dt);
  Mat3 G = Mat3::Zero();
  G(2, 2) = -strain / (ramp * dt);
  probe.advance(G, dt, ramp);
  probe.advance(Mat3::Zero(), dt, steps_of(20 * t_c, dt));
  const double after = zz(probe.advance(Mat3::Zero(), dt, steps_of(10 * t_c, dt)));
  return (after - before) / std::log(probe.lattice()(2, 2) / lzz0);
}

// The relaxed state as the start of a run: its own clock and reference lattice.
dem::Rve::State run_start(const Rve& rve) {
  dem::Rve::State s = rve.state();
  s.L0 = s.L;
  s.basis = dem::IMat3::Identity();
  s.rebases = 0;
  s.time = 0.0;
  s.steps = 0;
  return s;
}

}  // namespace

std::string PreparationStatus::text(double p0) const {
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "%s t = %.4g s  p/p0 = %.4f  unbalanced = %.3g  porosity = %.4f  Z = %.3f  strain rate %.3g 1/s",
                phase.c_str(), time, pressure / p0, unbalanced_ratio, porosity, coordination, strain_rate);
  return buf;
}

double unbalanced_ratio(const Rve& rve, const Mat3& contact_stress) {
  const auto& f = rve.particles().force;
  const double contacts = static_cast<double>(rve.contact_count());
  const double normal_sum = -rve.volume() * contact_stress.trace() / contact_diameter(rve);  // Σ_c f_n
  if (contacts == 0 || !(normal_sum > 0)) return std::numeric_limits<double>::infinity();
  double net = 0.0;
  for (const auto& fi : f) net += fi.norm();
  return (net / static_cast<double>(f.size())) / (normal_sum / contacts);
}

double measure_constrained_modulus(const Rve& relaxed, double dt, double probe_strain) {
  // The contact time depends on the parameters and masses only (not on the state), so it is the preparation's.
  return constrained_modulus(relaxed, dt, probe_strain, contact_time(relaxed));
}

double preparation_time_step(const dem::Packing& loose, const dem::RveParams& run_params,
                             const PreparationSettings& settings) {
  const Rve rve(run_params, loose.particles, loose.lattice);
  const double critical = rve.critical_time_step();
  const double dt = settings.dt > 0 ? settings.dt : settings.dt_fraction * critical;
  char buf[240];
  if (dt > critical) {
    std::snprintf(buf, sizeof buf, "%.4g s exceeds the packing's critical step %.4g s (use at most that)", dt,
                  critical);
    throw PreparationError("preparation.dt", buf, {});
  }
  const double m_min = *std::min_element(loose.particles.mass.begin(), loose.particles.mass.end());
  if (run_params.damping * dt > m_min) {
    std::snprintf(buf, sizeof buf,
                  "%.4g N s/m overshoots in one DEM step of %.4g s on the lightest sphere (%.4g kg): c dt / m = %.3g "
                  "> 1; use at most %.4g (damping time m/c of a few contact times, e.g. %.4g)",
                  run_params.damping, dt, m_min, run_params.damping * dt / m_min, m_min / dt,
                  m_min / (4.0 * contact_time(rve)));
    throw PreparationError("damping.coefficient", buf, {});
  }
  return dt;
}

PreparedPacking prepare_packing(dem::Packing loose, const dem::RveParams& run_params,
                                const PreparationSettings& settings,
                                const std::function<void(const std::string&)>& progress) {
  const double dt = preparation_time_step(loose, run_params, settings);
  dem::RveParams compaction = run_params;
  compaction.contact.friction = settings.friction;
  Rve rve(compaction, std::move(loose.particles), loose.lattice);
  Servo servo{.p0 = settings.pressure, .t_c = contact_time(rve), .d_mean = mean_diameter(rve),
              .l_contact = contact_diameter(rve),
              .hertz = dem::contact::hertz_normal(dem::contact::contact_model(run_params.contact)),
              .kn = run_params.contact.kn,
              .inertial_rate = settings.inertial_number /
                               (mean_diameter(rve) * std::sqrt(solid_density(rve.particles()) / settings.pressure))};
  // Compaction sets the structure; balance is the relaxation's job (friction only stabilises it).
  run_stage(rve, servo, settings, dt, "compaction", kCompactionBalance * settings.unbalanced_ratio, progress);
  rve = Rve::restore(run_params, rve.state());
  const PreparationStatus end = run_stage(rve, servo, settings, dt, "relaxation", settings.unbalanced_ratio, progress);

  PreparedPacking out;
  out.params = run_params;
  out.state = run_start(rve);
  out.solid_density = solid_density(out.state.particles);
  out.pressure = end.pressure;
  out.porosity = end.porosity;
  out.coordination = end.coordination;
  out.unbalanced_ratio = end.unbalanced_ratio;
  // Probed on the state as stored (its own clock, L0 and basis), so a read of the file
  // re-measures the same value (prepared_packing_check.cpp); the live relaxed Rve differs from it.
  out.constrained_modulus = measure_constrained_modulus(Rve::restore(run_params, out.state), dt, settings.probe_strain);
  out.dt = dt;
  return out;
}

}  // namespace talus::coupling
