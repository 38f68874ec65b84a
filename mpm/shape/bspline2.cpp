#include "mpm/shape/bspline2.hpp"

#include <cmath>

namespace talus::mpm {

// Node i weighs N(xi - i) with N(r) = 3/4 - r^2 (|r| <= 1/2), (3/2 - |r|)^2 / 2
// (1/2 <= |r| <= 3/2), 0 beyond. The three nodes are the nearest one and its neighbours.
void QuadraticBSpline::weights(double xi, double, int& first, double* w, double* dw) const {
  first = int(std::floor(xi - 0.5));
  const double f = xi - first;  // in [0.5, 1.5)
  const double a = 1.5 - f, b = f - 1.0, c = f - 0.5;
  w[0] = 0.5 * a * a;
  w[1] = 0.75 - b * b;
  w[2] = 0.5 * c * c;
  dw[0] = -a;
  dw[1] = -2.0 * b;
  dw[2] = c;
}

}  // namespace talus::mpm
