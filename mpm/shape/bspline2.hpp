// Quadratic B-spline shape function (Steffen, Kirby & Berzins 2008): C1 across cells,
// so grad v has no cell-crossing jumps. Support 3 nodes per direction.
#pragma once

#include "mpm/shape_function.hpp"

namespace talus::mpm {

class QuadraticBSpline final : public ShapeFunction {
 public:
  std::string_view name() const override { return "bspline2"; }
  int support() const override { return 3; }
  void weights(double xi, double half, int& first, double* w, double* dw) const override;
};

}  // namespace talus::mpm
