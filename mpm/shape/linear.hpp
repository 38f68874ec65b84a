// Linear (tent) shape function: classical MPM, C0, cell-crossing noise.
#pragma once

#include "mpm/shape_function.hpp"

namespace talus::mpm {

class LinearShape final : public ShapeFunction {
 public:
  std::string_view name() const override { return "linear"; }
  int support() const override { return 2; }
  void weights(double xi, double half, int& first, double* w, double* dw) const override;
};

}  // namespace talus::mpm
