#include "mpm/shape/ugimp.hpp"

#include <algorithm>
#include <cmath>

namespace talus::mpm {

void ugimp_weight(double r, double lp, double& w, double& dw) {
  const double a = std::abs(r), s = r < 0 ? -1.0 : 1.0;
  if (a < lp) {
    w = 1.0 - (r * r + lp * lp) / (2.0 * lp);
    dw = -r / lp;
  } else if (a < 1.0 - lp) {
    w = 1.0 - a;
    dw = -s;
  } else if (a < 1.0 + lp) {
    const double t = 1.0 + lp - a;
    w = t * t / (4.0 * lp);
    dw = -s * t / (2.0 * lp);
  } else {
    w = 0.0;
    dw = 0.0;
  }
}

void UniformGimp::weights(double xi, double half, int& first, double* w, double* dw) const {
  const double lp = std::clamp(half, 1e-6, 0.5);
  first = int(std::floor(xi - 0.5));  // nodes further than 3/2 >= 1 + lp carry no weight
  for (int k = 0; k < 3; ++k) ugimp_weight(xi - (first + k), lp, w[k], dw[k]);
  // The derivative above is d/dr with r = xi - node: the same as d/dxi.
}

}  // namespace talus::mpm
