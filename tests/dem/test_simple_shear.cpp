// The seed's 864-sphere simple shear (design.md), shortened to 1 s.
#include <gtest/gtest.h>

#include <cmath>

#include "dem/packing.hpp"
#include "dem/rve.hpp"

namespace talus::dem {
namespace {

// Brute force: pairs overlapping through any image x_j + L n of the full lattice.
std::size_t brute_force_contacts(const Rve& rve) {
  const auto& p = rve.particles();
  const Mat3& L = rve.lattice();
  const Mat3 Linv = L.inverse();
  std::size_t count = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const Vec3 d = p.x[j] - p.x[i];
      const Vec3 s = (Linv * d).array().round();
      const double reach = p.radius[i] + p.radius[j];
      for (int c = -1; c <= 1; ++c)
        for (int b = -1; b <= 1; ++b)
          for (int a = -3; a <= 3; ++a)
            if ((d - L * (s + Vec3(a, b, c))).squaredNorm() < reach * reach) ++count;
    }
  return count;
}

TEST(SimpleShear, Fcc864StaysWholeInsideTheBoxWithFiniteStress) {
  const Packing pk = fcc_packing(6, 2.0, 0.2, 2650.0);
  RveParams prm;  // k_n = 2e7 hertz, k_t = 2e6, μ = 0.3, c = 20 (the defaults are the paper's)
  Rve rve(prm, pk.particles, pk.lattice);
  Mat3 G = Mat3::Zero();
  G(0, 2) = 0.5;
  rve.set_at_rest_in_lab(G);  // the seed's start: the layers collide with the sliding images
  const double dt = 3.688e-5;
  ASSERT_LT(dt, rve.critical_time_step());
  bool any_contact = false;
  for (int out = 0; out < 271; ++out) {  // 271 × 100 steps ≈ 1 s
    const StressAverage s = rve.advance(G, dt, 100);
    ASSERT_EQ(rve.particles().size(), 864u);
    for (const auto& x : rve.particles().x)
      for (int a = 0; a < 3; ++a) {
        ASSERT_GE(x[a], -0.5 * rve.lattice()(a, a));
        ASSERT_LT(x[a], 0.5 * rve.lattice()(a, a));
      }
    ASSERT_TRUE(s.contact.allFinite() && s.reynolds.allFinite() && s.scatter.allFinite());
    any_contact = any_contact || s.contacts > 0;
    // Every contact is found (the list follows the sliding images): at times
    // spread over the run and at the first output with contacts.
    if (out % 54 == 53 || (s.contacts > 0 && !any_contact)) {
      EXPECT_EQ(s.contacts, brute_force_contacts(rve)) << "at t = " << rve.time();
    }
    // Lzz constant: Lxz = γ̇ t Lzz to round-off of the summed increments.
    EXPECT_NEAR(rve.lattice()(0, 2), 0.5 * rve.time() * 2.0, 1e-10);
  }
  EXPECT_TRUE(any_contact);  // the layers do collide in this time
  EXPECT_EQ(rve.lattice()(0, 0), 2.0);
  EXPECT_EQ(rve.lattice()(2, 2), 2.0);
}

}  // namespace
}  // namespace talus::dem
