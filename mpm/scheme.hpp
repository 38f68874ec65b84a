// Update schemes (USF, USL, MUSL) as strategies: each lists the solver's named
// phases in its own order. Registered by name in scheme.cpp.
#pragma once

#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace talus::mpm {

template <int D>
class Solver;

template <int D>
class Scheme {
 public:
  virtual ~Scheme() = default;
  virtual std::string_view name() const = 0;
  // One explicit step of length dt (s) on `solver`'s grid and points.
  virtual void advance(Solver<D>& solver, double dt) const = 0;
  // The longest step that may start at `time` (s): a scheme with a schedule ends steps on it.
  virtual double max_step(double /*time*/) const { return std::numeric_limits<double>::infinity(); }
};

// "usf" (update stress first), "usl" (update stress last), "musl" (modified USL:
// stress from the grid velocity re-mapped from the updated points). Throws
// std::invalid_argument listing the known names.
template <int D>
std::unique_ptr<Scheme<D>> make_scheme(const std::string& name);
std::vector<std::string> scheme_names();

}  // namespace talus::mpm
