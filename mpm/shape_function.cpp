#include "mpm/shape_function.hpp"

#include <stdexcept>

#include "mpm/shape/bspline2.hpp"
#include "mpm/shape/linear.hpp"
#include "mpm/shape/ugimp.hpp"

namespace talus::mpm {

namespace {
struct Entry {
  const char* name;
  std::unique_ptr<ShapeFunction> (*make)();
};
// The one registration table of shape functions.
const Entry kShapes[] = {
    {"linear", [] { return std::unique_ptr<ShapeFunction>(new LinearShape); }},
    {"ugimp", [] { return std::unique_ptr<ShapeFunction>(new UniformGimp); }},
    {"bspline2", [] { return std::unique_ptr<ShapeFunction>(new QuadraticBSpline); }},
};
}  // namespace

std::unique_ptr<ShapeFunction> make_shape_function(const std::string& name) {
  for (const Entry& e : kShapes)
    if (name == e.name) return e.make();
  std::string known;
  for (const Entry& e : kShapes) known += (known.empty() ? "" : ", ") + std::string(e.name);
  throw std::invalid_argument("unknown shape function '" + name + "' (known: " + known + ")");
}

std::vector<std::string> shape_function_names() {
  std::vector<std::string> out;
  for (const Entry& e : kShapes) out.emplace_back(e.name);
  return out;
}

}  // namespace talus::mpm
