// Energy balance of an RVE (issue 6 §3): the work of the imposed deformation
// equals the change of kinetic and stored elastic energy plus what friction,
// the contact dashpots and the global damping dissipated.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "dem/packing.hpp"
#include "dem/rve.hpp"

namespace talus::dem {
namespace {

struct Balance {
  EnergyLedger e;
  double scale = 0.0;  // largest term of the balance, J
};

// A frictional, damped packing in contact under shear + compression + a lower
// shear (the frame turns), for `seconds` at `dt`.
Balance run(double dt, double seconds) {
  Packing pk = random_packing(200, 1.6, 0.19, 0.28, 2650.0, 5);
  for (auto& r : pk.particles.radius) r *= 1.1;  // start in contact: ~140 contacts
  RveParams prm;  // Hertz, k_t = 2e6, μ = 0.3, global damping 20 N s/m (mean flow)
  prm.contact.normal_damping = 30.0;
  Mat3 G = Mat3::Zero();
  G(0, 2) = 2.0, G(2, 0) = 0.7, G(1, 1) = -0.3;
  Rve rve(prm, pk.particles, pk.lattice);
  rve.set_at_rest_in_lab(G);
  const int n = static_cast<int>(std::lround(seconds / dt));
  for (int k = 0; k < 10; ++k) rve.advance(G, dt, n / 10);
  Balance b;
  b.e = rve.energy();
  for (double t : {b.e.imposed_work, b.e.kinetic, b.e.kinetic0, b.e.stored, b.e.stored0, b.e.friction, b.e.dashpot,
                   b.e.damping})
    b.scale = std::max(b.scale, std::abs(t));
  return b;
}

TEST(EnergyBalance, ImposedWorkEqualsStoredPlusDissipatedOverALongRun) {
  const Balance coarse = run(4e-5, 1.0), fine = run(2e-5, 1.0);
  const EnergyLedger& e = fine.e;
  std::printf("energy (J): imposed %.6g, kinetic %.6g -> %.6g, stored %.6g -> %.6g, friction %.6g, dashpot %.6g, "
              "damping %.6g; residual %.3g (dt 2e-5), %.3g (dt 4e-5)\n",
              e.imposed_work, e.kinetic0, e.kinetic, e.stored0, e.stored, e.friction, e.dashpot, e.damping,
              e.residual(), coarse.e.residual());
  // Every channel is exercised.
  EXPECT_GT(e.friction, 0.0);
  EXPECT_GT(e.dashpot, 0.0);
  EXPECT_GT(e.damping, 0.0);
  EXPECT_GT(std::abs(e.imposed_work), 0.1 * fine.scale);
  // Closes to 5e-4 of the largest term: measured 4.5e-5 at dt = 2e-5 s and
  // 1.3e-4 at 4e-5 s (velocity Verlet's error; friction alone closes at O(dt²)).
  EXPECT_LT(std::abs(e.residual()), 5e-4 * fine.scale);
  EXPECT_LT(std::abs(coarse.e.residual()), 5e-4 * coarse.scale);
}

}  // namespace
}  // namespace talus::dem
