// The EPB RVE computes the same contact forces as a conventional slanted
// (parallelepiped) periodic cell: brute force over images x_j + L n of the full L.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dem/rve.hpp"

namespace talus::dem {
namespace {

struct Forces {
  std::vector<Vec3> f, t;
  std::size_t contacts = 0;
};

// Independent reference: Hertz + normal dashpot (no attraction), tangential
// dashpot capped at μ f_n (no spring history yet), image velocity v + U L n
// (v = c + U x of the particle's peculiar velocity c).
Forces brute_force(const Particles& p, const Mat3& L, const Mat3& U, const ContactParams& c) {
  Forces out;
  out.f.assign(p.size(), Vec3::Zero());
  out.t.assign(p.size(), Vec3::Zero());
  const int wide = 3 + static_cast<int>(std::ceil((std::abs(L(0, 1)) + std::abs(L(0, 2))) / L(0, 0)));
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j)
      for (int a = -wide; a <= wide; ++a)
        for (int b = -3; b <= 3; ++b)
          for (int cc = -2; cc <= 2; ++cc) {
            const Vec3 s = L * Vec3(a, b, cc);
            const Vec3 l = p.x[j] + s - p.x[i];
            const double reach = p.radius[i] + p.radius[j];
            if (l.norm() >= reach) continue;
            ++out.contacts;
            const Vec3 n = l.normalized();
            const double delta = reach - l.norm();
            // Lab velocities: the RVE holds the peculiar c, v = c + U x; the image moves at v_j + U s.
            const Vec3 vc_i = p.v[i] + U * p.x[i] + p.omega[i].cross(p.radius[i] * n);
            const Vec3 vc_j = p.v[j] + U * p.x[j] + U * s + p.omega[j].cross(-p.radius[j] * n);
            const Vec3 vrel = vc_j - vc_i;
            const double fn = std::max(0.0, c.kn * std::pow(delta, 1.5) - c.normal_damping * vrel.dot(n));
            Vec3 ft = c.tangential_damping * (vrel - vrel.dot(n) * n);
            if (ft.norm() > c.friction * fn) ft *= c.friction * fn / ft.norm();
            const Vec3 fi = ft - fn * n;
            out.f[i] += fi;
            out.f[j] -= fi;
            out.t[i] += (p.radius[i] * n).cross(fi);
            out.t[j] += (-p.radius[j] * n).cross(-fi);
          }
  return out;
}

void compare(const Mat3& L, const Mat3& G, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.5, 0.5), rad(0.1, 0.15), vel(-1.0, 1.0);
  Particles p;
  for (int k = 0; k < 250; ++k) {
    p.add(Vec3(u(rng) * L(0, 0), u(rng) * L(1, 1), u(rng) * L(2, 2)), rad(rng), 2650.0);
    p.v.back() = Vec3(vel(rng), vel(rng), vel(rng));
    p.omega.back() = 10.0 * Vec3(vel(rng), vel(rng), vel(rng));
  }
  RveParams params;
  params.contact.normal_damping = 50.0;
  params.contact.tangential_damping = 500.0;
  Rve rve(params, p, L);
  const StressAverage s = rve.measure(G);
  // Reference with the RVE's own U (G upper triangular, Q = I: U = upper part of G + Gᵀ).
  Mat3 U, W;
  split_velocity_gradient(G, U, W);
  const Forces ref = brute_force(rve.particles(), L, U, params.contact);
  ASSERT_GT(ref.contacts, 50u);
  EXPECT_EQ(s.contacts, ref.contacts);
  double scale = 0.0;
  for (const auto& f : ref.f) scale = std::max(scale, f.norm());
  for (std::size_t i = 0; i < p.size(); ++i) {
    // Round-off: sums of ~10 terms of size `scale`, positions at |L n| ~ 100 m.
    EXPECT_LT((rve.particles().force[i] - ref.f[i]).norm(), 1e-9 * scale) << "particle " << i;
    EXPECT_LT((rve.particles().torque[i] - ref.t[i]).norm(), 1e-9 * scale) << "particle " << i;
  }
}

TEST(SlantedCell, EpbForcesEqualBruteForceImages) {
  Mat3 G = Mat3::Zero();
  G(0, 2) = 0.5, G(0, 0) = -0.1, G(1, 2) = 0.2, G(0, 1) = 0.3;
  Mat3 L;
  L << 2.0, 0.3, 1.7, 0, 1.8, -0.4, 0, 0, 2.1;
  compare(L, G, 3);
  L(0, 2) = 10.0 * L(0, 0) + 0.77;  // strongly sheared: the reduced images are used
  compare(L, G, 4);
  L(0, 2) = 100.0 * L(0, 0) + 0.77;  // γ = 100: the flip keeps the images precise
  compare(L, G, 5);
}

}  // namespace
}  // namespace talus::dem
