// Overlap guard (issue 6 §3): spheres pushed through each other, or a box
// squeezed below the solid volume, stop advance() with an RveError naming it,
// the RVE reset to the start of that advance().
#include <gtest/gtest.h>

#include <string>

#include "dem/packing.hpp"
#include "dem/rve.hpp"

namespace talus::dem {
namespace {

TEST(OverlapGuard, OverlapPastTheLimitStopsAndResets) {
  Particles p;
  p.add(Vec3(-0.04, 0, 0), 0.1, 2650.0);  // centres 0.08 m apart: δ = 0.12 m = 1.2 r
  p.add(Vec3(0.04, 0, 0), 0.1, 2650.0);
  Rve rve(RveParams{}, p, Mat3::Identity() * 2.0);
  const Rve::State before = rve.state();
  try {
    rve.advance(Mat3::Zero(), 1e-5, 10);
    FAIL() << "no stop";
  } catch (const RveError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("overlap of particles 0 and 1 reached 1.2"), std::string::npos) << m;
    EXPECT_NE(m.find("RVE reset to step 0"), std::string::npos) << m;
  }
  EXPECT_EQ(rve.steps(), before.steps);
  EXPECT_EQ(rve.particles().x, before.particles.x);
}

// The case: ∇v = −5 I at dt = 1e-5 on the seed packing wrote rows of
// porosity −39.7 before the thin-box stop. Now it stops while every row it
// returned has a porosity in (0, 1) and overlaps below the limit.
TEST(OverlapGuard, FastIsotropicCompressionStopsBeforeThePorosityLeavesZeroToOne) {
  const Packing pk = fcc_packing(6, 2.0, 0.2, 2650.0);
  Rve rve(RveParams{}, pk.particles, pk.lattice);
  const Mat3 G = -5.0 * Mat3::Identity();
  std::string message;
  try {
    for (int k = 0; k < 400; ++k) {
      rve.advance(G, 1e-5, 100);
      ASSERT_GT(rve.porosity(), 0.0);
      ASSERT_LT(rve.porosity(), 1.0);
    }
  } catch (const RveError& e) {
    message = e.what();
  }
  ASSERT_NE(message, "") << "no stop";
  EXPECT_TRUE(message.find("overlap of particles") != std::string::npos || message.find("porosity") != std::string::npos)
      << message;
  EXPECT_EQ(message.find("too thin"), std::string::npos) << message;  // caught before the thin-box stop
  EXPECT_GT(rve.porosity(), 0.0);
}

}  // namespace
}  // namespace talus::dem
