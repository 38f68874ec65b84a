#include "mpm/point_generation.hpp"

#include <algorithm>
#include <cmath>

namespace talus::mpm {

bool inside_polygon(const std::vector<double>& v, double x, double y) {
  const std::size_t n = v.size() / 2;
  bool in = false;
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const double xi = v[2 * i], yi = v[2 * i + 1], xj = v[2 * j], yj = v[2 * j + 1];
    if ((yi > y) != (yj > y) && x < (xj - xi) * (y - yi) / (yj - yi) + xi) in = !in;
  }
  return in;
}

namespace {
// Twice the signed area of triangle (a, b, c): > 0 when counter-clockwise.
double orient(const double* a, const double* b, const double* c) {
  return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

bool on_segment(const double* a, const double* b, const double* p) {
  return std::min(a[0], b[0]) <= p[0] && p[0] <= std::max(a[0], b[0]) && std::min(a[1], b[1]) <= p[1] &&
         p[1] <= std::max(a[1], b[1]);
}

// Closed segments ab and cd share a point (crossing, touching or overlapping).
bool segments_meet(const double* a, const double* b, const double* c, const double* d) {
  const double o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0))) return true;
  return (o1 == 0 && on_segment(a, b, c)) || (o2 == 0 && on_segment(a, b, d)) || (o3 == 0 && on_segment(c, d, a)) ||
         (o4 == 0 && on_segment(c, d, b));
}
}  // namespace

std::string polygon_defect(const std::vector<double>& v) {
  const std::size_t n = v.size() / 2;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = (i + 1) % n;
    if (v[2 * i] == v[2 * j] && v[2 * i + 1] == v[2 * j + 1])
      return "vertices " + std::to_string(i) + " and " + std::to_string(j) + " coincide";
  }
  // Edge i runs from vertex i to vertex i+1. Non-adjacent edges must not meet; an edge
  // folding back onto its neighbour puts a vertex on a non-adjacent edge, so it is met here too.
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = i + 2; k < n; ++k) {
      if (i == 0 && k == n - 1) continue;  // adjacent through vertex 0
      if (segments_meet(&v[2 * i], &v[2 * ((i + 1) % n)], &v[2 * k], &v[2 * ((k + 1) % n)]))
        return "edges " + std::to_string(i) + " and " + std::to_string(k) + " cross or touch (not a simple polygon)";
    }
  double twice_area = 0, extent = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = (i + 1) % n;
    twice_area += v[2 * i] * v[2 * j + 1] - v[2 * j] * v[2 * i + 1];
    extent = std::max({extent, std::fabs(v[2 * i] - v[0]), std::fabs(v[2 * i + 1] - v[1])});
  }
  // Relative to the square of its extent, so the test does not depend on the unit of length.
  if (!(std::fabs(twice_area) > 1e-12 * extent * extent)) return "it has zero area (collinear vertices)";
  return "";
}

template <int D>
std::vector<Eigen::Matrix<double, D, 1>> lattice_points(
    const Grid<D>& grid, const Eigen::Matrix<double, D, 1>& lo, const Eigen::Matrix<double, D, 1>& hi, int ppc,
    const std::function<bool(const Eigen::Matrix<double, D, 1>&)>& inside) {
  using Vec = Eigen::Matrix<double, D, 1>;
  // Sub-cell index range per direction covering [lo, hi].
  std::array<long, D> a{}, b{};
  Vec step;
  for (int d = 0; d < D; ++d) {
    step[d] = grid.spacing()[d] / ppc;
    a[d] = std::max(0L, long(std::floor((lo[d] - grid.origin()[d]) / step[d])));
    b[d] = std::min(long(grid.cells()[d]) * ppc, long(std::ceil((hi[d] - grid.origin()[d]) / step[d])));
  }
  std::vector<Vec> out;
  std::array<long, D> k = a;
  for (int d = 0; d < D; ++d)
    if (a[d] >= b[d]) return out;
  while (true) {
    Vec x;
    for (int d = 0; d < D; ++d) x[d] = grid.origin()[d] + (double(k[d]) + 0.5) * step[d];
    bool in_box = true;
    for (int d = 0; d < D; ++d) in_box = in_box && x[d] > lo[d] && x[d] < hi[d];
    if (in_box && inside(x)) out.push_back(x);
    int d = 0;
    while (d < D && ++k[d] == b[d]) { k[d] = a[d]; ++d; }
    if (d == D) break;
  }
  return out;
}

template std::vector<Eigen::Matrix<double, 2, 1>> lattice_points<2>(
    const Grid<2>&, const Eigen::Matrix<double, 2, 1>&, const Eigen::Matrix<double, 2, 1>&, int,
    const std::function<bool(const Eigen::Matrix<double, 2, 1>&)>&);
template std::vector<Eigen::Matrix<double, 3, 1>> lattice_points<3>(
    const Grid<3>&, const Eigen::Matrix<double, 3, 1>&, const Eigen::Matrix<double, 3, 1>&, int,
    const std::function<bool(const Eigen::Matrix<double, 3, 1>&)>&);

}  // namespace talus::mpm
