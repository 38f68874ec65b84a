// packing.jitter: an FCC lattice with every sphere displaced by a seeded uniform random vector
// in [-jitter, jitter]^3 (repeats of a study need distinct lattices).
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "dem/packing.hpp"

namespace talus::dem {
namespace {

Vec3 periodic_difference(const Vec3& a, const Vec3& b, double box) {
  Vec3 d = b - a;
  for (int k = 0; k < 3; ++k) d[k] -= box * std::round(d[k] / box);
  return d;
}

// The dense seed packing (7 cells in 2 m, d = 0.2 m: neighbours 2 mm apart) at 99 % of the
// largest jitter the gap allows, gap / (2 sqrt 3).
TEST(PackingJitter, DisplacesWithinTheAmplitudeWithoutOverlap) {
  const double gap = 2.0 / 7.0 / std::sqrt(2.0) - 0.2, jitter = 0.99 * gap / (2.0 * std::sqrt(3.0));
  const Packing lattice = fcc_packing(7, 2.0, 0.2, 2650.0);
  const Packing p = fcc_packing(7, 2.0, 0.2, 2650.0, jitter, 11);
  ASSERT_EQ(p.particles.size(), lattice.particles.size());
  double sum_sq = 0.0;
  for (std::size_t i = 0; i < p.particles.size(); ++i) {
    const Vec3 d = periodic_difference(lattice.particles.x[i], p.particles.x[i], 2.0);
    for (int k = 0; k < 3; ++k) {
      EXPECT_LE(std::abs(d[k]), jitter * (1 + 1e-12));
      EXPECT_TRUE(p.particles.x[i][k] >= -1.0 && p.particles.x[i][k] < 1.0);  // wrapped into the box
      sum_sq += d[k] * d[k];
    }
  }
  // Uniform in [-J, J]: <d_k^2> = J^2 / 3; 3 x 1372 samples give it to ~2 % (4 sigma ~ 5 %).
  EXPECT_NEAR(sum_sq / (3.0 * double(p.particles.size())), jitter * jitter / 3.0, 0.05 * jitter * jitter / 3.0);
  double nearest = 1e9;
  for (std::size_t i = 0; i < p.particles.size(); ++i)
    for (std::size_t j = i + 1; j < p.particles.size(); ++j)
      nearest = std::min(nearest, periodic_difference(p.particles.x[i], p.particles.x[j], 2.0).norm());
  EXPECT_GT(nearest, 0.2);
}

TEST(PackingJitter, TheSeedChoosesTheLattice) {
  const Packing a = fcc_packing(3, 2.0, 0.2, 2650.0, 0.01, 1), b = fcc_packing(3, 2.0, 0.2, 2650.0, 0.01, 1);
  const Packing c = fcc_packing(3, 2.0, 0.2, 2650.0, 0.01, 2);
  EXPECT_EQ(a.particles.x[17], b.particles.x[17]);
  EXPECT_NE(a.particles.x[17], c.particles.x[17]);
  EXPECT_EQ(fcc_packing(3, 2.0, 0.2, 2650.0, 0.0, 5).particles.x[17], fcc_packing(3, 2.0, 0.2, 2650.0).particles.x[17]);
}

TEST(PackingJitter, AJitterThatCouldCloseTheGapThrows) {
  const double gap = 2.0 / 7.0 / std::sqrt(2.0) - 0.2;
  EXPECT_THROW(fcc_packing(7, 2.0, 0.2, 2650.0, 1.01 * gap / (2.0 * std::sqrt(3.0)), 1), std::invalid_argument);
  EXPECT_THROW(fcc_packing(7, 2.0, 0.2, 2650.0, -1e-3, 1), std::invalid_argument);
}

}  // namespace
}  // namespace talus::dem
