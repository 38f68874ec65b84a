// The integrator's kick-drift kernel is compiled once per x86-64 vector level and chosen at
// run time (dem/isa_dispatch.hpp), as the force loop's kernels are. Restarts, the rank-count
// tests and stored references rely on every level giving the baseline's bits: one state
// through each level the CPU runs, every declared pass (turning frame, drag from rest,
// rotation, ledger, deferred kick with and without its Reynolds sums), compared bit for bit
// (a level the CPU lacks is skipped with a message).
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "dem/integrator.hpp"
#include "dem/isa_dispatch.hpp"
#include "same_state.hpp"

namespace talus::dem {
namespace {

// 103 spheres (not a multiple of any vector width: the kernels' remainder runs too) at random
// in a sheared box, random velocities, spins, forces and torques, and a step long enough that
// about a tenth of them leave the box (the wrap loop then wraps, as after a real drift).
struct KickState {
  Particles p;
  std::vector<Image> wraps;
  std::vector<Vec3> x_build;
};

KickState kick_state(const Mat3& Lr) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  KickState s;
  for (int i = 0; i < 103; ++i) {
    const Vec3 x(0.5 * Lr(0, 0) * u(rng), 0.5 * Lr(1, 1) * u(rng), 0.5 * Lr(2, 2) * u(rng));
    s.p.add(x, 0.05 * (1.0 + 0.2 * u(rng)), 2650.0);
    s.p.v[i] = Vec3(u(rng), u(rng), u(rng));
    s.p.omega[i] = 10.0 * Vec3(u(rng), u(rng), u(rng));
    s.p.force[i] = 50.0 * Vec3(u(rng), u(rng), u(rng));
    s.p.torque[i] = 0.5 * Vec3(u(rng), u(rng), u(rng));
    s.x_build.push_back(x + 0.01 * Vec3(u(rng), u(rng), u(rng)));
  }
  s.wraps.assign(s.p.size(), Image::Zero());
  return s;
}

// A frame step with the entries the kernel reads: without a turn Rᵀ = I, w' = 0 and C upper
// triangular (integrator.cpp's `turning`), with one a rotation, two spins and a full C.
FrameStep frame_step(const Mat3& Lr, bool turning) {
  FrameStep f;
  f.Lr = Lr;
  f.U << 0.3, -0.2, 0.5, 0.0, 0.1, -0.4, 0.0, 0.0, -0.15;
  f.C = Mat3::Identity() - 0.05 * f.U;
  f.Rt = Mat3::Identity();
  f.w0 = f.w1 = Vec3::Zero();
  if (turning) {
    f.Rt = Eigen::AngleAxisd(0.03, Vec3(1.0, -2.0, 0.5).normalized()).toRotationMatrix().transpose();
    f.C = f.Rt * (Mat3::Identity() - 0.05 * (f.U + Mat3(Eigen::AngleAxisd(0.4, Vec3::UnitZ()))));
    f.w0 = Vec3(0.2, -0.1, 0.7), f.w1 = Vec3(0.21, -0.12, 0.69);
  }
  return f;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Runs every declared pass at `level` and at the baseline on copies of one state; compares the bits.
void expect_level_gives_baseline_bits(isa::Level level) {
  if (!isa::supported(level)) GTEST_SKIP() << "this build or CPU does not run " << isa::name(level) << ": not compared";
  Mat3 Lr;
  Lr << 1.0, 0.1, 0.2, 0.0, 1.1, -0.05, 0.0, 0.0, 0.9;
  const KickState s0 = kick_state(Lr);
  Mat3 U_flow;
  U_flow << 0.25, 0.1, -0.3, 0.0, -0.05, 0.2, 0.0, 0.0, 0.12;
  const double dt = 0.05;
  int passes = 0;
  for (const bool turning : {false, true})
    for (const bool from_rest : {false, true})
      for (const bool rotation : {false, true})
        for (const bool ledger : {false, true})
          for (const int deferred : {0, 1, 2}) {  // no deferred kick; one; one with its Reynolds sums
            const FrameStep f = frame_step(Lr, turning);
            const KickOptions o{0.8, from_rest, rotation, ledger};
            KickState a = s0, b = s0;
            DeferredKick ka, kb;
            ka.due = kb.due = deferred > 0;
            ka.with_reynolds = kb.with_reynolds = deferred == 2;
            const isa::Level before = isa::set_active(isa::Level::baseline);
            const Drift da = kick_drift_wrap(a.p, a.wraps, a.x_build, f, U_flow, dt, o, ka);
            isa::set_active(level);
            const Drift db = kick_drift_wrap(b.p, b.wraps, b.x_build, f, U_flow, dt, o, kb);
            isa::set_active(before);
            const std::string set = std::string(turning ? "turning" : "upper") + (from_rest ? " from rest" : "") +
                                    (rotation ? " rotation" : "") + (ledger ? " ledger" : "") + " deferred " +
                                    std::to_string(deferred);
            int wrapped = 0;
            for (const Image& w : a.wraps) wrapped += !w.isZero();
            ASSERT_GT(wrapped, 3) << set;  // the wrap loop wraps some of them
            ASSERT_FALSE(da.lost) << set;
            test::expect_same_particles(a.p, b.p);
            EXPECT_EQ(std::memcmp(a.wraps.data(), b.wraps.data(), a.wraps.size() * sizeof(Image)), 0) << set;
            for (const auto m : {&Drift::largest_move, &Drift::speed, &Drift::flow_step, &Drift::check,
                                 &Drift::damping, &Drift::imposed})
              EXPECT_TRUE(same_bits(da.*m, db.*m)) << set;
            EXPECT_EQ(da.fastest, db.fastest) << set;
            EXPECT_EQ(da.lost, db.lost) << set;
            EXPECT_EQ(std::memcmp(&ka.moments, &kb.moments, sizeof(VelocityMoments)), 0) << set;
            ++passes;
          }
  EXPECT_EQ(passes, 48);
}

TEST(IntegratorIsa, Avx2GivesTheBaselineBits) { expect_level_gives_baseline_bits(isa::Level::avx2); }
TEST(IntegratorIsa, Avx512GivesTheBaselineBits) { expect_level_gives_baseline_bits(isa::Level::avx512); }

}  // namespace
}  // namespace talus::dem
