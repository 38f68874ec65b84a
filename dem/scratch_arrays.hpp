// Helpers of the hot loops' scratch and SoA views, shared by the force loop and the
// integrator: a buffer grown once and then reused without allocation, and the doubles
// of a Vec3 array (Vec3 is three packed doubles).
#pragma once

#include <cstddef>
#include <vector>

#include "dem/particles.hpp"

namespace talus::dem {

// v's data, v grown to at least n elements first (never shrunk: no allocation once warm).
template <class T>
T* sized(std::vector<T>& v, std::size_t n) {
  if (v.size() < n) v.resize(n);
  return v.data();
}
// The doubles of a Vec3 array, 3 per element (nullptr when empty).
inline double* raw(std::vector<Vec3>& v) { return v.empty() ? nullptr : v.data()->data(); }
inline const double* raw(const std::vector<Vec3>& v) { return v.empty() ? nullptr : v.data()->data(); }

}  // namespace talus::dem
