// Lattice algebra of the adaptive RVE (design.md Conventions): the split of the
// velocity gradient, the frame rotation increment, and the shift reduction
// ("flip") that keeps the imaging vectors within about half a box.
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "dem/particles.hpp"

namespace talus::dem {

using Image = Eigen::Matrix<int, 3, 1>;  // integer lattice coordinates n of an image x + L n
using IMat3 = Eigen::Matrix<std::int64_t, 3, 3>;  // integer change of lattice basis

// G = U + W: U upper triangular with U_ii = G_ii, U_ij = G_ij + G_ji (i < j); W = G - U is skew.
void split_velocity_gradient(const Mat3& G, Mat3& U, Mat3& W);

// The RVE-frame rates of a lab gradient G for frame rotation Q (design.md):
// G' = Qᵀ G Q split as above. U' is taken from the symmetric part QᵀDQ only
// (D = (G + Gᵀ)/2), so a skew G gives U' = 0 exactly, not round-off.
void frame_rates(const Mat3& G, const Mat3& Q, Mat3& U, Mat3& W);

// exp(W dt) for skew W (Rodrigues): the exact, orthogonal frame increment of Q' = Q W.
Mat3 rotation_increment(const Mat3& W, double dt);

// exp(A) of a 3x3 matrix (scaling and squaring of a 16-term Taylor series: round-off).
Mat3 matrix_exponential(const Mat3& A);

// A = Q R with R upper triangular with a positive diagonal (A invertible), Q orthogonal.
void positive_qr(const Mat3& A, Mat3& Q, Mat3& R);

// One step of the lattice and frame of a turning, deforming RVE, exact for a
// constant lab gradient G: Q_next L_next = exp(G dt) Q L, the QR split of that
// product (`E` = exp(G dt), lab: constant over a call). `U` becomes the rate of
// that step, (L_next − L) L⁻¹ / dt (upper triangular), so that images keep
// moving at U·a. First order (I + U'dt) L drifted from the QR of F L0 by
// t dt |G|² L (lower shear), which shear then amplifies.
void exact_frame_step(const Mat3& E, const Mat3& Q, const Mat3& L, double dt, Mat3& U, Mat3& Q_next, Mat3& L_next);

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

// Re-basis of a thin box (LAMMPS UEF style): a new basis L B of the same
// lattice (B integer, det B = +1) and its QR split L B = R L_new, L_new upper
// triangular with positive diagonal, R a rotation (new frame → old frame).
struct Rebasis {
  IMat3 B = IMat3::Identity();
  Mat3 R = Mat3::Identity();
  Mat3 L = Mat3::Identity();
};

// The basis of the lattice of L whose QR diagonal has the largest minimum
// (pairwise Lagrange-Gauss reduction, then the best ordering of the reduced
// vectors). Returns true, filling `out`, when that minimum exceeds
// gain × min(Lxx, Lyy, Lzz) (gain >= 1); false when L is as good (e.g. an
// upper shear, whose short vectors the flip already reaches: same diagonal).
bool find_rebasis(const Mat3& L, double gain, Rebasis& out);

// B⁻¹ of a unimodular integer matrix (adjugate: exact in integers), as doubles.
Mat3 unimodular_inverse(const IMat3& B);

// Lr n for an upper-triangular Lr (the shift of an image).
inline Vec3 image_shift(const Mat3& Lr, const Image& n) {
  return Vec3(Lr(0, 0) * n[0] + Lr(0, 1) * n[1] + Lr(0, 2) * n[2], Lr(1, 1) * n[1] + Lr(1, 2) * n[2],
              Lr(2, 2) * n[2]);
}

}  // namespace talus::dem
