// Shape functions as 1-D kernels on a uniform node row; the grid takes tensor
// products. One file per kernel under mpm/shape/, registered by name in
// shape_function.cpp ("linear", "ugimp", "bspline2").
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace talus::mpm {

inline constexpr int kMaxSupport = 3;  // most nodes per direction any kernel touches

class ShapeFunction {
 public:
  virtual ~ShapeFunction() = default;
  virtual std::string_view name() const = 0;
  // Nodes per direction a point touches (fixed per kernel).
  virtual int support() const = 0;
  // For a point at xi = (x - origin)/h (cell units) with half-size `half` (cell units,
  // used by uGIMP only), sets `first` to the logical index of the first node touched and
  // fills w[0..support) and dw[0..support) with the weights and their derivatives
  // d/dxi (multiply by 1/h for d/dx) of nodes first, first+1, ...
  virtual void weights(double xi, double half, int& first, double* w, double* dw) const = 0;
};

// Factory by name; throws std::invalid_argument listing the known names.
std::unique_ptr<ShapeFunction> make_shape_function(const std::string& name);
std::vector<std::string> shape_function_names();

}  // namespace talus::mpm
