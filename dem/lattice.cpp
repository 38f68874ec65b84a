#include "dem/lattice.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/LU>
#include <Eigen/QR>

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

void positive_qr(const Mat3& A, Mat3& Q, Mat3& R) {
  // Modified Gram-Schmidt, each column projected twice ("twice is enough": orthonormal
  // to round-off for any well-posed A), written out: a frame step of a turning RVE
  // calls it every substep, where Eigen's Householder QR of a 3x3 took ~1500 instructions.
  R.setZero();
  Vec3 q[3];
  for (int j = 0; j < 3; ++j) {
    Vec3 v = A.col(j);
    for (int pass = 0; pass < 2; ++pass)
      for (int k = 0; k < j; ++k) {
        const double r = dot3(q[k], v);
        R(k, j) += r;
        v -= r * q[k];
      }
    R(j, j) = v.norm();
    q[j] = v / R(j, j);
  }
  Q.col(0) = q[0], Q.col(1) = q[1], Q.col(2) = q[2];
}

Mat3 matrix_exponential(const Mat3& A) {
  // |A / 2^s| <= 1/4: the 16-term series then errs by < 4^-17/17! (far below round-off).
  const double norm = A.cwiseAbs().rowwise().sum().maxCoeff();
  int s = 0;
  while (norm / std::ldexp(1.0, s) > 0.25 && s < 60) ++s;
  const Mat3 a = A / std::ldexp(1.0, s);
  Mat3 term = Mat3::Identity(), sum = Mat3::Identity();
  for (int k = 1; k <= 16; ++k) {
    term = term * a / k;
    sum += term;
  }
  for (int k = 0; k < s; ++k) sum = sum * sum;
  return sum;
}

void exact_frame_step(const Mat3& E, const Mat3& Q, const Mat3& L, double dt, Mat3& U, Mat3& Q_next, Mat3& L_next) {
  positive_qr(E * (Q * L), Q_next, L_next);
  // U = (L_next − L) L⁻¹: row by row x L = d (L upper triangular), written out; its
  // lower triangle is round-off, set to exact zeros.
  const Mat3 D = L_next - L;
  U.setZero();
  for (int r = 0; r < 3; ++r) {
    const double x0 = r == 0 ? D(r, 0) / L(0, 0) : 0.0;
    const double x1 = r <= 1 ? (D(r, 1) - x0 * L(0, 1)) / L(1, 1) : 0.0;
    const double x2 = (D(r, 2) - x0 * L(0, 2) - x1 * L(1, 2)) / L(2, 2);
    U(r, 0) = x0 / dt, U(r, 1) = x1 / dt, U(r, 2) = x2 / dt;
  }
}

bool find_rebasis(const Mat3& L, double gain, Rebasis& out) {
  // Pairwise Lagrange-Gauss reduction b_j -= round(b_j·b_i / |b_i|²) b_i until
  // no pair shortens: in 3D a nearly orthogonal basis. B tracks the integers.
  Mat3 b = L;
  IMat3 B = IMat3::Identity();
  for (int sweep = 0; sweep < 100; ++sweep) {
    bool changed = false;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        if (i == j) continue;
        const double k = std::round(b.col(j).dot(b.col(i)) / b.col(i).squaredNorm());
        if (k == 0.0) continue;
        const Vec3 shorter = b.col(j) - k * b.col(i);
        if (shorter.squaredNorm() >= b.col(j).squaredNorm() * (1.0 - 1e-12)) continue;
        b.col(j) = shorter;
        B.col(j) -= static_cast<std::int64_t>(k) * B.col(i);
        changed = true;
      }
    if (!changed) break;
  }
  // Best ordering: QR keeps the first vector along x, so the order decides the diagonal.
  const double current = std::min({L(0, 0), L(1, 1), L(2, 2)});
  double best = current * gain;
  bool found = false;
  std::array<int, 3> perm{0, 1, 2};
  do {
    IMat3 P;
    for (int c = 0; c < 3; ++c) P.col(c) = B.col(perm[static_cast<std::size_t>(c)]);
    // det B = +1, so that R is a rotation (det L B = det L > 0).
    const Mat3 Pd = P.cast<double>();
    if (Pd.determinant() < 0) P.col(2) *= -1;
    Mat3 A = L * P.cast<double>(), Q, R;
    positive_qr(A, Q, R);
    const double m = std::min({R(0, 0), R(1, 1), R(2, 2)});
    if (m > best) {
      best = m;
      found = true;
      out.B = P;
      out.R = Q;
      out.L = R;
    }
  } while (std::next_permutation(perm.begin(), perm.end()));
  if (found) out.L(1, 0) = out.L(2, 0) = out.L(2, 1) = 0.0;
  return found;
}

Mat3 unimodular_inverse(const IMat3& B) {
  IMat3 adj;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      const int r1 = (c + 1) % 3, r2 = (c + 2) % 3, c1 = (r + 1) % 3, c2 = (r + 2) % 3;
      adj(r, c) = B(r1, c1) * B(r2, c2) - B(r1, c2) * B(r2, c1);  // cofactor of (c, r)
    }
  const std::int64_t det = B.row(0).dot(adj.col(0));
  return (adj / det).cast<double>();
}

}  // namespace talus::dem
