// Energy of a dense periodic packing without damping or friction under zero
// ∇v: kinetic + Hertz elastic (2/5 k_n δ^{5/2}) is conserved by velocity
// Verlet to O(dt²). The potential is summed by brute force over the images.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dem/packing.hpp"
#include "dem/rve.hpp"

namespace talus::dem {
namespace {

// Independent of the RVE's pair list: every pair through every image of L.
double hertz_potential(const Rve& rve, double kn) {
  const Particles& p = rve.particles();
  const Mat3& L = rve.lattice();
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j)
      for (int a = -1; a <= 1; ++a)
        for (int b = -1; b <= 1; ++b)
          for (int c = -1; c <= 1; ++c) {
            const double d = (p.x[j] + L * Vec3(a, b, c) - p.x[i]).norm(), reach = p.radius[i] + p.radius[j];
            if (d < reach) e += 0.4 * kn * std::pow(reach - d, 2.5);
          }
  return e;
}

double kinetic(const Rve& rve) {
  const Particles& p = rve.particles();
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    e += 0.5 * p.mass[i] * p.v[i].squaredNorm() + 0.5 * p.inertia[i] * p.omega[i].squaredNorm();
  return e;
}

// Largest |E(t) − E(0)| / E(0) over 0.25 s. The packing starts overlapping (as a
// prepared or compressed RVE does), so the very first step already needs the
// contact forces of the starting configuration.
double worst_energy_error(double dt) {
  Packing pk = random_packing(200, 1.6, 0.19, 0.28, 2650.0, 5);
  for (auto& r : pk.particles.radius.edit()) r *= 1.1;  // ~140 contacts, δ up to ~1 cm
  std::mt19937_64 rng(7);
  std::normal_distribution<double> speed(0.0, 1.0);
  Vec3 momentum = Vec3::Zero();
  double mass = 0.0;
  for (std::size_t i = 0; i < pk.particles.size(); ++i) {
    pk.particles.v[i] = Vec3(speed(rng), speed(rng), speed(rng));
    momentum += pk.particles.mass[i] * pk.particles.v[i];
    mass += pk.particles.mass[i];
  }
  for (auto& v : pk.particles.v) v -= momentum / mass;  // no net momentum: the drift removal takes nothing
  RveParams prm;
  prm.damping = 0.0;
  prm.contact.tangential = "none";
  Rve rve(prm, pk.particles, pk.lattice);
  const double e0 = kinetic(rve) + hertz_potential(rve, prm.contact.kn);
  const int n = static_cast<int>(std::lround(0.25 / dt));
  double worst = 0.0;
  for (int k = 0; k < 10; ++k) {
    rve.advance(Mat3::Zero(), dt, n / 10);
    worst = std::max(worst, std::abs(kinetic(rve) + hertz_potential(rve, prm.contact.kn) - e0));
  }
  EXPECT_GT(rve.contact_count(), 50u);  // a dense packing, not a gas
  return worst / e0;
}

TEST(Energy, DensePackingConservesKineticPlusHertzEnergyToSecondOrder) {
  const double coarse = worst_energy_error(4e-5), fine = worst_energy_error(2e-5);
  // Second order: halving dt divides the error by 4 (measured 4.2); a first-order
  // error (e.g. a start without the initial forces) divides it by 2 only.
  EXPECT_GT(coarse / fine, 3.0) << "coarse " << coarse << ", fine " << fine;
  EXPECT_LT(coarse, 1e-4);  // measured 4e-5 at dt = 4e-5 s (critical 2.5e-3 s)
}

}  // namespace
}  // namespace talus::dem
