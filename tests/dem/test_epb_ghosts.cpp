// EPB ghosts (paper Table 1) against brute-force enumeration of images x + L n.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "dem/epb_ghosts.hpp"
#include "dem/neighbour_list.hpp"

namespace talus::dem {
namespace {

struct Shifted {
  std::uint32_t owner;
  Vec3 x;
};

bool within_cutoff_of_box(const Vec3& p, const Mat3& L, double rc) {
  for (int a = 0; a < 3; ++a)
    if (!(p[a] >= -0.5 * L(a, a) - rc && p[a] < 0.5 * L(a, a) + rc)) return false;
  return true;
}
bool inside_box(const Vec3& p, const Mat3& L) { return within_cutoff_of_box(p, L, 0.0); }

void check_against_brute_force(const Mat3& L, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  const double rc = 0.3;
  std::vector<Vec3> x(400);
  for (auto& p : x) p = Vec3(u(rng) * L(0, 0), u(rng) * L(1, 1), u(rng) * L(2, 2));

  // Brute force over the FULL lattice L and a wide range of n.
  const int n2 = static_cast<int>(std::ceil(std::abs(L(1, 2)) * 2 / L(1, 1))) + 3;
  const int n1 = static_cast<int>(std::ceil((std::abs(L(0, 1)) * n2 + std::abs(L(0, 2)) * 2) / L(0, 0))) + 3;
  std::vector<Shifted> expected;
  for (std::uint32_t i = 0; i < x.size(); ++i)
    for (int c = -2; c <= 2; ++c)
      for (int b = -n2; b <= n2; ++b)
        for (int a = -n1; a <= n1; ++a) {
          if (a == 0 && b == 0 && c == 0) continue;
          const Vec3 p = x[i] + L * Vec3(a, b, c);
          if (within_cutoff_of_box(p, L, rc) && !inside_box(p, L)) expected.push_back({i, p});
        }

  const Mat3 Lr = reduced_lattice(L, reduction_of(L));
  Ghosts g;
  build_epb_ghosts(x, Lr, rc, g);
  ASSERT_EQ(g.size(), expected.size());
  // Positions agree to round-off of |L| (Lxz up to 100 Lxx): 1e-9 m is ~1e5 ulps there.
  const double tol = 1e-9;
  std::vector<bool> used(g.size(), false);
  for (const auto& e : expected) {
    bool found = false;
    for (std::size_t k = 0; k < g.size() && !found; ++k)
      if (!used[k] && g.owner[k] == e.owner && (g.x[k] - e.x).norm() < tol) used[k] = found = true;
    EXPECT_TRUE(found) << "image of " << e.owner << " at " << e.x.transpose() << " missing";
  }
  for (std::size_t k = 0; k < g.size(); ++k) {
    EXPECT_EQ(g.x[k], x[g.owner[k]] + image_shift(Lr, g.image[k]));  // a ghost is its owner shifted
    EXPECT_FALSE(inside_box(g.x[k], L));
  }
}

TEST(EpbGhosts, MatchBruteForceForRandomTriclinicLattices) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> len(1.0, 2.0), tilt(-3.0, 3.0);
  const double factors[] = {0.0, 0.37, 10.0, 100.0};
  std::uint64_t seed = 1;
  for (double f : factors) {
    Mat3 L = Mat3::Zero();
    L(0, 0) = len(rng), L(1, 1) = len(rng), L(2, 2) = len(rng);
    L(0, 1) = tilt(rng), L(1, 2) = tilt(rng);
    L(0, 2) = f * L(0, 0) + (f > 1 ? 0.123 : 0.0);
    SCOPED_TRACE("Lxz = " + std::to_string(L(0, 2)));
    check_against_brute_force(L, seed++);
  }
}

// A pair's image code (fixed at the neighbour build, an index of the force loop's Lr n
// table): every image within the half widths gets its own index below size() and
// decodes back to itself.
TEST(NeighbourList, ImageCodesAreDistinctIndicesThatDecodeBack) {
  for (const Image& m : {Image(1, 1, 1), Image(1, 2, 3), Image(5, 5, 5)}) {
    const ImageCode code(m);
    std::vector<int> seen(code.size(), 0);
    for (int a = -m[0]; a <= m[0]; ++a)
      for (int b = -m[1]; b <= m[1]; ++b)
        for (int c = -m[2]; c <= m[2]; ++c) {
          const int k = code(Image(a, b, c));
          ASSERT_GE(k, 0);
          ASSERT_LT(static_cast<std::size_t>(k), code.size());
          ++seen[k];
          EXPECT_EQ(code.image(k), Image(a, b, c));
        }
    EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](int n) { return n == 1; }));
  }
}

}  // namespace
}  // namespace talus::dem
