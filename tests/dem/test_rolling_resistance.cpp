// The rolling-resistance kernel (Ai et al. 2011, model C) on its own, against the
// closed forms of an elastic-perfectly-plastic spring under an imposed relative spin.
#include <gtest/gtest.h>

#include <cmath>

#include "dem/contact/normal_linear.hpp"
#include "dem/contact/rolling_resistance.hpp"

namespace talus::dem::contact {
namespace {

// The seed's spheres (d = 0.2 m) under the seed's linear-law stiffness and a rolling μ_r.
struct RollingPair {
  double ri = 0.1, rj = 0.1, kn = 2.0e7, mu_r = 0.1, fn = 500.0, dt = 1e-5;
  double Rr() const { return rolling_radius(ri, rj); }
  double kr() const { return rolling_stiffness(mu_r, kn, Rr()); }
  double cap() const { return mu_r * Rr() * fn; }
  double yield_angle() const { return cap() / kr(); }
};

TEST(RollingResistance, RadiusAndStiffnessOfDesign) {
  const RollingPair p;
  EXPECT_DOUBLE_EQ(p.Rr(), 0.05);                                   // r r / 2r for equal spheres
  EXPECT_DOUBLE_EQ(rolling_radius(0.1, 0.3), 0.1 * 0.3 / 0.4);
  EXPECT_DOUBLE_EQ(p.kr(), 2.25 * 2.0e7 * 0.01 * 0.0025);           // 2.25 k_n μ_r² R_r² = 1125 N m/rad
  EXPECT_DOUBLE_EQ(rolling_dashpot(0.5, 2.0, 8.0), 0.5 * 2.0 * 4.0);  // η_r 2 √(I_r k_r)
}

TEST(RollingResistance, SmallImposedSpinGivesMinusKrTheta) {
  const RollingPair p;
  const RollingSpring law{p.mu_r};
  const Vec3 n(0, 0, 1), spin(0.3, -0.2, 0.0);  // ω_i − ω_j on the tangent plane, rad/s
  Vec3 spring = Vec3::Zero(), m = Vec3::Zero();
  const int steps = 100;  // θ = 100 · 1e-5 · 0.36 rad = 3.6e-4 rad < the yield angle 2.2e-3 rad
  ASSERT_LT(steps * p.dt * spin.norm(), p.yield_angle());
  for (int k = 0; k < steps; ++k) m = law.torque(spring, n, spin, p.kr(), p.Rr(), p.fn, 0.0, p.dt);
  const Vec3 expected = -p.kr() * (steps * p.dt) * spin;
  EXPECT_LT((m - expected).norm(), 1e-12 * expected.norm()) << m.transpose();  // sums of equal increments
  EXPECT_EQ(spring, m);                    // the torque is the spring (no dashpot)
  EXPECT_NEAR(RollingSpring::energy(spring, p.kr()), 0.5 * p.kr() * std::pow(steps * p.dt * spin.norm(), 2),
              1e-12 * RollingSpring::energy(spring, p.kr()));
}

TEST(RollingResistance, CapKeepsTheDirectionAndTwistIsFree) {
  const RollingPair p;
  const RollingSpring law{p.mu_r};
  const Vec3 n(0, 0, 1), spin(0.3, 0.4, 7.0);  // a twist of 7 rad/s about n is not rolling
  Vec3 spring = Vec3::Zero(), m;
  for (int k = 0; k < 2000; ++k) m = law.torque(spring, n, spin, p.kr(), p.Rr(), p.fn, 0.0, p.dt);
  ASSERT_GT(2000 * p.dt * 0.5, p.yield_angle());  // well past the cap
  EXPECT_NEAR(m.norm(), p.cap(), 1e-12 * p.cap());  // |M_r| = μ_r R_r f_n
  EXPECT_LT((m / m.norm() + Vec3(0.6, 0.8, 0.0)).norm(), 1e-12);  // opposes the rolling part only
  EXPECT_EQ(m.dot(n), 0.0);
  // A pure twist leaves an empty spring empty.
  Vec3 twist_spring = Vec3::Zero();
  EXPECT_EQ(law.torque(twist_spring, n, Vec3(0, 0, 5), p.kr(), p.Rr(), p.fn, 0.0, p.dt), Vec3::Zero());
  // An open contact (f_n = 0) has no rolling torque left.
  EXPECT_EQ(law.torque(spring, n, spin, p.kr(), p.Rr(), 0.0, 0.0, p.dt).norm(), 0.0);
}

// Rolling forward to 3 θ_y and back to 0: the elastic-perfectly-plastic loop. The work of
// the relative rotation on the contact, −∫ M·dθ, is what the spring stores at the end (at
// +cap: cap θ_y / 2) plus the plastic work cap (2 θ_y + θ_y) of the two sliding stretches.
TEST(RollingResistance, LoadUnloadLoopDissipatesThePlasticWork) {
  const RollingPair p;
  const RollingSpring law{p.mu_r};
  const Vec3 n(0, 0, 1), axis(1, 0, 0);
  const double ty = p.yield_angle();
  const int per_yield = 10000;
  const double rate = ty / (per_yield * p.dt);  // θ_y in 10^4 steps
  Vec3 spring = Vec3::Zero(), m_old = Vec3::Zero();
  double work = 0.0;
  auto roll = [&](double sign, int steps) {
    for (int k = 0; k < steps; ++k) {
      const Vec3 w = sign * rate * axis;
      const Vec3 m = law.torque(spring, n, w, p.kr(), p.Rr(), p.fn, 0.0, p.dt);
      work -= 0.5 * (m_old + m).dot(w * p.dt);  // trapezoid over the step
      m_old = m;
    }
  };
  roll(+1.0, 3 * per_yield);
  EXPECT_NEAR(spring[0], -p.cap(), 1e-9 * p.cap());
  roll(-1.0, 3 * per_yield);
  EXPECT_NEAR(spring[0], +p.cap(), 1e-9 * p.cap());  // unloaded elastically over 2 θ_y, then slid back
  const double expected = 0.5 * p.cap() * ty + 3.0 * p.cap() * ty;
  // The trapezoid is off by one step at each of the three kinks: O(1/per_yield) relative.
  EXPECT_NEAR(work, expected, 1e-3 * expected);
  EXPECT_NEAR(RollingSpring::energy(spring, p.kr()), 0.5 * p.cap() * ty, 1e-9 * p.cap() * ty);
}

TEST(RollingResistance, SpringTurnsWithTheTangentPlane) {
  const RollingPair p;
  const RollingSpring law{p.mu_r};
  Vec3 spring(-2.0, 1.0, 0.0);  // on the plane of n = z
  const double a = 0.1;         // the normal turns by 0.1 rad about y
  const Vec3 n(std::sin(a), 0.0, std::cos(a));
  const Vec3 m = law.torque(spring, n, Vec3::Zero(), p.kr(), p.Rr(), p.fn, 0.0, p.dt);
  EXPECT_NEAR(m.norm(), std::sqrt(5.0), 1e-12);  // magnitude kept
  EXPECT_NEAR(m.dot(n), 0.0, 1e-12);             // on the new tangent plane
  EXPECT_NEAR(m[1], 1.0 / std::sqrt(std::pow(2.0 * std::cos(a), 2) + 1.0) * std::sqrt(5.0), 1e-12);
}

TEST(RollingResistance, DashpotActsBelowTheCapOnly) {
  const RollingPair p;
  const RollingSpring law{p.mu_r};
  const Vec3 n(0, 0, 1), spin(0.1, 0.0, 0.0);
  const double cr = 0.05;  // N m s/rad
  Vec3 spring = Vec3::Zero();
  const Vec3 m = law.torque(spring, n, spin, p.kr(), p.Rr(), p.fn, cr, p.dt);
  EXPECT_LT((m - (spring - cr * spin)).norm(), 1e-15);
  EXPECT_LT((spring + p.kr() * p.dt * spin).norm(), 1e-15);
  // At the cap the torque is the capped spring, whatever the dashpot.
  Vec3 full(-p.cap(), 0.0, 0.0);
  EXPECT_LT((law.torque(full, n, spin, p.kr(), p.Rr(), p.fn, cr, p.dt) - full).norm(), 1e-12 * p.cap());
  // dt = 0 (a measure() call): the spring acts but is not incremented.
  Vec3 kept(-1.0, 0.0, 0.0);
  law.torque(kept, n, spin, p.kr(), p.Rr(), p.fn, cr, 0.0);
  EXPECT_EQ(kept, Vec3(-1.0, 0.0, 0.0));
}

}  // namespace
}  // namespace talus::dem::contact
