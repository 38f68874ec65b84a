// Material points, stored field by field (structure of arrays). Tensors are
// contiguous doubles viewed through Eigen::Map (column-major). 2D is plane strain:
// position/velocity/F have D components, velocity gradient and stress are always 3x3
// (zero third row/column of grad v in 2D, sigma_zz carried).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Dense>

#include "mpm/material.hpp"

namespace talus::mpm {

template <int D>
class MaterialPoints {
 public:
  static_assert(D == 2 || D == 3);
  using Vec = Eigen::Matrix<double, D, 1>;
  using MatD = Eigen::Matrix<double, D, D>;

  // Everything needed to create one point; the rest starts at rest/identity/zero.
  struct Init {
    std::uint64_t id = 0;  // global, stable across ranks and restarts
    double mass = 0;       // kg (2D: per metre of thickness)
    double volume = 0;     // m^3 (2D: m^2 per metre of thickness)
    Vec position = Vec::Zero();  // m
    Vec velocity = Vec::Zero();  // m/s
    Matrix3d stress = Matrix3d::Zero();  // Pa, tension positive
    int material = 0;      // index into the scene's MaterialTable
  };

  std::size_t size() const { return id.size(); }
  bool empty() const { return id.empty(); }

  // Appends a point; creates its heavy state with materials[init.material].make_state()
  // and calls init_state(). Returns the new slot.
  std::size_t append(const Init& init, const MaterialTable& materials);
  // Removes the points whose slots are listed (any order, no duplicates); the others
  // keep their relative order (compaction).
  void remove(std::span<const std::size_t> slots);
  // Keeps only points for which keep[slot] is true (compaction, order preserved).
  void keep_if(const std::vector<bool>& keep);
  void clear();
  void reserve(std::size_t n);

  // Appends a self-contained image of the listed points (all fields, inline state and
  // heavy state) to `out`. Format: uint64 count, then per point the fixed fields, then
  // a uint64 byte length and the heavy-state bytes (0 when null).
  void pack(std::span<const std::size_t> slots, std::vector<std::byte>& out) const;
  // Appends the points of an image written by pack(); heavy states are created by
  // materials[m].make_state() and then unpack()ed. Advances `in` past the image.
  // Returns the number of points appended.
  std::size_t unpack(std::span<const std::byte>& in, const MaterialTable& materials);

  // Named views of one point.
  Eigen::Map<Vec> x(std::size_t p) { return Eigen::Map<Vec>(position.data() + D * p); }
  Eigen::Map<const Vec> x(std::size_t p) const { return Eigen::Map<const Vec>(position.data() + D * p); }
  Eigen::Map<Vec> v(std::size_t p) { return Eigen::Map<Vec>(velocity.data() + D * p); }
  Eigen::Map<const Vec> v(std::size_t p) const { return Eigen::Map<const Vec>(velocity.data() + D * p); }
  Eigen::Map<MatD> F(std::size_t p) { return Eigen::Map<MatD>(deformation_gradient.data() + D * D * p); }
  Eigen::Map<const MatD> F(std::size_t p) const {
    return Eigen::Map<const MatD>(deformation_gradient.data() + D * D * p);
  }
  Eigen::Map<Matrix3d> grad_v(std::size_t p) { return Eigen::Map<Matrix3d>(velocity_gradient.data() + 9 * p); }
  Eigen::Map<const Matrix3d> grad_v(std::size_t p) const {
    return Eigen::Map<const Matrix3d>(velocity_gradient.data() + 9 * p);
  }
  Eigen::Map<Matrix3d> sigma(std::size_t p) { return Eigen::Map<Matrix3d>(stress.data() + 9 * p); }
  Eigen::Map<const Matrix3d> sigma(std::size_t p) const { return Eigen::Map<const Matrix3d>(stress.data() + 9 * p); }
  StateRef state(std::size_t p) {
    return {std::span<double, kStateValues>(state_values.data() + kStateValues * p, kStateValues),
            state_object[p].get(), id[p]};
  }
  // For the material's read-only queries (wave_speed, cost, output_values take a
  // const StateRef&); StateRef itself has no const form, hence the cast.
  StateRef state(std::size_t p) const { return const_cast<MaterialPoints*>(this)->state(p); }

  // Fields (one entry, or a fixed block of doubles, per point; slot order).
  std::vector<std::uint64_t> id;
  std::vector<double> mass;                  // kg
  std::vector<double> volume;                // m^3, current (= det F * volume0)
  std::vector<double> volume0;               // m^3, initial
  std::vector<double> position;              // D per point, m
  std::vector<double> velocity;              // D per point, m/s
  std::vector<double> deformation_gradient;  // D*D per point, column-major
  std::vector<double> velocity_gradient;     // 9 per point, 1/s, last step's full grad v
  std::vector<double> stress;                // 9 per point, Pa, tension positive
  std::vector<std::int32_t> material;        // index into MaterialTable
  std::vector<double> cost;                  // load-balancing weight (material cost)
  std::vector<double> state_values;          // kStateValues per point
  std::vector<std::unique_ptr<MaterialState>> state_object;  // null for phenomenological materials
};

extern template class MaterialPoints<2>;
extern template class MaterialPoints<3>;

}  // namespace talus::mpm
