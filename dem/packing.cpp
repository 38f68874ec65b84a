#include "dem/packing.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace talus::dem {
namespace {

// splitmix64: a tiny, fully specified generator, so a seed gives the same
// packing with every standard library.
struct SplitMix64 {
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
};

double wrap_coordinate(double c, double box) {
  c -= box * std::floor(c / box + 0.5);  // into [-box/2, box/2)
  if (c >= 0.5 * box) c -= box;
  return c;
}

Vec3 minimum_image(Vec3 d, double box) {
  for (int k = 0; k < 3; ++k) d[k] -= box * std::round(d[k] / box);
  return d;
}

// Periodic cubic cell grid over the box: lists of sphere indices per cell.
struct Grid {
  int n = 1;
  double box = 1.0;
  std::vector<std::vector<std::size_t>> cells;
  Grid(double box_, double cell_min) : box(box_) {
    n = std::max(1, static_cast<int>(std::floor(box / cell_min)));
    if (n < 3) n = 1;  // fewer than 3 cells per axis: one cell, all pairs
    cells.assign(static_cast<std::size_t>(n) * n * n, {});
  }
  int coord(double c) const {
    const int k = static_cast<int>(std::floor((c / box + 0.5) * n));
    return std::clamp(k, 0, n - 1);
  }
  std::size_t index(int a, int b, int c) const {
    auto m = [this](int k) { return ((k % n) + n) % n; };
    return (static_cast<std::size_t>(m(a)) * n + m(b)) * n + m(c);
  }
  void insert(const Vec3& x, std::size_t i) { cells[index(coord(x[0]), coord(x[1]), coord(x[2]))].push_back(i); }
  template <class F>
  void for_near(const Vec3& x, F&& f) const {
    if (n == 1) {
      for (std::size_t j : cells[0]) f(j);
      return;
    }
    const int a = coord(x[0]), b = coord(x[1]), c = coord(x[2]);
    for (int da = -1; da <= 1; ++da)
      for (int db = -1; db <= 1; ++db)
        for (int dc = -1; dc <= 1; ++dc)
          for (std::size_t j : cells[index(a + da, b + db, c + dc)]) f(j);
  }
};

}  // namespace

Packing fcc_packing(int cells, double box, double diameter, double density, double jitter, std::uint64_t seed) {
  if (cells < 1 || !(box > 0) || !(diameter > 0) || !(density > 0) || !(jitter >= 0))
    throw std::invalid_argument("fcc_packing: cells, box, diameter and density must be positive, jitter not negative");
  const double a = box / cells;  // unit cell edge
  if (diameter > a / std::numbers::sqrt2)
    throw std::invalid_argument("fcc_packing: diameter " + std::to_string(diameter) +
                                " m overlaps at FCC spacing " + std::to_string(a / std::numbers::sqrt2) + " m");
  // Two neighbours move towards each other by at most 2 sqrt(3) jitter.
  const double gap = a / std::numbers::sqrt2 - diameter;
  if (jitter > 0 && 2.0 * std::sqrt(3.0) * jitter >= gap)
    throw std::invalid_argument("fcc_packing: jitter " + std::to_string(jitter) + " m could close the gap of " +
                                std::to_string(gap) + " m between neighbours (use less than gap / (2 sqrt 3) = " +
                                std::to_string(gap / (2.0 * std::sqrt(3.0))) + " m)");
  SplitMix64 rng{seed};
  static constexpr double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  Packing p;
  p.lattice = Mat3::Identity() * box;
  for (int i = 0; i < cells; ++i)
    for (int j = 0; j < cells; ++j)
      for (int k = 0; k < cells; ++k)
        for (const auto& b : basis) {
          Vec3 x((i + b[0] + 0.25) * a - 0.5 * box, (j + b[1] + 0.25) * a - 0.5 * box,
                 (k + b[2] + 0.25) * a - 0.5 * box);
          if (jitter > 0)
            for (int c = 0; c < 3; ++c) x[c] = wrap_coordinate(x[c] + jitter * (2.0 * rng.uniform() - 1.0), box);
          p.particles.add(x, 0.5 * diameter, density);
        }
  return p;
}

Packing random_packing(std::size_t count, double box, double d_min, double d_max, double density,
                       std::uint64_t seed) {
  if (count == 0 || !(box > 0) || !(d_min > 0) || !(d_max >= d_min) || !(density > 0))
    throw std::invalid_argument("random_packing: need count > 0, box > 0, 0 < d_min <= d_max, density > 0");
  if (d_max >= box) throw std::invalid_argument("random_packing: d_max must be smaller than the box");
  SplitMix64 rng{seed};
  std::vector<double> r(count);
  for (auto& ri : r) ri = 0.5 * (d_min + (d_max - d_min) * rng.uniform());
  double solid = 0.0;
  for (double ri : r) solid += 4.0 / 3.0 * std::numbers::pi * ri * ri * ri;
  const double fraction = solid / (box * box * box);
  if (fraction > 0.55)
    throw std::invalid_argument("random_packing: solid fraction " + std::to_string(fraction) +
                                " is too dense to place without overlaps (limit 0.55)");
  // Largest first: random sequential addition, then relaxation of leftovers.
  std::vector<std::size_t> order(count);
  for (std::size_t i = 0; i < count; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return r[a] > r[b]; });

  std::vector<Vec3> x(count, Vec3::Zero());
  const double gap = 1e-9 * d_max;  // placed spheres stay this far apart (round-off margin)
  auto random_point = [&] {
    return Vec3((rng.uniform() - 0.5) * box, (rng.uniform() - 0.5) * box, (rng.uniform() - 0.5) * box);
  };
  {
    Grid grid(box, d_max + gap);
    for (std::size_t q = 0; q < count; ++q) {
      const std::size_t i = order[q];
      Vec3 best = random_point();
      double best_overlap = 1e300;
      for (int attempt = 0; attempt < 200; ++attempt) {
        const Vec3 c = attempt == 0 ? best : random_point();
        double overlap = 0.0;
        grid.for_near(c, [&](std::size_t j) {
          const double d = minimum_image(x[j] - c, box).norm();
          overlap += std::max(0.0, r[i] + r[j] + gap - d);
        });
        if (overlap < best_overlap) best_overlap = overlap, best = c;
        if (overlap == 0.0) break;
      }
      x[i] = best;
      grid.insert(x[i], i);
    }
  }
  // Relaxation: push overlapping pairs apart along their centre line.
  for (int sweep = 0;; ++sweep) {
    Grid grid(box, d_max + gap);
    for (std::size_t i = 0; i < count; ++i) grid.insert(x[i], i);
    bool any = false;
    for (std::size_t i = 0; i < count; ++i) {
      grid.for_near(x[i], [&](std::size_t j) {
        if (j <= i) return;
        Vec3 d = minimum_image(x[j] - x[i], box);
        const double dist = d.norm();
        if (r[i] + r[j] + gap - dist <= 0) return;  // apart by the gap: done
        const double overlap = r[i] + r[j] + 2 * gap - dist;  // push a little further (no ping-pong)
        any = true;
        const Vec3 n = dist > 0 ? Vec3(d / dist) : Vec3(1, 0, 0);
        x[i] -= 0.5 * overlap * n;
        x[j] += 0.5 * overlap * n;
      });
    }
    for (auto& xi : x)
      for (int k = 0; k < 3; ++k) xi[k] = wrap_coordinate(xi[k], box);
    if (!any) break;
    if (sweep > 5000)
      throw std::invalid_argument("random_packing: could not place " + std::to_string(count) +
                                  " spheres without overlap in a box of " + std::to_string(box) + " m");
  }
  Packing p;
  p.lattice = Mat3::Identity() * box;
  for (std::size_t i = 0; i < count; ++i) p.particles.add(x[i], r[i], density);
  return p;
}

}  // namespace talus::dem
