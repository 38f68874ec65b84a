#include "mpm/point_generation.hpp"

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
