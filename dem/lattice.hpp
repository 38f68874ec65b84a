// Lattice algebra of the adaptive RVE (design.md Conventions): the split of the
// velocity gradient, the frame rotation increment, and the shift reduction
// ("flip") that keeps the imaging vectors within about half a box.
#pragma once

#include <Eigen/Core>

#include "dem/particles.hpp"

namespace talus::dem {

using Image = Eigen::Matrix<int, 3, 1>;  // integer lattice coordinates n of an image x + L n

// G = U + W: U upper triangular with U_ii = G_ii, U_ij = G_ij + G_ji (i < j); W = G - U is skew.
void split_velocity_gradient(const Mat3& G, Mat3& U, Mat3& W);

// The RVE-frame rates of a lab gradient G for frame rotation Q (design.md):
// G' = Qᵀ G Q split as above. U' is taken from the symmetric part QᵀDQ only
// (D = (G + Gᵀ)/2), so a skew G gives U' = 0 exactly, not round-off.
void frame_rates(const Mat3& G, const Mat3& Q, Mat3& U, Mat3& W);

// exp(W dt) for skew W (Rodrigues): the exact, orthogonal frame increment of Q' = Q W.
Mat3 rotation_increment(const Mat3& W, double dt);

// Unimodular change of basis of an upper-triangular lattice:
// b1 = a1, b2 = a2 - k21 a1, b3 = a3 - k32 b2 - k31 a1 generate the same lattice.
struct LatticeReduction {
  long k21 = 0, k32 = 0, k31 = 0;
  bool operator==(const LatticeReduction&) const = default;
};

// The reduction that brings every tilt of L within half a box (round to nearest).
LatticeReduction reduction_of(const Mat3& L);

// The reduced lattice (columns b1, b2, b3) of L under `r`.
Mat3 reduced_lattice(const Mat3& L, const LatticeReduction& r);

// Largest tilt of a reduced lattice relative to its box (|b2x|/Lxx, |b3x|/Lxx, |b3y|/Lyy).
double largest_tilt(const Mat3& Lr);

// Lr n for an upper-triangular Lr (the shift of an image).
inline Vec3 image_shift(const Mat3& Lr, const Image& n) {
  return Vec3(Lr(0, 0) * n[0] + Lr(0, 1) * n[1] + Lr(0, 2) * n[2], Lr(1, 1) * n[1] + Lr(1, 2) * n[2],
              Lr(2, 2) * n[2]);
}

}  // namespace talus::dem
