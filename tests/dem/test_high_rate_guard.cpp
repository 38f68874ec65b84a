// High-rate guard: a particle that moves more than Rve::flow_step_limit r_min
// relative to the imposed flow U x in one step stops advance() with an RveError
// naming it, its speed and a time step; just below the limit it runs on.
#include <gtest/gtest.h>

#include <string>

#include "dem/packing.hpp"
#include "dem/rve.hpp"

namespace talus::dem {
namespace {

constexpr double r = 0.1, dt = 1e-4;

// One sphere alone in a 2 m box, no damping: it flies in a straight line
// (v the peculiar velocity c; lab velocity c + G x).
Rve lone_sphere(const Vec3& x, const Vec3& v) {
  Particles p;
  p.add(x, r, 2650.0);
  p.v[0] = v;
  RveParams prm;
  prm.damping = 0.0;
  return Rve(prm, p, Mat3(Vec3(2.0, 2.0, 2.0).asDiagonal()));
}

std::string error_of(Rve& rve, const Mat3& G, double step, int n) {
  try {
    rve.advance(G, step, n);
  } catch (const RveError& e) {
    return e.what();
  }
  return "";
}

TEST(HighRateGuard, BallisticSphereJustBelowTheLimitRunsAndJustAboveStops) {
  const double below = 0.99 * Rve::flow_step_limit * r / dt, above = 1.01 * Rve::flow_step_limit * r / dt;  // m/s
  Rve slow = lone_sphere(Vec3::Zero(), Vec3(below, 0, 0));
  EXPECT_EQ(error_of(slow, Mat3::Zero(), dt, 20), "");
  // Straight line: 20 steps of below dt = 0.495 m, no wrap in a 2 m box; the summed
  // steps round by a few ulp of 0.5 m: 1e-12 m.
  EXPECT_NEAR(slow.particles().x[0].x(), 20 * below * dt, 1e-12);

  Rve fast = lone_sphere(Vec3::Zero(), Vec3(0, 0, above));
  const Rve::State before = fast.state();
  const std::string e = error_of(fast, Mat3::Zero(), dt, 20);
  ASSERT_NE(e, "") << "a sphere moving 0.2525 r per step must stop the run";
  EXPECT_NE(e.find("particle 0"), std::string::npos) << e;
  EXPECT_NE(e.find("252.5 m/s"), std::string::npos) << e;  // its speed, %.4g
  // Suggested dt: half the step that moves it the limit, 0.5 * 0.025 m / 252.5 m/s.
  EXPECT_NE(e.find("at most 4.95e-05 s"), std::string::npos) << e;
  EXPECT_EQ(fast.steps(), before.steps);  // reset to the start of the advance
  EXPECT_EQ(fast.particles().x, before.particles.x);
  EXPECT_EQ(error_of(fast, Mat3::Zero(), 4.95e-5, 20), "");  // the suggested step runs
}

// The guard measures motion relative to U x, not absolute speed: a sphere
// carried by a 500 1/s shear at z = 0.9 m (450 m/s, 0.45 r per step) is fine,
// the same sphere at rest in that flow is not.
TEST(HighRateGuard, MotionIsMeasuredRelativeToTheImposedFlow) {
  Mat3 G = Mat3::Zero();
  G(0, 2) = 500.0;  // dv_x/dz, 1/s
  const Vec3 x(0, 0, 0.9);
  Rve carried = lone_sphere(x, Vec3::Zero());  // c = 0: on the mean flow
  EXPECT_EQ(error_of(carried, G, dt, 20), "");
  Rve at_rest = lone_sphere(x, Vec3::Zero());
  at_rest.set_at_rest_in_lab(G);  // c = −G x
  const std::string e = error_of(at_rest, G, dt, 20);
  EXPECT_NE(e.find("particle 0"), std::string::npos) << e;
  EXPECT_NE(e.find("450 m/s"), std::string::npos) << e;
}

// The seed 864 packing sheared at dv_x/dz = 5000 1/s with the seed dt: the top
// layer sits 0.9 m above the centre, 4500 m/s against the flow, 0.17 m per step.
// Without the guard this ran on with exit 0 and fluctuation energies of 1e10-1e12 J.
TEST(HighRateGuard, AbsurdShearRateOfTheSeedPackingStops) {
  Packing pk = fcc_packing(6, 2.0, 0.2, 2650.0);
  Rve rve(RveParams{}, pk.particles, pk.lattice);
  Mat3 G = Mat3::Zero();
  G(0, 2) = 5000.0;
  rve.set_at_rest_in_lab(G);
  const std::string e = error_of(rve, G, 3.688e-5, 100);
  EXPECT_NE(e.find("particle "), std::string::npos) << e;
  EXPECT_NE(e.find("relative to the imposed flow"), std::string::npos) << e;
  EXPECT_EQ(rve.steps(), 0u);
  // The seed rate, 0.5 1/s, 1e4 times gentler: far from the guard.
  Mat3 seed = Mat3::Zero();
  seed(0, 2) = 0.5;
  rve.set_at_rest_in_lab(seed);
  const StressAverage a = rve.advance(seed, 3.688e-5, 2000);
  EXPECT_LT(a.largest_flow_step, 0.01 * Rve::flow_step_limit * r);
}

}  // namespace
}  // namespace talus::dem
