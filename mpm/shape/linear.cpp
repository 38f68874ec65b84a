#include "mpm/shape/linear.hpp"

#include <cmath>

namespace talus::mpm {

void LinearShape::weights(double xi, double, int& first, double* w, double* dw) const {
  first = int(std::floor(xi));
  const double f = xi - first;  // in [0, 1)
  w[0] = 1.0 - f;
  w[1] = f;
  dw[0] = -1.0;
  dw[1] = 1.0;
}

}  // namespace talus::mpm
