// Two-sphere collisions against the analytic Hertz solution, and contact
// history carried across a wrap.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "dem/rve.hpp"

namespace talus::dem {
namespace {

RveParams elastic_hertz() {
  RveParams p;
  p.damping = 0.0;  // no global damping: energy must be conserved
  p.contact.normal = "hertz";
  p.contact.kn = 2e7;
  p.contact.tangential = "none";
  return p;
}

TEST(TwoSpheres, HeadOnHertzCollisionMatchesAnalyticSolution) {
  const double r = 0.1, v0 = 1.0, dt = 1e-6;
  Particles p;
  p.add(Vec3(-0.1005, 0, 0), r, 2650.0);
  p.add(Vec3(0.1005, 0, 0), r, 2650.0);
  p.v[0] = Vec3(0.5 * v0, 0, 0);
  p.v[1] = Vec3(-0.5 * v0, 0, 0);
  const double m = p.mass[0], m_star = 0.5 * m, kn = 2e7;
  Rve rve(elastic_hertz(), p, Mat3::Identity() * 2.0);
  const Mat3 G = Mat3::Zero();

  auto overlap = [&] { return 2 * r - (rve.particles().x[1] - rve.particles().x[0]).norm(); };
  auto energy = [&] {
    const auto& q = rve.particles();
    const double d = std::max(0.0, overlap());
    return 0.5 * m * (q.v[0].squaredNorm() + q.v[1].squaredNorm()) + 0.4 * kn * std::pow(d, 2.5);
  };
  const double e0 = energy();
  double peak = 0.0, worst_energy = 0.0;
  int in_contact = 0;
  for (int step = 0; step < 20000; ++step) {
    rve.advance(G, dt, 1);
    const double d = overlap();
    peak = std::max(peak, d);
    if (d > 0) ++in_contact;
    worst_energy = std::max(worst_energy, std::abs(energy() - e0));
  }
  // δ_max = (5 m* v0² / (4 k_n))^(2/5); t_c = 2 (δ_max/v0) ∫0^1 (1 - s^{5/2})^{-1/2} ds,
  // the integral being (2/5) B(2/5, 1/2).
  const double delta_max = std::pow(5.0 * m_star * v0 * v0 / (4.0 * kn), 0.4);
  const double integral = 0.4 * std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);
  const double t_c = 2.0 * delta_max / v0 * integral;
  ASSERT_GT(in_contact, 0);
  // The peak is sampled every dt near a maximum: error ~ (v dt)^2 / δ, far below 1e-4.
  EXPECT_NEAR(peak, delta_max, 1e-4 * delta_max);
  // Duration counted in whole steps: within two steps.
  EXPECT_NEAR(in_contact * dt, t_c, 2.0 * dt);
  EXPECT_NEAR(t_c, 3.21 * std::pow(m_star / kn, 0.4) * std::pow(v0, -0.2), 5e-3 * t_c);  // the brief's 3.21 is 3.218 rounded
  // Velocity Verlet conserves energy to O(dt²): relative 1e-6 is generous.
  EXPECT_LT(worst_energy, 1e-6 * e0);
  EXPECT_NEAR(rve.particles().v[0].x(), -0.5 * v0, 1e-6);  // elastic rebound
}

// A pair in contact (sliding tangentially) crosses the x face while one of the
// two wraps and the other not: the tangential spring must carry over exactly
// as in the same run placed in the middle of the box (translation invariance).
TEST(TwoSpheres, TangentialHistorySurvivesAWrap) {
  auto run = [](double x0, bool& wrapped) {
    RveParams prm;
    prm.damping = 0.0;
    prm.contact.tangential = "history";
    Particles p;
    p.add(Vec3(x0, 0, -0.0995), 0.1, 2650.0);
    p.add(Vec3(x0 + 0.02, 0, 0.0975), 0.1, 2650.0);
    p.v[0] = Vec3(1.0, 0.05, 0);
    p.v[1] = Vec3(1.0, -0.05, 0);
    Rve rve(prm, p, Mat3::Identity() * 1.0);
    wrapped = false;
    for (int s = 0; s < 200; ++s) {
      rve.advance(Mat3::Zero(), 1e-5, 1);
      if (rve.particles().x[1].x() < 0 && rve.particles().x[0].x() > 0) wrapped = true;  // one wrapped, not the other
    }
    return rve;
  };
  bool wrapped_mid = false, wrapped_face = false;
  const Rve mid = run(-0.01, wrapped_mid);
  const Rve face = run(0.5 - 0.02 - 0.001, wrapped_face);
  EXPECT_FALSE(wrapped_mid);
  EXPECT_TRUE(wrapped_face);
  const auto hm = mid.state().history, hf = face.state().history;
  ASSERT_EQ(hm.size(), 1u);
  ASSERT_EQ(hf.size(), 1u);
  EXPECT_GT(hm[0].force.norm(), 1.0);  // a real spring, not a trivial zero
  // Same physics up to the round-off of positions that differ by ~0.5 m.
  EXPECT_LT((hm[0].force - hf[0].force).norm(), 1e-7 * hm[0].force.norm());
  for (int k = 0; k < 2; ++k) {
    EXPECT_LT((mid.particles().v[k] - face.particles().v[k]).norm(), 1e-9);
    EXPECT_LT((mid.particles().omega[k] - face.particles().omega[k]).norm(), 1e-7);
  }
}

// The start-up check takes the Hertz stiffness at δ = 5 % of d. A 10 m/s
// head-on collision overlaps 8 % (δ_max = (5 m* v²/4 k_n)^{2/5} = 16 mm), where
// 0.9 of that step is unstable: unchecked, the spheres rebounded with 3000
// times their kinetic energy. advance() must stop instead, and must not at a
// step that resolves the collision.
TEST(TwoSpheres, HardCollisionPastTheStartUpOverlapStopsInsteadOfGainingEnergy) {
  const double v0 = 10.0;
  Particles p;
  p.add(Vec3(-0.15, 0, 0), 0.1, 2650.0);
  p.add(Vec3(0.15, 0, 0), 0.1, 2650.0);
  p.v[0] = Vec3(0.5 * v0, 0, 0);
  p.v[1] = Vec3(-0.5 * v0, 0, 0);
  const double ke0 = 0.25 * p.mass[0] * v0 * v0;
  {
    Rve rve(elastic_hertz(), p, Mat3::Identity() * 2.0);
    const double dt = 0.9 * rve.critical_time_step();  // accepted at start
    try {
      rve.advance(Mat3::Zero(), dt, 200);
      const auto& q = rve.particles();
      const double ke = 0.5 * q.mass[0] * (q.v[0].squaredNorm() + q.v[1].squaredNorm());
      ADD_FAILURE() << "no stop; kinetic energy after the collision / before = " << ke / ke0;
    } catch (const RveError& e) {
      EXPECT_NE(std::string(e.what()).find("unstable"), std::string::npos) << e.what();
      EXPECT_EQ(rve.steps(), 0u);  // reset to the start of the advance
    }
  }
  {
    Rve rve(elastic_hertz(), p, Mat3::Identity() * 2.0);
    const double dt = 0.05 * rve.critical_time_step();  // ~40 steps per contact
    EXPECT_NO_THROW(rve.advance(Mat3::Zero(), dt, 600));  // 0.08 s: one collision, not the next through the images
    const auto& q = rve.particles();
    const double ke = 0.5 * q.mass[0] * (q.v[0].squaredNorm() + q.v[1].squaredNorm());
    EXPECT_NEAR(ke / ke0, 1.0, 1e-2);  // elastic rebound, Verlet error O((dt/t_c)²) ~ 1e-3
    EXPECT_LT(q.v[0].x(), 0.0);        // it did collide and rebound
  }
}

}  // namespace
}  // namespace talus::dem
