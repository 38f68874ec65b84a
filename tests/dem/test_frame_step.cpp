// The frame step with the call's exponentials exp(±G dt) (computed once an
// advance() call, rotated into each substep's frame) against the per-substep
// form written out here: exp(±G' dt) of G' = Qᵀ G Q, the QR split of exp(G' dt) L.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/QR>

#include "dem/lattice.hpp"
#include "dem/rve_frame.hpp"

using namespace talus::dem;

namespace {

Mat3 random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Mat3 A;
  for (int k = 0; k < 9; ++k) A(k / 3, k % 3) = n(rng);
  Mat3 Q = Eigen::HouseholderQR<Mat3>(A).householderQ();
  if (Q.determinant() < 0) Q.col(0) *= -1.0;
  return Q;
}

// The per-substep form (before the exponentials went to once a call).
struct Reference {
  Mat3 Q, L, C;
};
Reference per_substep(const Mat3& G, const Mat3& Q, const Mat3& L, double dt) {
  Mat3 U, W;
  frame_rates(G, Q, U, W);
  const Mat3 Gp = (U + W) * dt;
  Reference r;
  const Eigen::HouseholderQR<Mat3> qr(matrix_exponential(Gp) * L);  // Eigen's QR, not positive_qr's
  Mat3 R = qr.householderQ();
  r.L = qr.matrixQR().triangularView<Eigen::Upper>();
  for (int i = 0; i < 3; ++i)
    if (r.L(i, i) < 0) r.L.row(i) *= -1.0, R.col(i) *= -1.0;
  r.Q = Q * R;
  r.C = R.transpose() * matrix_exponential(-Gp);
  return r;
}

double largest(const Mat3& A) { return A.cwiseAbs().maxCoeff(); }

}  // namespace

// positive_qr (Gram-Schmidt) against Eigen's Householder QR with its signs made positive,
// over lattices from a cube to a thin sheared box (condition numbers to ~1e3): Q orthonormal
// and Q R = A to round-off (64 ulp = 1.4e-14, relative to |A|), R upper with a positive diagonal.
TEST(FrameStep, PositiveQrIsEigensHouseholderQrToRoundOff) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 500; ++trial) {
    Mat3 A;
    for (int k = 0; k < 9; ++k) A(k / 3, k % 3) = u(rng);
    A.col(2) += std::pow(10.0, 3.0 * (u(rng) + 1.0) / 2.0) * A.col(0);  // up to 1e3 along another column
    if (A.determinant() < 0) A.col(0) *= -1.0;
    Mat3 Q, R;
    positive_qr(A, Q, R);
    const Eigen::HouseholderQR<Mat3> qr(A);
    Mat3 Qe = qr.householderQ(), Re = qr.matrixQR().triangularView<Eigen::Upper>();
    for (int i = 0; i < 3; ++i)
      if (Re(i, i) < 0) Re.row(i) *= -1.0, Qe.col(i) *= -1.0;
    const double size = largest(A);
    EXPECT_LT(largest(Q.transpose() * Q - Mat3::Identity()), 1.4e-14) << trial;
    EXPECT_LT(largest(Q * R - A), 1.4e-14 * size) << trial;
    EXPECT_EQ(R(1, 0), 0.0);
    EXPECT_EQ(R(2, 0), 0.0);
    EXPECT_EQ(R(2, 1), 0.0);
    for (int i = 0; i < 3; ++i) EXPECT_GT(R(i, i), 0.0);
    EXPECT_LT(largest(R - Re), 1.4e-14 * size) << trial;
    EXPECT_LT(largest(Q - Qe), 1.4e-14 * size / R(2, 2)) << trial;  // Q's last column carries A's condition
  }
}

// Round-off: Q, C are O(1) and a few 3x3 products and a QR apart, so a few ulp
// (measured over these 200 cases: Q 5.6e-16, C 1.1e-15, L 6.2e-16 of its size);
// 64 ulp = 1.4e-14 leaves room for another compiler's order of operations.
TEST(FrameStep, OnceACallExponentialsAgreeWithThePerSubstepOnesToRoundOff) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst_q = 0.0, worst_c = 0.0, worst_l = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    Mat3 G;  // a general gradient, lower triangle included (a turning frame), up to 20 1/s; or a spin
    for (int k = 0; k < 9; ++k) G(k / 3, k % 3) = 20.0 * u(rng);
    if (trial % 4 == 0) G = Mat3(0.5 * (G - G.transpose()));  // a spin alone (U' = 0: the Rodrigues branch)
    Mat3 L = Mat3::Zero();
    for (int a = 0; a < 3; ++a) L(a, a) = 1.0 + 0.5 * u(rng);
    L(0, 1) = 0.3 * u(rng), L(0, 2) = 0.3 * u(rng), L(1, 2) = 0.3 * u(rng);
    const Mat3 Q = random_rotation(rng);
    const double dt = 1e-4 * (1.0 + u(rng));
    Mat3 U, W;
    frame_rates(G, Q, U, W);
    ASSERT_FALSE(W.isZero(0.0));
    const FrameStep f = step_frame(G, flow_exponentials(G, dt), Q, L, U, W, reduction_of(L), dt);
    const Reference r = per_substep(G, Q, L, dt);
    worst_q = std::max(worst_q, largest(f.Q - r.Q));
    worst_c = std::max(worst_c, largest(f.C - r.C));
    worst_l = std::max(worst_l, largest(f.L - r.L) / largest(L));
    // The step's lattice rate and frame increment follow from the same Q, L.
    EXPECT_LT(largest(f.Rt - f.Q.transpose() * Q), 1.4e-14);
    EXPECT_LT(largest(f.U * dt * L - (f.L - L)), 1.4e-14 * largest(L));
  }
  EXPECT_LT(worst_q, 1.4e-14);
  EXPECT_LT(worst_c, 1.4e-14);
  EXPECT_LT(worst_l, 1.4e-14);
}

// Without a turn (upper G in the frame Q = I) the drift map is e^{−G dt} itself,
// bitwise, upper triangular with exact zeros (the integrator's plain pass needs
// them), and a nilpotent shear's is I − G dt exactly.
TEST(FrameStep, WithoutATurnTheDriftMapIsTheExponentialBitwise) {
  Mat3 G = Mat3::Zero();
  G(0, 2) = 1.5, G(0, 0) = -0.03, G(1, 2) = 0.2;  // complex_loading_463's shear and compression, plus one more
  const double dt = 3.688e-5;
  const Mat3 L = 2.0 * Mat3::Identity();
  Mat3 U, W;
  frame_rates(G, Mat3::Identity(), U, W);
  ASSERT_TRUE(W.isZero(0.0));
  const FrameStep f = step_frame(G, flow_exponentials(G, dt), Mat3::Identity(), L, U, W, reduction_of(L), dt);
  EXPECT_EQ(f.C, matrix_exponential(-G * dt));
  EXPECT_EQ(f.C(1, 0), 0.0);
  EXPECT_EQ(f.C(2, 0), 0.0);
  EXPECT_EQ(f.C(2, 1), 0.0);
  EXPECT_EQ(f.Q, Mat3::Identity());

  Mat3 S = Mat3::Zero();
  S(0, 2) = 0.5;  // the seed's ∂v_x/∂z: S S = 0
  frame_rates(S, Mat3::Identity(), U, W);
  const FrameStep g = step_frame(S, flow_exponentials(S, dt), Mat3::Identity(), L, U, W, reduction_of(L), dt);
  EXPECT_EQ(g.C, Mat3(Mat3::Identity() - S * dt));
}
