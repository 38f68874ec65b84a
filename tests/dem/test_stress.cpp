// Homogenised stress of hand-built configurations (paper Eqs. 20-21 as in design.md).
#include <gtest/gtest.h>

#include <cmath>

#include "dem/packing.hpp"
#include "dem/rve.hpp"
#include "same_state.hpp"

namespace talus::dem {
namespace {

TEST(Stress, StaticContactsGiveHandComputedContactStress) {
  // Linear springs k_n = 1e5 N/m, r = 0.1 m: an overlap of 0.01 m carries 1000 N.
  RveParams prm;
  prm.contact.normal = "linear";
  prm.contact.kn = 1e5;
  Mat3 L = Mat3::Identity();
  L(0, 2) = 0.3;  // tilted a3: one contact goes through the +a3 image
  Particles p;
  auto add = [&](double x, double y, double z) { p.add(Vec3(x, y, z), 0.1, 2650.0); };
  add(0, 0, 0);        // A
  add(0.19, 0, 0);     // B: A-B along x, δ = 0.01
  add(0, 0.18, 0);     // C: A-C along y, δ = 0.02
  const Vec3 F(-0.3, -0.3, -0.3), u = Vec3(1, 1, 1).normalized();
  add(F.x(), F.y(), F.z());  // F
  const Vec3 Gp = F + 0.19 * u;
  add(Gp.x(), Gp.y(), Gp.z());  // G: F-G along (1,1,1), δ = 0.01
  add(0.1, 0.2, 0.45);          // D
  add(-0.2, 0.2, -0.36);        // E: E + a3 = D + 0.19 ẑ, δ = 0.01 through the image
  Rve rve(prm, p, L);
  const StressAverage s = rve.measure(Mat3::Zero());
  EXPECT_EQ(s.contacts, 4u);
  // σ = (1/V) Σ l ⊗ f, V = 1 m³: A-B −0.19·1000 xx, A-C −0.18·2000 yy,
  // F-G −190 u⊗u, D-E −0.19·1000 zz.
  Mat3 expected = Mat3::Zero();
  expected(0, 0) = -190.0;
  expected(1, 1) = -360.0;
  expected(2, 2) = -190.0;
  expected += -190.0 * u * u.transpose();
  // Round-off of overlaps computed from positions of O(1): 1e-9 Pa on 500 Pa.
  EXPECT_LT((s.contact - expected).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT(s.reynolds.cwiseAbs().maxCoeff(), 1e-300);  // all at rest: exactly zero
  // The image of E sits above D: D is pushed down (−z), E up; 1e-6 N is round-off.
  EXPECT_NEAR(rve.particles().force[5].z(), -1000.0, 1e-6);
  EXPECT_NEAR(rve.particles().force[6].z(), 1000.0, 1e-6);
}

TEST(Stress, ReynoldsStressOfPrescribedFluctuations) {
  // Two spheres apart, moving with the imposed shear U x plus ±(a, 0, b):
  // σ_R = −(1/V) Σ m u⊗u = −(2m/V) [[a², 0, ab], [0, 0, 0], [ab, 0, b²]].
  const double a = 0.3, b = -0.2, gamma = 0.5;
  Mat3 G = Mat3::Zero();
  G(0, 2) = gamma;
  Particles p;
  p.add(Vec3(0.3, 0.1, 0.4), 0.1, 2650.0);
  p.add(Vec3(-0.4, -0.2, -0.3), 0.1, 2650.0);
  for (int k = 0; k < 2; ++k) p.v[k] = (k == 0 ? 1.0 : -1.0) * Vec3(a, 0, b);  // peculiar c: lab v = G x + c
  const Mat3 L = Mat3::Identity() * 1.5;
  Rve rve(RveParams{}, p, L);
  const StressAverage s = rve.measure(G);
  const double m = p.mass[0], V = 1.5 * 1.5 * 1.5;
  Mat3 expected = Mat3::Zero();
  expected(0, 0) = a * a, expected(0, 2) = expected(2, 0) = a * b, expected(2, 2) = b * b;
  expected *= -2.0 * m / V;
  EXPECT_LT((s.reynolds - expected).cwiseAbs().maxCoeff(), 1e-12 * m);  // round-off
  EXPECT_NEAR(s.kinetic_energy, m * (a * a + b * b), 1e-12 * m);
  EXPECT_EQ(s.contacts, 0u);
}

// SubstepStress::last sums only a call's last substep: the RVE must run bitwise as with the
// means (the stress handed back, every field of the state), and its StressAverage must be
// that last substep's split, which a copy advanced n - 1 substeps and then one (whose mean
// over one substep is that substep) gives independently. A sheared, compressed FCC packing
// with friction and dashpots under a lab grad v with a lower-triangle part (a turning frame),
// 5 calls of 37 substeps: drift removals (every 100 steps) fall inside calls.
TEST(Stress, LastSubstepSumsLeaveTheRunBitwiseAndGiveTheLastSubstep) {
  RveParams prm;
  prm.contact.kn = 2e7, prm.contact.kt = 2e6, prm.contact.friction = 0.3, prm.contact.normal_damping = 5.0;
  Packing pk = fcc_packing(3, 0.9, 0.2, 2650.0, 0.003, 7);
  for (auto& r : pk.particles.radius.edit()) r *= 1.08;  // neighbours 0.212 apart: in contact (mass, inertia kept)
  Mat3 G = Mat3::Zero();
  G(0, 0) = -0.2, G(0, 1) = 2.0, G(1, 0) = -0.5, G(1, 1) = 0.1;
  const double dt = 2e-5;
  const int n = 37;
  Rve mean(prm, pk.particles, pk.lattice), last = mean, split = mean;
  for (int call = 0; call < 5; ++call) {
    const StressAverage a = mean.advance(G, dt, n);
    const StressAverage b = last.advance(G, dt, n, SubstepStress::last);
    split.advance(G, dt, n - 1, SubstepStress::last);
    const StressAverage c = split.advance(G, dt, 1);
    EXPECT_TRUE(test::same_bits(a.last, b.last)) << "call " << call;
    EXPECT_TRUE(test::same_bits(b.last, c.last)) << "call " << call;
    EXPECT_TRUE(test::same_bits(b.contact, c.contact)) << "call " << call;
    EXPECT_TRUE(test::same_bits(b.reynolds, c.reynolds)) << "call " << call;
    EXPECT_EQ(b.scatter, Mat3::Zero());  // one substep has no spread
    EXPECT_EQ(b.steps, n);
    EXPECT_GT(a.contacts, 0u);
    EXPECT_GT(a.scatter.norm(), 0.0);  // the means did vary over the call: the two modes differ
    EXPECT_FALSE(test::same_bits(a.contact, b.contact));
  }
  test::expect_same_state(mean.state(), last.state());
}

}  // namespace
}  // namespace talus::dem
