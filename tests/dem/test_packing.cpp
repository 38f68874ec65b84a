#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "dem/packing.hpp"

namespace talus::dem {
namespace {

double periodic_distance(const Vec3& a, const Vec3& b, double box) {
  Vec3 d = b - a;
  for (int k = 0; k < 3; ++k) d[k] -= box * std::round(d[k] / box);
  return d.norm();
}

TEST(Packing, FccOfTheSeedHas864SpheresAtPorosity0548) {
  const Packing p = fcc_packing(6, 2.0, 0.2, 2650.0);
  ASSERT_EQ(p.particles.size(), 864u);
  double solid = 0.0;
  for (double r : p.particles.radius) solid += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  // design.md table gives 0.548 to three decimals.
  EXPECT_NEAR(1.0 - solid / p.lattice.determinant(), 0.548, 5e-4);
  for (const auto& x : p.particles.x)
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(x[k] >= -1.0 && x[k] < 1.0);
  // Nearest FCC neighbours are a/√2 apart (a = 1/3 m); exact up to round-off.
  double nearest = 1e9;
  for (std::size_t i = 0; i < 864; ++i)
    for (std::size_t j = i + 1; j < 864; ++j)
      nearest = std::min(nearest, periodic_distance(p.particles.x[i], p.particles.x[j], 2.0));
  EXPECT_NEAR(nearest, 2.0 / 6.0 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(p.particles.mass[0], 2650.0 * 4.0 / 3.0 * std::numbers::pi * 1e-3, 1e-12);
}

TEST(Packing, RandomPolydisperseHasNoOverlapThroughImages) {
  const Packing p = random_packing(463, 2.0, 0.19, 0.28, 2650.0, 7);
  ASSERT_EQ(p.particles.size(), 463u);
  for (std::size_t i = 0; i < 463; ++i) {
    const double d = 2.0 * p.particles.radius[i];
    EXPECT_TRUE(d >= 0.19 && d <= 0.28);
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(p.particles.x[i][k] >= -1.0 && p.particles.x[i][k] < 1.0);
    for (std::size_t j = i + 1; j < 463; ++j)
      EXPECT_GT(periodic_distance(p.particles.x[i], p.particles.x[j], 2.0),
                p.particles.radius[i] + p.particles.radius[j]);
  }
  // Same seed, same packing.
  const Packing q = random_packing(463, 2.0, 0.19, 0.28, 2650.0, 7);
  EXPECT_EQ(q.particles.x[100], p.particles.x[100]);
}

TEST(Packing, ImpossibleRequestsThrow) {
  EXPECT_THROW(random_packing(2000, 2.0, 0.2, 0.3, 2650.0, 1), std::invalid_argument);
  EXPECT_THROW(fcc_packing(6, 2.0, 0.3, 2650.0), std::invalid_argument);
}

}  // namespace
}  // namespace talus::dem
