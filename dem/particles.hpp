// Sphere particles stored field by field (structure of arrays): the hot loops
// walk one field at a time and no particle is ever a heap object of its own.
#pragma once

#include <cstddef>
#include <memory>
#include <utility>
#include <vector>

#include <Eigen/Dense>  // Core + cross products + determinants

namespace talus::dem {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

// U l for an upper-triangular U: the same sums as the full product, less the
// products with its exact zeros (they only add ±0).
inline Vec3 upper_times(const Mat3& U, const Vec3& l) {
  return Vec3(U(0, 0) * l[0] + U(0, 1) * l[1] + U(0, 2) * l[2], U(1, 1) * l[1] + U(1, 2) * l[2], U(2, 2) * l[2]);
}

// Eigen's dot and cross, written out component by component for the hot
// loops, in Eigen's order of operations (so the same round-off): GCC keeps these
// in registers, where Eigen's 2+1 packet splitting of a Vec3 shuffles and spills.
inline double dot3(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline Vec3 cross3(const Vec3& a, const Vec3& b) {
  return Vec3(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]);
}

// A per-particle constant of a packing (radius, mass, inertia), held once for every RVE made from
// it: a copy shares the values (one reference count), a write through edit() gives this copy its
// own. Reads are those of a std::vector; the state's I/O sees values().
template <class T>
class SharedArray {
 public:
  SharedArray() = default;
  SharedArray(std::vector<T> values) : owner_(std::make_shared<std::vector<T>>(std::move(values))) {}
  SharedArray& operator=(std::vector<T> values) { return *this = SharedArray(std::move(values)); }

  const T& operator[](std::size_t i) const { return (*owner_)[i]; }
  const T* data() const { return owner_ ? owner_->data() : nullptr; }
  std::size_t size() const { return owner_ ? owner_->size() : 0; }
  bool empty() const { return size() == 0; }
  const T* begin() const { return data(); }
  const T* end() const { return data() + size(); }
  const std::vector<T>& values() const { return owner_ ? *owner_ : empty_values(); }
  operator const std::vector<T>&() const { return values(); }

  // The values to change, this copy's own (copied first while another copy shares them). Hold the
  // reference only while no copy is made: a copy taken meanwhile would share the writes.
  std::vector<T>& edit() {
    if (!owner_) owner_ = std::make_shared<std::vector<T>>();
    else if (owner_.use_count() > 1) owner_ = std::make_shared<std::vector<T>>(*owner_);
    return *owner_;
  }
  void push_back(const T& v) { edit().push_back(v); }
  void swap(SharedArray& other) noexcept { owner_.swap(other.owner_); }
  // Takes `other`'s array when it holds the same values (an RVE read back from an image adopts
  // its packing's); returns whether the two now share one.
  bool share_if_equal(const SharedArray& other) {
    if (owner_ != other.owner_ && other.owner_ && values() == other.values()) owner_ = other.owner_;
    return owner_ == other.owner_;
  }
  bool shared() const { return owner_.use_count() > 1; }
  // Heap bytes of the array, divided among the copies that share it (its share in one RVE).
  std::size_t bytes_share() const {
    return owner_ ? owner_->capacity() * sizeof(T) / static_cast<std::size_t>(owner_.use_count()) : 0;
  }
  std::size_t capacity_bytes() const { return owner_ ? owner_->capacity() * sizeof(T) : 0; }

 private:
  static const std::vector<T>& empty_values() {
    static const std::vector<T> none;
    return none;
  }
  std::shared_ptr<std::vector<T>> owner_;  // null: no values yet
};

struct Particles {
  std::vector<Vec3> x;       // position, m (inside the adaptive box after each step)
  // In an Rve (rve.hpp): v the peculiar velocity c' = Qᵀ(v − G x) and omega the
  // spin relative to the frame Qᵀω − w', both in RVE-frame components; elsewhere lab velocities.
  std::vector<Vec3> v;       // velocity, m/s
  std::vector<Vec3> omega;   // angular velocity, rad/s
  std::vector<Vec3> force;   // contact force of the current step, N
  std::vector<Vec3> torque;  // contact torque of the current step, N m
  // Fixed by the packing and shared by the RVEs made from it (a copy of Particles shares them).
  SharedArray<double> radius;   // m
  SharedArray<double> mass;     // kg
  SharedArray<double> inertia;  // moment of inertia (2/5 m r^2), kg m^2

  std::size_t size() const { return x.size(); }
  // Appends a sphere at rest with the given radius and solid density (kg/m^3).
  void add(const Vec3& position, double r, double density);
  // Shares `other`'s radius, mass and inertia where they hold the same values; returns whether all three are shared.
  bool share_constants(const Particles& other);
};

}  // namespace talus::dem
