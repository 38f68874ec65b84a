// Raw views of the particle and scratch arrays for the hot loops that GCC vectorises over
// plain doubles (the integrator's kick-drift kernel and the force loop's passes).
#pragma once

#include <cstddef>
#include <vector>

#include "dem/particles.hpp"

namespace talus::dem {

// The doubles of a Vec3 array (Vec3 is three packed doubles).
inline double* raw(std::vector<Vec3>& v) { return v.empty() ? nullptr : v.data()->data(); }
inline const double* raw(const std::vector<Vec3>& v) { return v.empty() ? nullptr : v.data()->data(); }

// Room for n elements in a scratch array that only grows (no allocation once warm).
template <class T>
T* sized(std::vector<T>& v, std::size_t n) {
  if (v.size() < n) v.resize(n);
  return v.data();
}

}  // namespace talus::dem
