// Uniform GIMP (Bardenhagen & Kober 2004): the point is a box of fixed half-width
// lp (its initial size, not deformed); the weight is the cell-averaged tent over it.
// Support 3 nodes per direction for lp <= h/2.
#pragma once

#include "mpm/shape_function.hpp"

namespace talus::mpm {

class UniformGimp final : public ShapeFunction {
 public:
  std::string_view name() const override { return "ugimp"; }
  int support() const override { return 3; }
  // `half` = lp / h, clamped to (0, 1/2].
  void weights(double xi, double half, int& first, double* w, double* dw) const override;
};

// The 1-D uGIMP weight and its derivative for a node at distance r (cell units) from
// a point of half-width lp (cell units) — Bardenhagen & Kober 2004, Eq. 35 with h = 1.
void ugimp_weight(double r, double lp, double& w, double& dw);

}  // namespace talus::mpm
