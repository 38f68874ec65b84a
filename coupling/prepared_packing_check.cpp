#include "coupling/prepared_packing_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "coupling/rve_preparation.hpp"
#include "dem/state_check.hpp"
#include "scene/number_text.hpp"

namespace talus::coupling {
namespace {

using scene::exact_number_text;

// Values a packing derives by a fixed formula from the same doubles agree to a
// few ulps; 1e-12 is far above that round-off and far below any edit worth making.
constexpr double kRoundOff = 1e-12;
// The modulus probe rerun from the stored state is the same computation as the
// preparation's (bitwise on one build); 1e-6 leaves room for another build's
// floating-point contraction over the probe's ~10^3 steps.
constexpr double kProbe = 1e-6;

bool agree(double a, double b, double rel) { return std::abs(a - b) <= rel * std::max(std::abs(a), std::abs(b)); }

std::optional<std::string> recorded(const PreparedPacking& p, const std::string& key) {
  for (const auto& [path, text] : p.keys)
    if (path == key) return text;
  return std::nullopt;
}

std::optional<double> recorded_number(const PreparedPacking& p, const std::string& key) {
  const auto text = recorded(p, key);
  if (!text) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text->c_str(), &end);
  if (end == text->c_str() || *end != '\0') throw std::runtime_error("recorded key " + key + " = " + *text + " is not a number");
  return v;
}

std::string stored_vs(const char* dataset, double stored, const std::string& recomputed) {
  return std::string("dataset 'measured/") + dataset + "' holds " + exact_number_text(stored) + ", but " + recomputed;
}

// Particles against the recorded packing keys: count, diameters, density (mass and inertia of a solid sphere).
std::string particles_disagreement(const PreparedPacking& p) {
  const dem::Particles& s = p.state.particles;
  const auto type = recorded(p, "packing.type");
  double d_min = 0, d_max = std::numeric_limits<double>::infinity();
  std::optional<double> count;
  if (type == "\"random\"") {
    d_min = recorded_number(p, "packing.diameter_min").value_or(d_min);
    d_max = recorded_number(p, "packing.diameter_max").value_or(d_max);
    count = recorded_number(p, "packing.count");
  } else if (type == "\"fcc\"") {
    if (const auto d = recorded_number(p, "packing.diameter")) d_min = d_max = *d;
    if (const auto c = recorded_number(p, "packing.cells")) count = 4.0 * *c * *c * *c;
  }
  if (count && static_cast<double>(s.size()) != *count)
    return "group 'rve' holds " + std::to_string(s.size()) + " particles, but the packing keys it records make " +
           exact_number_text(*count);
  const auto density = recorded_number(p, "material.density");
  for (std::size_t i = 0; i < s.size(); ++i)
    if (const double d = 2.0 * s.radius[i]; d < d_min * (1 - kRoundOff) || d > d_max * (1 + kRoundOff))
      return "particle " + std::to_string(i) + " has the diameter " + exact_number_text(d) +
             " m, outside the recorded packing.diameter range [" + exact_number_text(d_min) + ", " +
             exact_number_text(d_max) + "] m";
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double r = s.radius[i];
    const double sphere = 4.0 / 3.0 * std::numbers::pi * r * r * r;
    if (density && !agree(s.mass[i], *density * sphere, kRoundOff))
      return "particle " + std::to_string(i) + " has the mass " + exact_number_text(s.mass[i]) +
             " kg, but the recorded material.density = " + exact_number_text(*density) + " kg/m3 gives its sphere " +
             exact_number_text(*density * sphere) + " kg";
    if (!agree(s.inertia[i], 0.4 * s.mass[i] * r * r, kRoundOff))
      return "particle " + std::to_string(i) + " has the moment of inertia " + exact_number_text(s.inertia[i]) +
             " kg m2, not the 2/5 m r^2 = " + exact_number_text(0.4 * s.mass[i] * r * r) + " kg m2 of its sphere";
  }
  if (density && !agree(p.solid_density, *density, kRoundOff))
    return stored_vs("solid_density", p.solid_density,
                     "the recorded material.density is " + exact_number_text(*density) + " kg/m3");
  return "";
}

// Measured values against the stored particles and lattice.
std::string measured_disagreement(const PreparedPacking& p) {
  dem::Rve rve = dem::Rve::restore(p.params, p.state);
  double mass = 0, solid = 0;
  for (std::size_t i = 0; i < p.state.particles.size(); ++i) {
    const double r = p.state.particles.radius[i];
    mass += p.state.particles.mass[i], solid += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  }
  if (!agree(p.solid_density, mass / solid, kRoundOff))
    return stored_vs("solid_density", p.solid_density,
                     "the stored spheres have " + exact_number_text(mass / solid) + " kg/m3 (their mass / their volume)");
  if (!agree(p.porosity, rve.porosity(), kRoundOff))
    return stored_vs("porosity", p.porosity,
                     "the stored spheres fill the stored lattice to a porosity of " + exact_number_text(rve.porosity()));
  // The preparation ends once the window's mean pressure is within the tolerance of p0.
  const auto p0 = recorded_number(p, "preparation.pressure");
  const double tolerance = recorded_number(p, "preparation.pressure_tolerance").value_or(0.02);
  if (p0 && !(std::abs(p.pressure - *p0) <= tolerance * *p0 * (1 + kRoundOff)))
    return stored_vs("pressure", p.pressure,
                     "the preparation ends within preparation.pressure_tolerance = " + exact_number_text(tolerance) +
                         " of the recorded preparation.pressure = " + exact_number_text(*p0) + " Pa");
  // The stress of the stored state: a static packing (unbalanced ratio below its tolerance)
  // stays within that pressure tolerance of the window mean stored (measured: 1.6e-5 on 100 spheres).
  const dem::StressAverage now = rve.measure(dem::Mat3::Zero());
  const double p_now = -(now.contact + now.reynolds).trace() / 3.0;
  if (!(std::abs(p_now - p.pressure) <= tolerance * p.pressure))
    return stored_vs("pressure", p.pressure,
                     "the stored contacts carry " + exact_number_text(p_now) + " Pa (more than preparation."
                     "pressure_tolerance = " + exact_number_text(tolerance) + " apart)");
  if (const auto strain = recorded_number(p, "preparation.probe_strain")) {
    const double M = measure_constrained_modulus(rve, p.dt, *strain);
    if (!agree(p.constrained_modulus, M, kProbe))
      return stored_vs("constrained_modulus", p.constrained_modulus,
                       "the modulus probe (preparation.probe_strain = " + exact_number_text(*strain) +
                           ", measured/dt) on the stored state measures " + exact_number_text(M) + " Pa");
  }
  return "";
}

}  // namespace

std::string prepared_packing_disagreement(const PreparedPacking& packing) {
  try {
    if (std::string d = particles_disagreement(packing); !d.empty()) return d;
    // The springs against the run's laws it was relaxed with (the servo's rate is not stored).
    dem::check_state_springs(packing.state, packing.params, packing.dt, std::numeric_limits<double>::infinity());
    return measured_disagreement(packing);
  } catch (const std::exception& e) {
    return e.what();
  }
}

}  // namespace talus::coupling
