// Rolling resistance wired into the RVE's pair loop: a touching pair given a relative
// spin, against the closed forms of rolling_resistance.hpp (Ai et al. 2011, model C).
#include <gtest/gtest.h>

#include <cmath>

#include "dem/contact/rolling_resistance.hpp"
#include "dem/rve.hpp"

namespace talus::dem {
namespace {

constexpr double kR = 0.1, kKn = 2.0e7, kDt = 1e-6;

// Two spheres overlapping by 0.2 mm along x, in a box far from its images, linear normal
// spring, no friction and no damping: the rolling torque is the only torque there is.
Rve rolling_pair(double mu_r, const Vec3& spin0, bool rolling = true) {
  RveParams prm;
  prm.energy_ledger = true;  // the rolling work is a ledger term (a diagnostic: off unless asked)
  prm.damping = 0.0;
  prm.contact.normal = "linear";
  prm.contact.kn = kKn;
  prm.contact.tangential = "none";
  if (rolling) prm.contact.rolling = "elastic_plastic", prm.contact.rolling_friction = mu_r;
  Particles p;
  p.add(Vec3(-0.0999, 0, 0), kR, 2650.0);
  p.add(Vec3(0.0999, 0, 0), kR, 2650.0);
  p.omega[0] = spin0;
  return Rve(prm, p, Mat3::Identity() * 2.0);
}

TEST(RollingPair, FirstStepTorqueIsMinusKrTimesTheRollingIncrement) {
  const double mu_r = 0.2;
  const Vec3 spin0(5.0, 0.0, 3.0);  // the x part twists about the normal: not rolling
  Rve rve = rolling_pair(mu_r, spin0);
  rve.advance(Mat3::Zero(), kDt, 1);
  // The first half kick had no torque to apply, so the pair loop saw ω'_0 − ω'_1 = spin0.
  const double Rr = contact::rolling_radius(kR, kR);
  const double kr = contact::rolling_stiffness(mu_r, kKn, Rr);
  const Vec3 expected(0.0, 0.0, -kr * kDt * 3.0);
  const auto& p = rve.particles();
  EXPECT_LT((p.torque[0] - expected).norm(), 1e-12 * expected.norm()) << p.torque[0].transpose();
  EXPECT_LT((p.torque[1] + expected).norm(), 1e-12 * expected.norm());  // −M_r on j
}

TEST(RollingPair, TorqueIsCappedAtMuRRrFnAndDoesNoWorkOnTranslation) {
  // μ_r = 0.5: the yield angle δ / (2.25 μ_r R_r) of a linear spring is 3.6e-3 rad here.
  const double mu_r = 0.5;
  const Vec3 spin0(0.0, 0.0, 40.0);
  Rve rolling = rolling_pair(mu_r, spin0), plain = rolling_pair(mu_r, spin0, false);
  const double Rr = contact::rolling_radius(kR, kR);
  const double kr = contact::rolling_stiffness(mu_r, kKn, Rr);
  bool capped = false;
  for (int s = 0; s < 400; ++s) {
    rolling.advance(Mat3::Zero(), kDt, 1);
    plain.advance(Mat3::Zero(), kDt, 1);
    const auto& p = rolling.particles();
    // No force from the rolling torque: both pairs move the same, bit for bit.
    ASSERT_EQ(p.x[0], plain.particles().x[0]);
    ASSERT_EQ(p.v[1], plain.particles().v[1]);
    ASSERT_EQ(p.force[0], plain.particles().force[0]);
    const double fn = p.force[0].norm();  // linear spring only: the normal force
    const double cap = mu_r * Rr * fn;
    ASSERT_LE(p.torque[0].norm(), cap * (1 + 1e-12));
    if (p.torque[0].norm() > cap * (1 - 1e-12)) capped = true;
    ASSERT_LT(p.torque[0][2], 0.0);  // resists the spin of particle 0
  }
  // The spin turns about 40 rad/s x 4e-4 s = 1.6e-2 rad, past the yield angle cap / k_r.
  const double fn = rolling.particles().force[0].norm();
  EXPECT_LT(mu_r * Rr * fn / kr, 0.5 * spin0.norm() * 400 * kDt);
  EXPECT_TRUE(capped);
  // The spins lost what the ledger booked as rolling work, to the integrator's O(dt²): the
  // residual is 1.1e-7 of it at this dt and 4.5e-7 at twice the dt (second order).
  const EnergyLedger& e = rolling.energy();
  EXPECT_GT(e.rolling, 0.0);
  EXPECT_NEAR(e.residual(), 0.0, 1e-6 * e.rolling);
}

TEST(RollingPair, RollingResistanceNeedsRotation) {
  RveParams prm;
  prm.contact.rolling = "elastic_plastic";
  prm.contact.rolling_friction = 0.1;
  prm.rotation = false;
  Particles p;
  p.add(Vec3::Zero(), kR, 2650.0);
  EXPECT_THROW(Rve(prm, p, Mat3::Identity() * 2.0), std::invalid_argument);
}

TEST(EffectSwitches, WithoutRotationTorquesTurnNobody) {
  // A frictional pair in oblique contact: its tangential force exerts torques.
  auto pair = [](bool rotation) {
    RveParams prm;
    prm.damping = 0.0;
    prm.rotation = rotation;
    Particles p;
    p.add(Vec3(0, 0, -0.0995), kR, 2650.0);
    p.add(Vec3(0.02, 0, 0.0975), kR, 2650.0);
    p.v[0] = Vec3(0.5, 0, 0);
    return Rve(prm, p, Mat3::Identity() * 1.0);
  };
  Rve on = pair(true), off = pair(false);
  for (int s = 0; s < 100; ++s) on.advance(Mat3::Zero(), kDt, 1), off.advance(Mat3::Zero(), kDt, 1);
  ASSERT_GT(off.particles().torque[0].norm(), 0.0);
  EXPECT_EQ(off.particles().omega[0], Vec3::Zero());
  EXPECT_EQ(off.particles().omega[1], Vec3::Zero());
  EXPECT_GT(on.particles().omega[0].norm(), 0.0);
}

TEST(EffectSwitches, WithoutReynoldsStressSigmaIsTheContactPart) {
  // Free spheres with peculiar velocities and no contacts: σ_R = −(1/V) Σ m c ⊗ c.
  auto gas = [](bool reynolds) {
    RveParams prm;
    prm.damping = 0.0;
    prm.reynolds_stress = reynolds;
    Particles p;
    p.add(Vec3(-0.5, 0, 0), kR, 2650.0);
    p.add(Vec3(0.5, 0, 0), kR, 2650.0);
    p.v[0] = Vec3(0.1, 0.2, 0);
    p.v[1] = Vec3(-0.1, -0.2, 0);
    return Rve(prm, p, Mat3::Identity() * 2.0);
  };
  Rve with = gas(true), without = gas(false);
  const StressAverage a = with.advance(Mat3::Zero(), kDt, 10), b = without.advance(Mat3::Zero(), kDt, 10);
  const double m = with.particles().mass[0], V = 8.0;
  EXPECT_NEAR(a.reynolds(0, 1), -2.0 * m * 0.1 * 0.2 / V, 1e-12 * m / V);
  EXPECT_EQ(b.reynolds, Mat3::Zero());
  EXPECT_EQ(b.contact, a.contact);
  EXPECT_EQ(b.kinetic_energy, a.kinetic_energy);
}

}  // namespace
}  // namespace talus::dem
