// SLLOD dynamics in the turning RVE frame (design.md "Motion", "RVE frame"):
// the mean flow is exact for a free particle, the lab history alone fixes the
// lab stress (objectivity), and the peculiar velocity survives a change of G.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include <Eigen/Geometry>
#include <unsupported/Eigen/MatrixFunctions>

#include "dem/packing.hpp"
#include "dem/rve.hpp"

namespace talus::dem {
namespace {

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

// Distance of `d` from the nearest vector of the lattice with basis A (columns), m.
double off_lattice(const Mat3& A, const Vec3& d) {
  const Vec3 n = A.fullPivLu().solve(d);
  return (A * (n - n.array().round().matrix())).norm();
}

// Lab flow of a free particle, ẋ = c + G x, ċ = −G c, over dt: exp of the
// 6×6 generator [[G, I], [0, −G]] (Eigen's Padé exponential, not the RVE's).
Mat6 lab_flow(const Mat3& G, double dt) {
  Mat6 K = Mat6::Zero();
  K.topLeftCorner<3, 3>() = G;
  K.topRightCorner<3, 3>() = Mat3::Identity();
  K.bottomRightCorner<3, 3>() = -G;
  return (K * dt).exp();
}

// A small sphere at x with peculiar velocity c and a partner far off with −c
// (no net momentum, so the drift removal takes nothing), in a 3 m box, no damping.
Rve free_pair(const Vec3& x, const Vec3& c) {
  Particles p;
  p.add(x, 0.1, 2650.0);
  p.add(Vec3(-1.1, 1.2, -1.0), 0.1, 2650.0);
  p.v[0] = c;
  p.v[1] = -c;
  RveParams prm;
  prm.damping = 0.0;
  return Rve(prm, p, Mat3(Vec3(3.0, 3.0, 3.0).asDiagonal()));
}

// Histories G(call) of 40 calls × 50 steps: spin, lower shear, GG ≠ 0, and one new G per call.
std::vector<std::pair<const char*, std::function<Mat3(int)>>> histories() {
  Mat3 spin = Mat3::Zero(), lower = Mat3::Zero(), general;
  spin(0, 2) = 2.0, spin(2, 0) = -2.0;
  lower(2, 0) = 1.5;
  general << -0.3, 0.4, 1.5, 0.0, 0.2, -0.6, 0.9, 0.3, 0.1;  // (GG ≠ 0, W' ≠ 0, tr G = 0)
  return {{"spin", [=](int) { return spin; }},
          {"lower shear", [=](int) { return lower; }},
          {"general (GG != 0)", [=](int) { return general; }},
          {"new G every call", [=](int k) {
             Mat3 G;
             G << std::sin(k), std::cos(2 * k), 1.0, -0.5 * std::cos(k), 0.3 * std::sin(3 * k), 0.2,
                 0.8 * std::cos(k), -0.4, -std::sin(k);
             return Mat3(1.5 * G);
           }}};
}

// A free particle with c = 0 stays on the mean flow x = F(t) x0 (F the product
// of exp(G dt)) to round-off, for any G(t); with c ≠ 0 it follows the lab
// SLLOD flow: c exactly (round-off), x to the O(dt²) of the drift's dt Rᵀ c term.
TEST(Sllod, FreeParticleFollowsTheMeanFlowForAnyVelocityGradientHistory) {
  const double dt = 1e-3;
  const Vec3 x0(0.4, -0.3, 0.25), c0(0.3, -0.2, 0.5);
  for (const auto& [name, G_of] : histories()) {
    Rve on_flow = free_pair(x0, Vec3::Zero()), moving = free_pair(x0, c0);
    Mat3 F = Mat3::Identity();
    Vec6 y;
    y << x0, c0;
    double worst_c = 0.0;
    for (int k = 0; k < 40; ++k) {
      const Mat3 G = G_of(k);
      on_flow.advance(G, dt, 50);
      moving.advance(G, dt, 50);
      const Mat3 step = (G * dt).exp();
      const Mat6 flow = lab_flow(G, dt);
      for (int s = 0; s < 50; ++s) F = step * F, y = flow * y;
      const Mat3 A = on_flow.rotation() * on_flow.lattice();  // the lab lattice F L0 (re-based or not)
      ASSERT_LT(off_lattice(A, on_flow.rotation() * on_flow.particles().x[0] - F * x0), 1e-11) << name << " call " << k;
      EXPECT_EQ(on_flow.particles().v[0], Vec3::Zero()) << name;  // c = 0 is kept exactly
      ASSERT_EQ(moving.contact_count(), 0u) << name;  // free: the two never meet
      const Vec3 c_lab = moving.rotation() * moving.particles().v[0];
      worst_c = std::max(worst_c, (c_lab - y.tail<3>()).norm() / y.tail<3>().norm());
      // x: local error |G|² dt³ |c| / 6 per step, ~1e-8 m after 2000 steps here.
      EXPECT_LT(off_lattice(moving.rotation() * moving.lattice(), moving.rotation() * moving.particles().x[0] -
                                                                      y.head<3>()),
                1e-6)
          << name << " call " << k;
    }
    EXPECT_LT(worst_c, 1e-12) << name;  // exact per step: round-off of 2000 products
    EXPECT_LT((on_flow.deformation_gradient() - F).cwiseAbs().maxCoeff(), 1e-10) << name;
  }
}

// A dense frictional packing and its copy rotated by R (initial frame Q0 = R,
// the same frame-components state) under G and R G Rᵀ: lab stresses σ and
// R σ Rᵀ at every step of a rotation-heavy history (lower shear, then spin +
// shear), from rest in the lab.
TEST(Sllod, RotatedCopyUnderTheRotatedHistoryGivesTheRotatedStressEveryStep) {
  Packing pk = random_packing(200, 1.6, 0.19, 0.28, 2650.0, 5);
  for (auto& r : pk.particles.radius.edit()) r *= 1.1;  // start in contact: ~140 contacts
  const Mat3 R = Eigen::AngleAxisd(0.9, Vec3(1.0, -2.0, 0.5).normalized()).toRotationMatrix();
  RveParams prm;
  prm.contact.normal_damping = 30.0;
  Rve a(prm, pk.particles, pk.lattice), b(prm, pk.particles, pk.lattice, R);
  Mat3 lower = Mat3::Zero(), spin_shear = Mat3::Zero();
  lower(2, 0) = 2.0;
  spin_shear(0, 1) = 3.0, spin_shear(1, 0) = -4.0, spin_shear(1, 2) = 1.0;
  a.set_at_rest_in_lab(lower);
  b.set_at_rest_in_lab(R * lower * R.transpose());
  double worst = 0.0;
  for (int step = 0; step < 3000; ++step) {
    const Mat3 G = step < 1500 ? lower : spin_shear;
    const StressAverage sa = a.advance(G, 2e-5, 1), sb = b.advance(R * G * R.transpose(), 2e-5, 1);
    ASSERT_GT(sa.contacts, 50u);
    ASSERT_EQ(sa.contacts, sb.contacts);
    const Mat3 expected = R * (sa.contact + sa.reynolds) * R.transpose();
    worst = std::max(worst, (sb.contact + sb.reynolds - expected).norm() / expected.norm());
  }
  // Both integrate the same frame equations; G' = Qᵀ G Q rounds differently
  // (1e-16) and the contacts amplify it: measured 2e-13 after 3000 steps.
  EXPECT_LT(worst, 1e-10);
  EXPECT_LT((b.rotation() - R * a.rotation()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((b.deformation_gradient() - R * a.deformation_gradient() * R.transpose()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT((a.rotation() - Mat3::Identity()).norm(), 0.1);  // the frame did turn
}

// The state is c: when G changes between calls (a shear reversal), the Reynolds
// stress −Σ m c⊗c / V does not jump, and a free particle keeps its c.
TEST(Sllod, PeculiarVelocityIsKeptWhenTheVelocityGradientChanges) {
  Packing pk = fcc_packing(3, 1.0, 0.2, 2650.0);
  Mat3 G = Mat3::Zero();
  G(0, 2) = 2.0;
  Rve rve(RveParams{}, pk.particles, pk.lattice);
  rve.set_at_rest_in_lab(G);
  rve.advance(G, 3.688e-5, 3000);
  const Rve::State s = rve.state();
  Rve forward = Rve::restore(rve.params(), s), reversed = Rve::restore(rve.params(), s);
  const StressAverage f = forward.measure(G), r = reversed.measure(-G);
  EXPECT_EQ(f.reynolds, r.reynolds);
  EXPECT_GT(f.kinetic_energy, 0.0);  // the packing does fluctuate: not a trivial zero
  EXPECT_EQ(forward.particles().v, reversed.particles().v);
}

}  // namespace
}  // namespace talus::dem
