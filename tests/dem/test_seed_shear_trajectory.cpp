// The seed 864 FCC shear (cases/rve/simple_shear_864.toml) under the SLLOD
// dynamics: upper shear keeps the trajectory of the Newton + remap-v code it
// replaced, and lower shear is its mirror image (x ↔ z).
//
// The 10–20 s means of lower vs upper shear run 2 × 542 299 steps (about a
// minute): set TALUS_LONG_TESTS=1 to run them (skipped otherwise).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "dem/packing.hpp"
#include "dem/rve.hpp"

namespace talus::dem {
namespace {

constexpr double seed_dt = 3.688e-5, rate = 0.5;  // s, 1/s (the scene's)

Rve seed_rve(const Mat3& G, double damping) {
  const Packing pk = fcc_packing(6, 2.0, 0.2, 2650.0);
  RveParams prm;  // k_n = 2e7 hertz, k_t = 2e6, μ = 0.3: the scene's contact keys
  prm.damping = damping;
  Rve rve(prm, pk.particles, pk.lattice);
  rve.set_at_rest_in_lab(G);  // talus rve starts the packing at rest in the lab
  return rve;
}

Mat3 upper_shear() {
  Mat3 G = Mat3::Zero();
  G(0, 2) = rate;
  return G;
}

Mat3 mirror() {
  Mat3 P = Mat3::Zero();
  P(0, 2) = P(1, 1) = P(2, 0) = 1.0;  // x ↔ z
  return P;
}

// Window w of 0.1 s ends at step lround(w 0.1 / dt), as talus rve schedules its rows.
long window_end(int w, double every) { return std::lround(w * every / seed_dt); }

// Contact stress window means (sc_xx, sc_yy, sc_zz, sc_xy, sc_xz, sc_yz, Pa) of
// the code before the SLLOD change (commit bbc86dd, state = frame velocity v,
// Newton with remap-v image velocities), from
//   talus rve cases/rve/simple_shear_864.toml --set damping.coefficient=0.0
//     --set loading.duration=1.0 --set output.vtk=false
// (stress.csv rows t = 0.1 … 1.0 s, printed with %.9g).
constexpr double pre_sllod[10][6] = {
    {-43.5100499, 0, -63.6954953, 0, 40.7190647, 0},
    {-209.986803, 0, -218.085817, 0, 218.826707, 0},
    {-116.656886, 0, -117.123589, 0, 116.022505, 0},
    {-113.291606, 0, -112.825793, 0, 113.144268, 0},
    {-327.341569, 0, -327.429584, 0, 327.445482, 0},
    {-119.480109, 0, -168.318253, 0, 128.30526, 0},
    {-548.869566, -27.0832222, -476.206141, -1.54773657e-15, 305.895111, 1.08678886e-15},
    {0, 0, 0, 0, 0, 0},
    {-258.032825, 0, -418.153364, 4.16937733e-16, 183.540217, 0},
    {-509.422599, 0, -523.366194, 6.28523942e-16, 343.903211, 0},
};

// For constant upper-triangular G with GG = 0, SLLOD is Newton with remap-v
// images (design.md): the same trajectory up to round-off, which the collisions
// amplify (measured 1.4e-10 relative by 1 s). The bar is 1 % per window.
TEST(SeedShearTrajectory, UpperShearWithoutDampingFollowsThePreSllodTrajectory) {
  const Mat3 G = upper_shear();
  Rve rve = seed_rve(G, 0.0);
  long done = 0;
  for (int w = 1; w <= 10; ++w) {
    const long n = window_end(w, 0.1) - done;
    const Mat3 s = rve.advance(G, seed_dt, static_cast<int>(n)).contact;
    done += n;
    const double* r = pre_sllod[w - 1];
    const double got[6] = {s(0, 0), s(1, 1), s(2, 2), s(0, 1), s(0, 2), s(1, 2)};
    double ref_norm = 0.0, diff = 0.0;
    for (int k = 0; k < 6; ++k) ref_norm += r[k] * r[k], diff += (got[k] - r[k]) * (got[k] - r[k]);
    // The window at 0.8 s has no contact at all: then exactly none now (1e-9 Pa).
    EXPECT_LE(std::sqrt(diff), std::max(1e-2 * std::sqrt(ref_norm), 1e-9)) << "window ending at " << 0.1 * w << " s";
  }
}

// Index map of the mirror: particle mirror_of[i] sits at P x_i at the start.
std::vector<std::size_t> mirror_map(const Rve& rve) {
  const Particles& p = rve.particles();
  const Mat3 P = mirror(), L = rve.lattice();
  std::vector<std::size_t> map(p.size(), p.size());
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = 0; j < p.size(); ++j) {
      const Vec3 n = L.inverse() * (P * p.x[i] - p.x[j]);
      if ((n - n.array().round().matrix()).norm() < 1e-9) map[i] = j;
    }
  return map;
}

// Largest distance between lower-shear particle j (lab) and the mirror of
// upper-shear particle i, modulo the lab lattice of the lower run, m.
double largest_mirror_gap(const Rve& upper, const Rve& lower, const std::vector<std::size_t>& map) {
  const Mat3 P = mirror(), A = lower.rotation() * lower.lattice(), Ainv = A.inverse();
  double worst = 0.0;
  for (std::size_t i = 0; i < map.size(); ++i) {
    const Vec3 d = P * upper.particles().x[i] - lower.rotation() * lower.particles().x[map[i]];
    const Vec3 n = Ainv * d;
    worst = std::max(worst, (A * (n - n.array().round().matrix())).norm());
  }
  return worst;
}

// Lower shear ∂v_z/∂x of the seed packing is the mirror image of its upper
// shear ∂v_x/∂z: particle by particle and stress by stress for the first 0.5 s
// (the lower run turns its frame by 0.25 rad meanwhile).
TEST(SeedShearTrajectory, LowerShearMirrorsUpperShearParticleByParticle) {
  Mat3 Gl = Mat3::Zero();
  Gl(2, 0) = rate;
  const Mat3 Gu = upper_shear(), P = mirror();
  Rve upper = seed_rve(Gu, 20.0), lower = seed_rve(Gl, 20.0);
  const std::vector<std::size_t> map = mirror_map(upper);
  for (std::size_t i = 0; i < map.size(); ++i) ASSERT_LT(map[i], map.size()) << "FCC is x ↔ z symmetric";
  long done = 0;
  double worst_gap = 0.0, worst_stress = 0.0, sum_sq = 0.0;  // m, Pa, Pa²
  bool loaded = false;
  for (int w = 1; w <= 10; ++w) {  // 0.05 s windows
    const long n = window_end(w, 0.05) - done;
    const StressAverage su = upper.advance(Gu, seed_dt, static_cast<int>(n));
    const StressAverage sl = lower.advance(Gl, seed_dt, static_cast<int>(n));
    done += n;
    const Mat3 mirrored = P * (su.contact + su.reynolds) * P;
    if (su.contacts > 0) loaded = true;
    worst_stress = std::max(worst_stress, (sl.contact + sl.reynolds - mirrored).norm());
    sum_sq += mirrored.squaredNorm();
    worst_gap = std::max(worst_gap, largest_mirror_gap(upper, lower, map));
  }
  const double rms = std::sqrt(sum_sq / 10);
  EXPECT_TRUE(loaded);  // the layers did collide (a stress in every window)
  // Not round-off: the incremental tangential spring is not objective (it
  // follows the tilt of a contact's normal, not its twist, and the contact
  // point velocity of a pair turning with the frame differs from the lab
  // formula by δ w' × n), so each collision adds a little. Measured: the first
  // collision agrees to 1e-13, then the gap grows to 1.55e-5 m (8e-5 d) by
  // 0.5 s and the window stresses to 0.38 Pa (1.5e-3 of rms 250 Pa). Without
  // tangential springs the mirror is round-off (LatticeMotion tests).
  EXPECT_LT(worst_gap, 5e-5) << "m, 2.5e-4 d";
  EXPECT_LT(worst_stress, 5e-3 * rms) << "Pa";
}

// Issue 11 §1: the 0.1 s window means of lower shear over the first second
// mirror those of upper shear within 2 % each (the bar), the whole
// stress σ_c + σ_R compared as P σ P. The mirror swaps σ_xz and σ_zx: the
// contact stress of a loose packing is not symmetric early on (σ_xz 37 Pa,
// σ_zx 61 Pa in the first window), so comparing σ_xz with σ_xz reads 65 %
// there, the "5 % on average" the issue saw. Measured with the mapping: 0.06 %
// mean, 0.20 % worst window (the tangential springs' twist and the δ w' × n of
// the frame-relative spins, test above).
TEST(SeedShearTrajectory, LowerShearWindowMeansMirrorUpperShearWithinTwoPercentOverTheFirstSecond) {
  Mat3 Gl = Mat3::Zero();
  Gl(2, 0) = rate;
  const Mat3 Gu = upper_shear(), P = mirror();
  Rve upper = seed_rve(Gu, 20.0), lower = seed_rve(Gl, 20.0);
  long done = 0;
  double worst = 0.0, worst_unswapped = 0.0;  // relative to the window's |σ|
  for (int w = 1; w <= 10; ++w) {
    const long n = window_end(w, 0.1) - done;
    const StressAverage su = upper.advance(Gu, seed_dt, static_cast<int>(n));
    const StressAverage sl = lower.advance(Gl, seed_dt, static_cast<int>(n));
    done += n;
    const Mat3 su_total = su.contact + su.reynolds, sl_total = sl.contact + sl.reynolds;
    const Mat3 mirrored = P * su_total * P;
    ASSERT_GT(mirrored.norm(), 1.0) << "a stress in every window (Pa), at " << 0.1 * w << " s";
    const double gap = (sl_total - mirrored).norm() / mirrored.norm();
    EXPECT_LT(gap, 0.02) << "window ending at " << 0.1 * w << " s";
    worst = std::max(worst, gap);
    worst_unswapped = std::max(worst_unswapped, (sl_total - P * su_total.transpose() * P).norm() / mirrored.norm());
  }
  std::printf("first second, 0.1 s windows: worst |σ_lower − P σ_upper P| / |σ| = %.3g (σ_xz for σ_xz: %.3g)\n",
              worst, worst_unswapped);
  EXPECT_GT(worst_unswapped, 0.1);  // the check has power: the unswapped comparison is far off
}

// 10–20 s means of lower and upper shear (mirrored) within their scatter: the
// standard deviation of the 0.1 s window means over those 10 s.
TEST(SeedShearTrajectory, LowerShearMeansMatchUpperShearOverTenToTwentySeconds) {
  if (!std::getenv("TALUS_LONG_TESTS")) GTEST_SKIP() << "set TALUS_LONG_TESTS=1 (about a minute)";
  Mat3 Gl = Mat3::Zero();
  Gl(2, 0) = rate;
  const Mat3 Gu = upper_shear(), P = mirror();
  Rve upper = seed_rve(Gu, 20.0), lower = seed_rve(Gl, 20.0);
  long done = 0;
  Mat3 mean_u = Mat3::Zero(), mean_l = Mat3::Zero(), sq_u = Mat3::Zero(), sq_l = Mat3::Zero();
  int count = 0;
  for (int w = 1; w <= 200; ++w) {
    const long n = window_end(w, 0.1) - done;
    const Mat3 su = P * upper.advance(Gu, seed_dt, static_cast<int>(n)).contact * P;
    const Mat3 sl = lower.advance(Gl, seed_dt, static_cast<int>(n)).contact;
    done += n;
    if (w <= 100) continue;
    ++count;
    mean_u += su, mean_l += sl;
    sq_u += su.cwiseProduct(su), sq_l += sl.cwiseProduct(sl);
  }
  mean_u /= count, mean_l /= count;
  const Mat3 sd_u = (sq_u / count - mean_u.cwiseProduct(mean_u)).cwiseMax(0.0).cwiseSqrt();
  const Mat3 sd_l = (sq_l / count - mean_l.cwiseProduct(mean_l)).cwiseMax(0.0).cwiseSqrt();
  for (int a = 0; a < 3; ++a)
    for (int b = a; b < 3; ++b) {
      std::printf("10-20 s sc_%d%d: upper (mirrored) %.4g ± %.3g, lower %.4g ± %.3g Pa\n", a, b, mean_u(a, b),
                  sd_u(a, b), mean_l(a, b), sd_l(a, b));
      // Means of two chaotic runs differ by their window scatter / sqrt(windows) typically; one scatter is the bar.
      EXPECT_LE(std::abs(mean_l(a, b) - mean_u(a, b)), std::max(sd_u(a, b), sd_l(a, b)) + 1.0) << a << b;
    }
  const double pu = -mean_u.trace() / 3, pl = -mean_l.trace() / 3;
  EXPECT_NEAR(pl, pu, 0.1 * pu);  // the 30 % gap of the frame without Coriolis terms is closed
}

}  // namespace
}  // namespace talus::dem
