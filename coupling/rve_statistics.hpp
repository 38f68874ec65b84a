// What the RVEs of one material on one rank spent and reached during a run, for
// summary.json: particle-steps, seconds inside the RVEs, and the distribution of
// the inertial number (log-spaced histogram: ranks add theirs, percentiles follow).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

namespace talus::coupling {

// The inertial number past which an RVE is not quasi-static (design.md "Time scaling"):
// the summary's warning and a stopped point's cause both judge by it.
inline constexpr double kQuasiStaticInertialNumber = 1e-2;

struct RveStatistics {
  // Bins of 0.1 decade from 1e-8 to 1e2; values below land in the first, above in the last.
  static constexpr int kBins = 100;
  static constexpr double kLowest = 1e-8;

  double particle_steps = 0.0;
  double seconds = 0.0;              // wall time inside Rve::advance, s
  double search_seconds = 0.0;       // of which in neighbour-list builds, s
  std::uint64_t updates = 0;         // point updates
  std::uint64_t resets = 0;          // thin-box resets of RVEs (materials[].rve.thin_box = reset)
  std::uint64_t slept_updates = 0;   // of the updates, those of a sleeping point (materials[].rve.sleep): no DEM
  std::uint64_t sleeps = 0;          // times a point fell asleep
  double particle_steps_saved = 0.0; // particle-steps its sleeping updates did not step
  std::uint64_t without_pressure = 0;  // updates of an RVE below 1 % of p0 under shear (I undefined: a granular gas)
  double largest_inertial_number = 0.0;  // I_RVE (time_scale included), over updates with a pressure
  double largest_physical = 0.0;         // I_phys = I_RVE / time_scale, the flow's own
  using Histogram = std::array<double, kBins>;
  Histogram histogram{};           // of I_RVE: counts (double: summed across ranks with MPI_DOUBLE)
  Histogram physical_histogram{};  // of I_phys

  // I_RVE of one update (NaN: no pressure to define it) and the time scale that multiplied it.
  void add_inertial_number(double I, double time_scale = 1.0) { add(binned(I, time_scale)); }
  // The same in two steps, so that one update's bins (two log10) serve several statistics.
  struct Binned {
    double I = 0.0, physical = 0.0;
    std::size_t bin = 0, physical_bin = 0;
  };
  static Binned binned(double I, double time_scale) {
    if (!std::isfinite(I)) return {I, I, 0, 0};
    return {I, I / time_scale, bin(I), bin(I / time_scale)};
  }
  void add(const Binned& b) {
    if (!std::isfinite(b.I)) {
      ++without_pressure;
      return;
    }
    largest_inertial_number = std::max(largest_inertial_number, b.I);
    largest_physical = std::max(largest_physical, b.physical);
    histogram[b.bin] += 1.0;
    physical_histogram[b.physical_bin] += 1.0;
  }
  static std::size_t bin(double I) {
    const int b = I > kLowest ? static_cast<int>(std::floor(10.0 * std::log10(I / kLowest))) : 0;
    return static_cast<std::size_t>(std::clamp(b, 0, kBins - 1));
  }
  // Upper edge of the bin holding quantile q in (0, 1] of the values added (0 if none):
  // at most 0.1 decade (26 %) above the exact quantile.
  static double quantile(const Histogram& h, double q, double largest) {
    double total = 0.0;
    for (double c : h) total += c;
    if (total == 0) return 0.0;
    double seen = 0.0;
    for (int b = 0; b < kBins; ++b) {
      seen += h[static_cast<std::size_t>(b)];
      if (seen >= q * total) return kLowest * std::pow(10.0, 0.1 * (b + 1));
    }
    return largest;
  }
  double quantile(double q) const { return quantile(histogram, q, largest_inertial_number); }
};

}  // namespace talus::coupling
