// Too-thin boxes stop with a named axis; state()/restore() and copies continue bitwise.
#include <gtest/gtest.h>

#include <string>

#include "dem/packing.hpp"
#include "dem/rve.hpp"

namespace talus::dem {
namespace {

TEST(RveState, TooThinBoxThrowsNamingTheAxisAndKeepsTheLastGoodStep) {
  Packing pk = fcc_packing(2, 1.0, 0.2, 2650.0);
  Rve rve(RveParams{}, pk.particles, pk.lattice);
  Mat3 G = Mat3::Zero();
  G(1, 1) = -2.0;  // squeeze y fast: 1 m → 2 r_c = 0.44 m within ~0.4 s
  const double dt = 1e-4;
  std::string message;
  try {
    for (int k = 0; k < 100; ++k) rve.advance(G, dt, 100);
    FAIL() << "no error";
  } catch (const RveError& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("along y"), std::string::npos) << message;
  // Last good step: the box still valid, and one more step would break it.
  EXPECT_GE(rve.lattice()(1, 1), 2.0 * rve.cutoff());
  EXPECT_LT(rve.lattice()(1, 1) * (1.0 - 2.0 * dt), 2.0 * rve.cutoff());
  EXPECT_NEAR(static_cast<double>(rve.steps()) * dt, rve.time(), 1e-12);  // summed dt: round-off
  EXPECT_NO_THROW(rve.advance(Mat3::Zero(), dt, 10));  // still usable
  // Other axes are named too.
  Rve thin(RveParams{}, pk.particles, pk.lattice);
  Mat3 Gz = Mat3::Zero();
  Gz(2, 2) = -2.0;
  try {
    thin.advance(Gz, dt, 10000);
    FAIL() << "no error";
  } catch (const RveError& e) {
    EXPECT_NE(std::string(e.what()).find("along z"), std::string::npos) << e.what();
  }
}

void expect_bitwise_equal(const Rve& a, const Rve& b) {
  ASSERT_EQ(a.particles().size(), b.particles().size());
  for (std::size_t i = 0; i < a.particles().size(); ++i) {
    EXPECT_EQ(a.particles().x[i], b.particles().x[i]) << i;
    EXPECT_EQ(a.particles().v[i], b.particles().v[i]) << i;
    EXPECT_EQ(a.particles().omega[i], b.particles().omega[i]) << i;
  }
  EXPECT_EQ(a.lattice(), b.lattice());
  EXPECT_EQ(a.rotation(), b.rotation());
  EXPECT_EQ(a.steps(), b.steps());
}

void check_restore(Packing pk, const Mat3& G, int before, int after) {
  RveParams prm;
  Rve original(prm, pk.particles, pk.lattice);
  const double dt = 3.688e-5;
  original.advance(G, dt, before);
  for (int k = 0; k < 100 && original.contact_count() == 0; ++k) original.advance(G, dt, 100);
  ASSERT_GT(original.contact_count(), 0u);  // save while springs are loaded
  const Rve::State saved = original.state();
  EXPECT_NE(saved.x_at_build, saved.particles.x);  // saved between two neighbour builds
  Rve restored = Rve::restore(prm, saved);
  Rve copy = original;  // a value: copies continue identically too
  const StressAverage so = original.advance(G, dt, after);
  const StressAverage sr = restored.advance(G, dt, after);
  copy.advance(G, dt, after);
  expect_bitwise_equal(original, restored);
  expect_bitwise_equal(original, copy);
  EXPECT_EQ(so.contact, sr.contact);
  EXPECT_EQ(so.contacts, sr.contacts);
  EXPECT_GT(original.neighbour_builds(), saved.neighbour_builds);  // rebuilds happened after the restore
  EXPECT_EQ(original.neighbour_builds(), restored.neighbour_builds());
}

TEST(RveState, RestoreContinuesBitwiseInSimpleShear) {
  Mat3 G = Mat3::Zero();
  G(0, 2) = 0.5;
  check_restore(fcc_packing(6, 2.0, 0.2, 2650.0), G, 5500, 3000);
}

TEST(RveState, RestoreContinuesBitwiseUnderComplexLoadingWithRotation) {
  Mat3 G = Mat3::Zero();
  G(0, 2) = 1.5, G(0, 0) = -0.03, G(2, 0) = 0.4;  // lower shear: the frame rotates
  check_restore(random_packing(200, 1.6, 0.19, 0.28, 2650.0, 3), G, 4000, 3000);
}

}  // namespace
}  // namespace talus::dem

namespace talus::dem {
namespace {

TEST(RveState, RunawayParticleStopsAndResetsToTheStartOfTheAdvance) {
  Packing pk = fcc_packing(2, 1.0, 0.2, 2650.0);
  Rve rve(RveParams{}, pk.particles, pk.lattice);
  rve.advance(Mat3::Zero(), 1e-4, 10);
  const Rve::State before = rve.state();
  Rve::State bad = before;
  bad.particles.v[3] = Vec3(1e6, 0, 0);  // 100 m per step in a 1 m box: leaves the box
  Rve broken = Rve::restore(RveParams{}, bad);
  EXPECT_THROW(broken.advance(Mat3::Zero(), 1e-4, 5), RveError);
  EXPECT_EQ(broken.steps(), before.steps);  // back at the start of the failed advance()
  EXPECT_EQ(broken.particles().x, before.particles.x);
}

}  // namespace
}  // namespace talus::dem
