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
  for (auto& r : pk.particles.radius.edit()) r *= 1.1;  // start in contact: ~140 contacts
  RveParams prm;  // Hertz, k_t = 2e6, μ = 0.3, global damping 20 N s/m (mean flow)
  prm.energy_ledger = true;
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

// The same packing under a velocity gradient that changes every advance() call, as
// an MPM step hands its RVE: the spin part turns on, reverses and stops. The spins
// are kept relative to the frame across each change, so the lab spins' energy jumps
// by the change of ½ Σ I |ω' + w'|², which the ledger books as imposed work; the
// balance must close as tightly as under a constant gradient.
TEST(EnergyBalance, ClosesWhenTheVelocityGradientAndItsSpinChangeEveryCall) {
  Packing pk = random_packing(200, 1.6, 0.19, 0.28, 2650.0, 5);
  for (auto& r : pk.particles.radius.edit()) r *= 1.1;
  RveParams prm;
  prm.energy_ledger = true;
  prm.contact.normal_damping = 30.0;
  Rve rve(prm, pk.particles, pk.lattice);
  const double dt = 2e-5;
  double jumps = 0.0;  // |Δw'| summed over the calls, rad/s: the test exercises the new term
  Mat3 G_last = Mat3::Zero();
  for (int k = 0; k < 100; ++k) {
    const double phase = 0.1 * k;
    Mat3 G = Mat3::Zero();
    G(0, 2) = 2.0 + std::sin(phase);
    G(2, 0) = 1.5 * std::cos(3 * phase);  // the spin (G_xz - G_zx)/2 changes sign
    G(1, 1) = -0.3;
    G(0, 1) = 0.5 * std::sin(2 * phase), G(1, 0) = -G(0, 1);  // and a spin about z that comes and goes
    jumps += ((G - G.transpose()) - (G_last - G_last.transpose())).norm();
    G_last = G;
    rve.advance(G, dt, 500);
  }
  const EnergyLedger& e = rve.energy();
  double scale = 0.0;
  for (double t : {e.imposed_work, e.kinetic, e.kinetic0, e.stored, e.stored0, e.friction, e.dashpot, e.damping})
    scale = std::max(scale, std::abs(t));
  std::printf("changing grad v: imposed %.6g J, residual %.3g J of %.3g J; spin changes %.3g rad/s in all\n",
              e.imposed_work, e.residual(), scale, jumps);
  EXPECT_GT(jumps, 10.0);
  // The constant-gradient run above closes to 4.5e-5 of its largest term at this dt; this
  // one to 4e-5 (measured 4.4 J), and to 1.2e-3 (−126 J) without the spin term.
  EXPECT_LT(std::abs(e.residual()), 5e-4 * scale);
}

}  // namespace
}  // namespace talus::dem
