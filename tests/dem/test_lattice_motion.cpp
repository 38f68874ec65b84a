// Lattice kinematics: rigid rotation, simple shear, axial stretching, and the
// neighbour list noticing images that slide onto particles at rest.
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Geometry>
#include <Eigen/QR>

#include "dem/packing.hpp"
#include "dem/rve.hpp"

namespace talus::dem {
namespace {

// A small packing compressed more along z than x, y (anisotropic stress), linear springs.
Rve compressed_rve() {
  Packing pk = fcc_packing(3, 1.0, 0.235, 2650.0);  // d a bit less than a/√2 = 0.2357
  for (auto& r : pk.particles.radius.edit()) r = 0.12;       // now overlapping: contacts everywhere
  for (auto& x : pk.particles.x) x.z() *= 0.97;
  pk.lattice(2, 2) = 0.97;
  RveParams prm;
  prm.contact.normal = "linear";
  prm.contact.kn = 1e5;
  return Rve(prm, pk.particles, pk.lattice);
}

// A packing turning rigidly with the spin (c' = 0, ω' = 0: at rest in the
// frame) stays at rest in the frame, and its lab stress is the still packing's
// stress rotated. Expectation from the still packing (G = 0) and Q = exp(W t).
TEST(LatticeMotion, RigidRotationLeavesTheRveUndeformedAndRotatesItsStress) {
  const double w = 0.5;  // rad/s about y
  Mat3 G = Mat3::Zero();
  G(0, 2) = w, G(2, 0) = -w;  // skew: dv_x/dz = w, dv_z/dx = −w
  // The packing at rest in its frame (c' = 0, spins relative to the frame ω' = 0):
  // the spin carries its grains round with it, tangential springs and friction included.
  Rve turning = compressed_rve(), still = compressed_rve();
  const Mat3 L0 = turning.lattice();
  const double dt = 1e-4;
  turning.advance(G, dt, 999);
  still.advance(Mat3::Zero(), dt, 999);
  const StressAverage st = turning.advance(G, dt, 1);
  const StressAverage ss = still.advance(Mat3::Zero(), dt, 1);
  // U' = 0 exactly for a skew G: the lattice is untouched; the particles move
  // only by what the still packing's round-off forces do to both (~1e-17 m).
  EXPECT_EQ(turning.lattice(), L0);
  for (std::size_t i = 0; i < turning.particles().size(); ++i) {
    EXPECT_LT((turning.particles().x[i] - still.particles().x[i]).norm(), 1e-14) << i;
    EXPECT_LT(turning.particles().v[i].norm(), 1e-12) << i;  // c' = 0: at rest in the frame
    EXPECT_LT(turning.particles().omega[i].norm(), 1e-12) << i;  // ω' = 0: turning with the frame
  }
  // Q = exp(W t): rotation by w t about y, to accumulated round-off of 1000 products.
  const double t = 1000 * dt;
  const Mat3 R = Eigen::AngleAxisd(w * t, Vec3::UnitY()).toRotationMatrix();
  EXPECT_LT((turning.rotation() - R).cwiseAbs().maxCoeff(), 1e-12);
  ASSERT_GT(ss.contacts, 0u);
  const Mat3 rotated = R * ss.contact * R.transpose();
  EXPECT_LT((st.contact - rotated).cwiseAbs().maxCoeff(), 1e-9 * ss.contact.cwiseAbs().maxCoeff());
  EXPECT_GT((rotated - ss.contact).cwiseAbs().maxCoeff(), 1e-3 * ss.contact.cwiseAbs().maxCoeff());  // it did turn
}

TEST(LatticeMotion, SimpleShearAndAxialRates) {
  Packing pk = fcc_packing(2, 2.0, 0.2, 2650.0);
  const double dt = 3.688e-5;
  const int n = 27000;  // about 1 s
  {
    Rve rve(RveParams{}, pk.particles, pk.lattice);
    Mat3 G = Mat3::Zero();
    G(0, 2) = 0.5;
    rve.advance(G, dt, n);
    // Lzz is constant, so Lxz grows exactly linearly: round-off only.
    EXPECT_NEAR(rve.lattice()(0, 2), 0.5 * n * dt * 2.0, 1e-10);
    EXPECT_EQ(rve.lattice()(0, 0), 2.0);
    EXPECT_EQ(rve.lattice()(1, 1), 2.0);
    EXPECT_EQ(rve.lattice()(2, 2), 2.0);
  }
  {
    Rve rve(RveParams{}, pk.particles, pk.lattice);
    const double rate = -0.03;
    Mat3 G = Mat3::Zero();
    G(0, 0) = rate;
    G(0, 2) = 1.5;  // the complex loading of the seed
    rve.advance(G, dt, n);
    const double t = n * dt;
    // (1 + ε̇ dt)^n vs exp(ε̇ t): relative error ε̇² dt t / 2 (1.7e-8); allow twice.
    EXPECT_NEAR(rve.lattice()(0, 0), 2.0 * std::exp(rate * t), 2.0 * 2.0 * rate * rate * dt * t);
    EXPECT_EQ(rve.lattice()(2, 2), 2.0);
  }
}

TEST(LatticeMotion, SlidingImagesAreFoundWhileEveryParticleRests) {
  // A rests near the bottom, B near the top; B's image through −a3 slides
  // towards A as Lxz grows, though nothing moves (no damping, no forces).
  RveParams prm;
  prm.damping = 0.0;
  prm.damping_reference = DampingReference::rest;
  Particles p;
  p.add(Vec3(0.0, 0.0, -0.39), 0.1, 2650.0);
  p.add(Vec3(0.4, 0.0, 0.42), 0.1, 2650.0);
  Rve rve(prm, p, Mat3::Identity());
  Mat3 G = Mat3::Zero();
  G(0, 2) = 0.5;
  rve.set_at_rest_in_lab(G);  // c = −G x: at rest while the images slide
  const double dt = 1e-4;
  bool touched = false;
  for (int s = 0; s < 10000 && !touched; ++s) {
    rve.advance(G, dt, 1);
    // Brute force: B's image at x_B − a3 (full L) against A.
    const Vec3 image = rve.particles().x[1] - rve.lattice().col(2);
    const bool overlap = (image - rve.particles().x[0]).norm() < 0.2;
    EXPECT_EQ(rve.contact_count(), overlap ? 1u : 0u) << "at step " << s;
    touched = overlap;
  }
  EXPECT_TRUE(touched);
  EXPECT_GT(rve.neighbour_builds(), 1u);
}

// ∂v_z/∂x is the mirror image (x ↔ z) of ∂v_x/∂z, and the FCC packing is
// mirror symmetric: the lab-frame stress of the lower shear must be P σ P of
// the upper one (same sign of σ_xz, σ_xx and σ_zz swapped). The RVE runs it in
// a rotating frame: L stays the R and Q the rotation of the QR split of F L0.
// `tolerance` relative to |σ|.
void expect_lower_shear_mirrors_upper(const RveParams& prm, double tolerance) {
  const int cells = 3;
  const double spacing = 1.0 / cells / std::sqrt(2.0);  // FCC nearest-neighbour distance in a 1 m box
  Packing pk = fcc_packing(cells, 1.0, 0.99 * spacing, 2650.0);
  for (auto& r : pk.particles.radius.edit()) r = 0.505 * spacing;  // δ = 1 % of d: 12 contacts per sphere
  Rve upper(prm, pk.particles, pk.lattice), lower(prm, pk.particles, pk.lattice);
  const double rate = 0.5, dt = 2e-5;
  Mat3 Gu = Mat3::Zero(), Gl = Mat3::Zero();
  Gu(0, 2) = rate;  // ∂v_x/∂z
  Gl(2, 0) = rate;  // ∂v_z/∂x
  upper.set_at_rest_in_lab(Gu);  // both at rest in the lab: mirror images
  lower.set_at_rest_in_lab(Gl);
  Mat3 P = Mat3::Zero();
  P(0, 2) = P(1, 1) = P(2, 0) = 1.0;  // x ↔ z
  for (int k = 1; k <= 3; ++k) {  // γ = 0.05, 0.10, 0.15 (the perfect crystal buckles near γ = 0.2)
    const StressAverage su = upper.advance(Gu, dt, 5000), sl = lower.advance(Gl, dt, 5000);
    const Mat3 mirrored = P * (su.contact + su.reynolds) * P, s_lower = sl.contact + sl.reynolds;
    ASSERT_EQ(su.contacts, sl.contacts);
    EXPECT_LT((s_lower - mirrored).norm(), tolerance * mirrored.norm()) << "at γ = " << rate * lower.time();
    EXPECT_GT(sl.contact(0, 2), 0.0);  // shear stress has the sign of the shear rate, as for ∂v_x/∂z
    EXPECT_GT(su.contact(0, 2), 0.0);
    // The check has power: dropping the spin (Q = I) hands back σ of the upper
    // shear unmirrored, by γ = 0.15 (σ_zz − σ_xx ≈ 0.1 MPa) far off.
    if (k == 3) {
      EXPECT_GT((su.contact + su.reynolds - mirrored).norm(), 20 * 2e-3 * mirrored.norm());
    }

    Mat3 F = Mat3::Identity();
    F(2, 0) = rate * lower.time();
    const Eigen::HouseholderQR<Mat3> qr(F * pk.lattice);
    Mat3 R = qr.matrixQR().triangularView<Eigen::Upper>(), Q = qr.householderQ();
    for (int i = 0; i < 3; ++i)
      if (R(i, i) < 0) R.row(i) *= -1.0, Q.col(i) *= -1.0;
    // Q L ← exp(G dt) Q L (exact_frame_step): round-off of 15000 steps, measured 1e-14
    // (the first-order (I + U'dt) L of before drifted t dt γ̇² L = 2e-6 m).
    EXPECT_LT((lower.lattice() - R).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((lower.rotation() - Q).cwiseAbs().maxCoeff(), 1e-12);
  }
}

// Normal forces only: the frame dynamics (SLLOD with Coriolis, exact drift)
// make the turning run the mirror image to round-off (measured 2.8e-13).
TEST(LatticeMotion, LowerTriangleShearIsTheMirrorImageOfUpperShearToRoundOff) {
  RveParams prm;
  prm.contact.tangential = "none";
  expect_lower_shear_mirrors_upper(prm, 1e-10);
}

// With the incremental tangential spring the two differ by what that law
// leaves out in a turning frame: the spring rotates onto the new tangent plane
// but not about the normal (twist), and the contact-point velocity of a pair
// turning with the frame differs from the lab formula by δ w' × n. Measured
// 3.0e-4 (5.6e-4 before the Coriolis terms); 1e-3 leaves room.
TEST(LatticeMotion, LowerTriangleShearIsTheMirrorImageOfUpperShear) {
  expect_lower_shear_mirrors_upper(RveParams{}, 1e-3);
}

// The Verlet skin is a cost knob, not physics: with a skin that rebuilds the
// list nearly every step and one that rebuilds every few hundred, a dense
// frictional packing under shear + lower shear (turning frame) + compression
// follows the same trajectory to round-off. A missed contact or a tangential
// spring lost at a rebuild would show at once (springs ~ μ f_n).
TEST(LatticeMotion, ResultsDoNotDependOnTheVerletSkin) {
  Packing pk = random_packing(200, 1.6, 0.19, 0.28, 2650.0, 5);
  for (auto& r : pk.particles.radius.edit()) r *= 1.1;  // start in contact: ~140 contacts
  Mat3 G = Mat3::Zero();
  G(0, 2) = 2.0, G(1, 0) = 0.7, G(2, 2) = -0.2;
  RveParams thin, thick;
  thin.skin = 0.0005;  // m
  thick.skin = 0.05;
  Rve a(thin, pk.particles, pk.lattice), b(thick, pk.particles, pk.lattice);
  for (int k = 0; k < 5; ++k) {
    const StressAverage sa = a.advance(G, 2e-5, 1000), sb = b.advance(G, 2e-5, 1000);
    ASSERT_GT(sa.contacts, 50u);
    EXPECT_EQ(sa.contacts, sb.contacts);
    // Pair order differs, so sums round differently; chaos grows that from 1e-16
    // to ~1e-14 over 0.1 s (measured); 1e-10 leaves room and still catches any slip.
    EXPECT_LT((sa.contact - sb.contact).norm(), 1e-10 * sa.contact.norm()) << "at t = " << a.time();
    for (std::size_t i = 0; i < a.particles().size(); ++i)
      ASSERT_LT((a.particles().x[i] - b.particles().x[i]).norm(), 1e-10) << "particle " << i;
    EXPECT_EQ(a.state().history.size(), b.state().history.size());
  }
  EXPECT_GT(a.neighbour_builds(), 20 * b.neighbour_builds());  // the two really differ
}

}  // namespace
}  // namespace talus::dem
