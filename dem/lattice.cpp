#include "dem/lattice.hpp"

#include <algorithm>
#include <cmath>

namespace talus::dem {

void split_velocity_gradient(const Mat3& G, Mat3& U, Mat3& W) {
  U.setZero();
  for (int i = 0; i < 3; ++i) {
    U(i, i) = G(i, i);
    for (int j = i + 1; j < 3; ++j) U(i, j) = G(i, j) + G(j, i);
  }
  W = G - U;
}

void frame_rates(const Mat3& G, const Mat3& Q, Mat3& U, Mat3& W) {
  const Mat3 D = Q.transpose() * (0.5 * (G + G.transpose())) * Q;
  const Mat3 S = Q.transpose() * (0.5 * (G - G.transpose())) * Q;
  U.setZero();
  W.setZero();
  for (int i = 0; i < 3; ++i) {
    U(i, i) = D(i, i);
    for (int j = i + 1; j < 3; ++j) {
      U(i, j) = 2.0 * D(i, j);  // G'_ij + G'_ji
      W(i, j) = 0.5 * (S(i, j) - S(j, i)) - D(i, j);  // G'_ij - U'_ij, exactly skew
      W(j, i) = -W(i, j);
    }
  }
}

Mat3 rotation_increment(const Mat3& W, double dt) {
  const Vec3 w(W(2, 1), W(0, 2), W(1, 0));  // axial vector of the skew part
  const double theta = w.norm() * dt;
  Mat3 K;
  K << 0, -w[2], w[1], w[2], 0, -w[0], -w[1], w[0], 0;
  K *= dt;
  if (theta < 1e-8) return Mat3::Identity() + K + 0.5 * K * K;  // series: error O(θ^3) < round-off
  return Mat3::Identity() + (std::sin(theta) / theta) * K + ((1.0 - std::cos(theta)) / (theta * theta)) * K * K;
}

LatticeReduction reduction_of(const Mat3& L) {
  LatticeReduction r;
  r.k21 = std::lround(L(0, 1) / L(0, 0));
  const double b2x = L(0, 1) - static_cast<double>(r.k21) * L(0, 0);
  r.k32 = std::lround(L(1, 2) / L(1, 1));
  const double b3x = L(0, 2) - static_cast<double>(r.k32) * b2x;
  r.k31 = std::lround(b3x / L(0, 0));
  return r;
}

Mat3 reduced_lattice(const Mat3& L, const LatticeReduction& r) {
  Mat3 Lr = L;
  Lr.col(1) = L.col(1) - static_cast<double>(r.k21) * L.col(0);
  Lr.col(2) = L.col(2) - static_cast<double>(r.k32) * Lr.col(1);
  Lr.col(2) -= static_cast<double>(r.k31) * L.col(0);
  return Lr;
}

double largest_tilt(const Mat3& Lr) {
  return std::max({std::abs(Lr(0, 1)) / Lr(0, 0), std::abs(Lr(0, 2)) / Lr(0, 0), std::abs(Lr(1, 2)) / Lr(1, 1)});
}

}  // namespace talus::dem
