// Stability suite, quick versions (issue 6 §3): the numerical hard cases of an
// RVE, each checked against independent expectations (conservation of the
// particle count, the box, finiteness, brute-force contacts and forces over the
// images, the energy ledger, batch statistics of a steady state). The long
// versions run through `talus rve`: scripts/stability_suite.sh.
//
// Large strains are reached cheaply: the seed's step (3.688e-5 s at 0.5 1/s) is
// 40x below the critical step, so these runs take 40x the seed rate with 4x its
// step (a strain of 3e-3 per step, 160x the seed's). With the seed's material
// that is 40x less global damping per unit strain (c / (m γ̇)) and collisions
// 40^0.8 = 19x deeper relative to d: the loose packings stay a collisional gas
// (I ≈ 1.5) where at the seed's rate they cool to a flow with almost no contacts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "dem/lattice.hpp"
#include "dem/packing.hpp"
#include "dem/rve.hpp"

namespace talus::dem {
namespace {

constexpr double rho = 2650.0;           // kg/m³, the seed's solid density
constexpr double fast_rate = 20.0;       // 1/s, 40x the seed's 0.5
constexpr double fast_dt = 1.5e-4;       // s, 4x the seed's step: 3e-3 strain per step

Mat3 upper_shear(double rate) {
  Mat3 G = Mat3::Zero();
  G(0, 2) = rate;  // ∂v_x/∂z
  return G;
}

// The seed's parameters with the energy ledger booked (the tests below read it).
RveParams ledger_params() {
  RveParams p;
  p.energy_ledger = true;
  return p;
}

double pressure(const StressAverage& s) { return -(s.contact + s.reynolds).trace() / 3.0; }
double shear_xz(const StressAverage& s) { return (s.contact + s.reynolds)(0, 2); }

// A perfect lattice on the mean flow stays perfectly ordered until round-off
// breaks its symmetry; a peculiar velocity of 1 mm/s (1e-4 of γ̇ d) breaks it at once.
void perturb(Particles& p, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1e-3);
  for (auto& v : p.v) v = Vec3(g(rng), g(rng), g(rng));
}

// Count, box, finiteness: the invariants of every step (design.md Conventions).
void expect_whole(const Rve& rve, std::size_t count) {
  const Particles& p = rve.particles();
  ASSERT_EQ(p.size(), count);
  for (std::size_t i = 0; i < p.size(); ++i) {
    ASSERT_TRUE(p.x[i].allFinite() && p.v[i].allFinite() && p.omega[i].allFinite()) << "particle " << i;
    for (int a = 0; a < 3; ++a) {
      ASSERT_GE(p.x[i][a], -0.5 * rve.lattice()(a, a)) << "particle " << i << " axis " << a;
      ASSERT_LT(p.x[i][a], 0.5 * rve.lattice()(a, a)) << "particle " << i << " axis " << a;
    }
  }
  ASSERT_TRUE(rve.lattice().allFinite());
}

void expect_finite(const StressAverage& s) {
  ASSERT_TRUE(s.contact.allFinite() && s.reynolds.allFinite() && s.scatter.allFinite());
}

// Brute force over the images x_j + L n of the full lattice L (no reduction):
// n_x spans the whole tilt, so it is independent of the flip the RVE uses.
struct Contacts {
  std::size_t count = 0;
  std::vector<Vec3> force;  // Hertz normal force alone (no tangential law, no dashpot), N
};

Contacts brute_force(const Particles& p, const Mat3& L_full, double kn) {
  // Same lattice, tilts brought within a box by std::remainder (exact in floating
  // point): at γ = 10⁴ the image range of the full L would be 10⁴ boxes wide.
  Mat3 L = L_full;
  L.col(1) -= std::round(L(0, 1) / L(0, 0)) * L.col(0);
  L.col(2) -= std::round(L(1, 2) / L(1, 1)) * L.col(1);
  L(0, 2) = std::remainder(L(0, 2), L(0, 0));
  Contacts out;
  out.force.assign(p.size(), Vec3::Zero());
  const Mat3 Linv = L.inverse();
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const Vec3 d = p.x[j] - p.x[i];
      const Vec3 s = (Linv * d).array().round();  // nearest lattice point in skew coordinates
      const double reach = p.radius[i] + p.radius[j];
      const int wide = 2 + static_cast<int>(std::ceil((std::abs(L(0, 1)) + std::abs(L(0, 2))) / L(0, 0)));
      for (int c = -1; c <= 1; ++c)
        for (int b = -2; b <= 2; ++b)
          for (int a = -wide; a <= wide; ++a) {
            const Vec3 l = d - L * (s + Vec3(a, b, c));
            const double dist = l.norm();
            if (dist >= reach) continue;
            ++out.count;
            const Vec3 fi = -kn * std::pow(reach - dist, 1.5) * l / dist;
            out.force[i] += fi;
            out.force[j] -= fi;
          }
    }
  return out;
}

// Window means of a steady state: `samples` (one per advance() call, each a
// mean over many steps) cut into `windows` equal windows; each window's
// standard error from its batch means. Stationary: consecutive windows differ
// by less than 4 combined standard errors (a 6e-5 false alarm for Gaussian
// batch means; batches of several strain units are nearly independent).
struct Window {
  double mean = 0.0, error = 0.0;
};

std::vector<Window> window_means(const std::vector<double>& samples, int windows) {
  std::vector<Window> out;
  const std::size_t n = samples.size() / windows;
  for (int w = 0; w < windows; ++w) {
    double sum = 0.0, sum2 = 0.0;
    for (std::size_t k = w * n; k < (w + 1) * n; ++k) sum += samples[k], sum2 += samples[k] * samples[k];
    const double mean = sum / n, var = std::max(0.0, sum2 / n - mean * mean);
    out.push_back({mean, std::sqrt(var / (n - 1))});
  }
  return out;
}

void expect_stationary(const std::vector<double>& samples, int windows, const char* what) {
  const std::vector<Window> w = window_means(samples, windows);
  for (std::size_t k = 0; k < w.size(); ++k) std::printf("  %s window %zu: %.5g ± %.2g\n", what, k, w[k].mean, w[k].error);
  for (std::size_t k = 1; k < w.size(); ++k)
    EXPECT_LT(std::abs(w[k].mean - w[k - 1].mean), 4.0 * std::hypot(w[k].error, w[k - 1].error))
        << what << ": windows " << k - 1 << " and " << k;
}

// Velocity Verlet closes the energy ledger to O(dt²): 5e-4 of the largest term
// in EnergyBalance (dt = 4e-5 s); these runs resolve a collision by ~25 steps
// of 1.5e-4 s and closed to 1e-6 (108 spheres) - 5.6e-4 (864, denser gas).
constexpr double verlet_tolerance = 1e-3;

double ledger_scale(const EnergyLedger& e) {
  double s = 0.0;
  for (double t : {e.imposed_work, e.kinetic, e.kinetic0, e.stored, e.stored0, e.friction, e.dashpot, e.damping})
    s = std::max(s, std::abs(t));
  return s;
}

// Runs `rve` under G in chunks of `chunk` steps until the strain rate·t
// reaches `gamma_end`; after each chunk the invariants, and from `gamma_steady`
// on the chunk's mean pressure and σ_xz are kept as samples.
struct Series {
  std::vector<double> p, sxz;
  double inertial = 0.0;  // I = γ̇ d √(ρ/p) of the mean steady pressure
};

Series shear_to(Rve& rve, double rate, double dt, int chunk, double gamma_steady, double gamma_end, double d) {
  const Mat3 G = upper_shear(rate);
  const std::size_t n = rve.particles().size();
  const double gamma0 = rve.lattice()(0, 2) / rve.lattice()(2, 2) - rate * rve.time();  // of the start lattice
  Series out;
  while (rate * rve.time() < gamma_end - 1e-9) {
    const StressAverage s = rve.advance(G, dt, chunk);
    expect_whole(rve, n);
    expect_finite(s);
    if (::testing::Test::HasFatalFailure()) return out;
    if (rate * rve.time() > gamma_steady) out.p.push_back(pressure(s)), out.sxz.push_back(shear_xz(s));
  }
  // Lxz = (γ0 + γ̇ t) Lzz: every step adds γ̇ dt Lzz exactly once (round-off of the sum).
  const double gamma = gamma0 + rate * rve.time();
  EXPECT_NEAR(rve.lattice()(0, 2), gamma * rve.lattice()(2, 2), 1e-11 * std::max(1.0, gamma) * static_cast<double>(rve.steps()));
  double p_mean = 0.0;
  for (double p : out.p) p_mean += p / static_cast<double>(out.p.size());
  out.inertial = rate * d * std::sqrt(rho / p_mean);
  return out;
}

// The imaging basis the flip chooses keeps every tilt within half a box,
// and the contacts found through it are those of the full lattice.
void expect_reduced_and_complete(const Rve& rve) {
  const Mat3 Lr = reduced_lattice(rve.lattice(), reduction_of(rve.lattice()));
  EXPECT_LE(largest_tilt(Lr), 0.5 + 1e-9);
  EXPECT_EQ(rve.contact_count(), brute_force(rve.particles(), rve.lattice(), 1.0).count) << "at t = " << rve.time();
}

// γ = 100 on the loose seed packing's lattice (0.4 m FCC cells, porosity 0.738;
// 3³ cells, 108 spheres, for speed: 500 and 864 in the long suite), a granular gas.
TEST(Stability, LooseFccShearedToStrainHundredStaysWholeAndStationary) {
  Packing pk = fcc_packing(3, 1.2, 0.2, rho);
  perturb(pk.particles, 1);
  Rve rve(ledger_params(), pk.particles, pk.lattice);
  const Series s = shear_to(rve, fast_rate, fast_dt, 500, 20.0, 100.0, 0.2);  // batches of Δγ = 1.5
  ASSERT_FALSE(HasFatalFailure());
  std::printf("108 spheres, γ = 100: I = %.3g, %zu contacts, ledger residual %.3g J of %.3g J\n",
              s.inertial, rve.contact_count(), rve.energy().residual(), ledger_scale(rve.energy()));
  expect_reduced_and_complete(rve);
  expect_stationary(s.p, 4, "pressure (Pa)");
  expect_stationary(s.sxz, 4, "sigma_xz (Pa)");
  EXPECT_LT(std::abs(rve.energy().residual()), verlet_tolerance * ledger_scale(rve.energy()));
}


// γ = 10⁴: a lattice with Lxz = 10⁴ Lzz is the cube's lattice (a3 − 10⁴ a1 =
// Lzz e_z), so the same packing started there is the same physics. Until
// chaos amplifies the round-off of the huge Lxz, both runs agree; then the
// sheared-on copy stays whole, reduced and complete at γ = 10⁴ + 10.
TEST(Stability, Fcc864AtStrainTenThousandIsTheCubeAgain) {
  Packing pk = fcc_packing(6, 2.0, 0.2, rho);
  perturb(pk.particles, 2);
  Mat3 far = pk.lattice;
  far(0, 2) = 1e4 * far(2, 2);
  Rve cube(ledger_params(), pk.particles, pk.lattice), sheared(ledger_params(), pk.particles, far);
  const Mat3 G = upper_shear(fast_rate);
  for (int k = 0; k < 10; ++k) {
    const StressAverage a = cube.advance(G, fast_dt, 20), b = sheared.advance(G, fast_dt, 20);
    const double scale = (a.contact + a.reynolds).norm();
    std::printf("  step %d: |dsigma| / |sigma| = %.3g\n", 20 * (k + 1), (a.contact + a.reynolds - b.contact - b.reynolds).norm() / scale);
  }
  const Series s = shear_to(sheared, fast_rate, fast_dt, 100, 1e9, 10.0, 0.2);
  ASSERT_FALSE(HasFatalFailure());
  expect_reduced_and_complete(sheared);
  EXPECT_NEAR(sheared.deformation_gradient()(0, 2), fast_rate * sheared.time(), 1e-7);  // F since the start
  EXPECT_LT(std::abs(sheared.energy().residual()), verlet_tolerance * ledger_scale(sheared.energy()));
}

// Shear reversal: the peculiar velocity c is kept when G changes (design.md
// Motion), so σ_R = −(1/V) Σ m c⊗c moves by one step's worth across the
// reversal; keeping the lab velocity instead (a kick of c by 2 G x) would
// jump it by the Reynolds stress of the mean flow itself.
TEST(Stability, ShearReversalKeepsTheReynoldsStressContinuous) {
  Packing pk = fcc_packing(3, 1.2, 0.2, rho);  // the loose lattice, 108 spheres
  perturb(pk.particles, 3);
  Rve rve(ledger_params(), pk.particles, pk.lattice);
  shear_to(rve, fast_rate, fast_dt, 100, 1e9, 20.0, 0.2);
  ASSERT_FALSE(HasFatalFailure());
  const Mat3 G = upper_shear(fast_rate);
  Mat3 before = rve.advance(G, fast_dt, 1).reynolds;
  double largest_step = 0.0;  // largest step-to-step change of σ_R in steady shear, Pa
  for (int k = 0; k < 400; ++k) {
    const Mat3 now = rve.advance(G, fast_dt, 1).reynolds;
    largest_step = std::max(largest_step, (now - before).norm());
    before = now;
  }
  // The kick a lab-velocity-keeping reversal would give: c → c + 2 G x.
  Mat3 kicked = Mat3::Zero();
  const Particles& p = rve.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 c = p.v[i] + 2.0 * G * p.x[i];
    kicked -= p.mass[i] * c * c.transpose() / rve.volume();
  }
  const Mat3 after = rve.advance(-G, fast_dt, 1).reynolds;
  const double jump = (after - before).norm();
  std::printf("reversal: |jump of sigma_R| = %.4g Pa, largest steady step %.4g Pa, a velocity kick %.4g Pa\n", jump,
              largest_step, (kicked - before).norm());
  // The reversal step is one more chaotic step: over 40 reversal times (20 each on two builds
  // that differ at round-off) its jump reached 1.25x the largest of the 400 steady steps before it
  // (and exceeded 1x at 12 of them), so 3x bounds that ensemble; a kick is ~800x.
  EXPECT_LE(jump, 3.0 * largest_step);
  EXPECT_GT((kicked - before).norm(), 100.0 * largest_step);  // the test could see a kick
  // Sheared back by 20: the shear stress has turned with the flow.
  Rve& back = rve;
  std::vector<double> sxz;
  for (int k = 0; k < 27; ++k) {
    const StressAverage s = back.advance(-G, fast_dt, 100);
    expect_whole(back, 108);
    if (k >= 7) sxz.push_back(shear_xz(s));
  }
  double mean = 0.0;
  for (double v : sxz) mean += v / static_cast<double>(sxz.size());
  EXPECT_LT(mean, 0.0);  // σ_xz = η γ̇ resists the flow: > 0 under ∂v_x/∂z > 0, < 0 reversed
  const double forward = static_cast<double>(rve.steps()) - (1 + 27 * 100), backward = 1 + 27 * 100;
  EXPECT_NEAR(back.deformation_gradient()(0, 2), fast_rate * fast_dt * (forward - backward), 1e-9);
}

// Inertial number above 0.1: the medium seed packing (864, porosity 0.548) at
// 40x the seed rate is a dense granular gas; it runs, whole, with its energy
// ledger closed. 20x faster still, collisions are no longer resolved: a guard
// stops it with its message and the RVE back at the start of that advance().
TEST(Stability, InertialNumberAboveATenthRunsOrStopsWithTheGuardMessage) {
  Packing pk = fcc_packing(6, 2.0, 0.2, rho);
  perturb(pk.particles, 4);
  Rve rve(ledger_params(), pk.particles, pk.lattice);
  const Series s = shear_to(rve, fast_rate, fast_dt, 100, 5.0, 15.0, 0.2);
  ASSERT_FALSE(HasFatalFailure());
  std::printf("864 spheres at %g 1/s: I = %.3g\n", fast_rate, s.inertial);
  EXPECT_GT(s.inertial, 0.1);
  EXPECT_LT(std::abs(rve.energy().residual()), verlet_tolerance * ledger_scale(rve.energy()));

  const Mat3 G = upper_shear(20.0 * fast_rate);
  const Rve::State start = rve.state();
  std::string message;
  try {
    for (int k = 0; k < 100; ++k) rve.advance(G, fast_dt, 10);
  } catch (const RveError& e) {
    message = e.what();
  }
  std::printf("at %g 1/s: %s\n", 20.0 * fast_rate, message.c_str());
  ASSERT_NE(message, "") << "collisions at 400 1/s and dt = 1.5e-4 s cannot be resolved";
  EXPECT_TRUE(message.find("overlap of particles") != std::string::npos ||
              message.find("relative to the imposed flow") != std::string::npos ||
              message.find("became unstable") != std::string::npos)
      << message;
  EXPECT_NE(message.find("RVE reset to step"), std::string::npos) << message;
  expect_whole(rve, 864);
}


// Dense FCC 7³ (1372 spheres, porosity 0.282, 2 mm gaps): sheared at the seed
// rate with the largest step the start-up check accepts, the crystal is loaded
// into contact and its network's stiffest modes are excited. An unstable step
// would create energy from nothing: the ledger's residual (imposed work minus
// what the packing holds and dissipated) would turn strongly negative.
EnergyLedger dense_shear(double dt_fraction, double gamma, double& deepest_stress) {
  const Packing pk = fcc_packing(7, 2.0, 0.2, rho);
  Rve rve(ledger_params(), pk.particles, pk.lattice);
  const double dt = dt_fraction * rve.critical_time_step();
  const double rate = 0.5;  // 1/s, the seed's
  const Mat3 G = upper_shear(rate);
  rve.set_at_rest_in_lab(G);  // the seed's start: the layers meet the sliding images
  deepest_stress = 0.0;
  const int chunk = std::max(1, static_cast<int>(std::lround(0.02 / (rate * dt))));  // Δγ = 0.02 per output
  while (rate * rve.time() < gamma) {
    const StressAverage s = rve.advance(G, dt, chunk);
    expect_whole(rve, 1372);
    expect_finite(s);
    if (::testing::Test::HasFatalFailure()) break;
    deepest_stress = std::max(deepest_stress, std::abs(shear_xz(s)));
  }
  EXPECT_EQ(rve.contact_count(), brute_force(rve.particles(), rve.lattice(), 1.0).count);
  return rve.energy();
}

TEST(Stability, DenseFcc1372AtTheLargestAcceptedStepStaysStable) {
  double peak = 0.0, peak_fine = 0.0;
  const EnergyLedger coarse = dense_shear(1.0, 0.5, peak), fine = dense_shear(0.25, 0.5, peak_fine);
  ASSERT_FALSE(HasFatalFailure());
  std::printf("dense 1372: peak |sigma_xz| %.4g / %.4g Pa; residual %.3g J (dt crit), %.3g J (dt crit/4) of %.3g J\n",
              peak, peak_fine, coarse.residual(), fine.residual(), ledger_scale(fine));
  EXPECT_GT(peak, 0.0);
  EXPECT_GT(coarse.residual(), -verlet_tolerance * ledger_scale(coarse));  // no energy from nothing
  EXPECT_GT(fine.residual(), -verlet_tolerance * ledger_scale(fine));
  // Both close only to ~0.3 % of the imposed work: the seed's start (the layers meet the
  // sliding images at |G x|) makes impacts whose overlaps exceed the start-up one the
  // critical step is computed at, so Verlet is far from converged there. Not a missing
  // term: the same run at crit/16 and crit/32 closes to 176 J and 70 J of 3.4e5 J
  // (5e-4, 2e-4), and its imposed work converges (3.32e5, 3.40e5 J against 1.0e5 J at crit).
}

// Polydisperse, diameters 0.1-0.3 m (ratio 3): r_c = 2 r_max + skin spans the
// largest pair and the skin (0.2 r_min) is smallest where the small spheres
// move fastest. Forces after each step against an all-pairs brute force over
// the images of the full lattice (Hertz alone: tangential law "none", no
// dashpots, so the force is a function of the positions).
TEST(Stability, PolydisperseRatioThreeForcesEqualBruteForceOverTheImages) {
  Packing pk = random_packing(160, 1.6, 0.1, 0.3, rho, 11);
  for (auto& r : pk.particles.radius.edit()) r *= 1.08;  // start in contact
  std::mt19937_64 rng(12);
  std::normal_distribution<double> g(0.0, 0.5);
  for (auto& v : pk.particles.v) v = Vec3(g(rng), g(rng), g(rng));  // m/s: fast small spheres
  RveParams prm = ledger_params();
  prm.contact.tangential = "none";
  Rve rve(prm, pk.particles, pk.lattice);
  Mat3 G = upper_shear(5.0);
  G(1, 1) = -0.5;  // and a compression: contacts tighten, the box thins
  const double dt = 1e-4;
  ASSERT_LT(dt, rve.critical_time_step());
  std::size_t checked = 0, without_rebuild = 0;
  for (int k = 0; k < 60; ++k) {
    const std::uint64_t builds = rve.neighbour_builds();
    rve.advance(G, dt, k % 2 == 0 ? 97 : 1);  // odd chunks: one step, often without a rebuild
    without_rebuild += rve.neighbour_builds() == builds;
    const Contacts ref = brute_force(rve.particles(), rve.lattice(), prm.contact.kn);
    ASSERT_EQ(rve.contact_count(), ref.count) << "at t = " << rve.time();
    double scale = 0.0;
    for (const auto& f : ref.force) scale = std::max(scale, f.norm());
    for (std::size_t i = 0; i < ref.force.size(); ++i)
      // Round-off: a sum of ~10 Hertz forces; positions ~1 m, overlaps ~1e-3 m.
      ASSERT_LT((rve.particles().force[i] - ref.force[i]).norm(), 1e-9 * scale) << "particle " << i << " t " << rve.time();
    checked += ref.count;
    expect_whole(rve, 160);
  }
  std::printf("polydisperse: %zu contacts checked, %zu checks without a rebuild, gamma %.3g\n", checked,
              without_rebuild, 5.0 * rve.time());
  EXPECT_GT(checked, 1000u);
  EXPECT_GT(without_rebuild, 5u);  // the skin was relied on, not a rebuild every step
}

// Initial overlaps: as Yade and LAMMPS do, overlaps up to Rve::overlap_limit
// are pushed apart (deeper ones are refused at the first step: OverlapGuard).
// With G = 0 nothing does work on the packing, so its mechanical energy
// (kinetic + stored) may only fall from the stored energy of the overlaps.
TEST(Stability, InitialOverlapsArePushedApartWithoutEnergyGain) {
  Packing pk = random_packing(200, 1.6, 0.19, 0.28, rho, 5);
  for (auto& r : pk.particles.radius.edit()) r *= 1.15;  // solid fraction 0.52: below jamming, can relax
  double deepest = 0.0;
  const Particles& q = pk.particles;
  for (std::size_t i = 0; i < q.size(); ++i)
    for (std::size_t j = i + 1; j < q.size(); ++j) {
      Vec3 d = q.x[j] - q.x[i];
      for (int a = 0; a < 3; ++a) d[a] -= 1.6 * std::round(d[a] / 1.6);  // minimum image of the cube
      deepest = std::max(deepest, (q.radius[i] + q.radius[j] - d.norm()) / std::min(q.radius[i], q.radius[j]));
    }
  ASSERT_GT(deepest, 0.05);
  ASSERT_LT(deepest, Rve::overlap_limit);  // the relaxing branch, not the refused one
  Rve rve(ledger_params(), pk.particles, pk.lattice);
  const double dt = 5e-5;
  rve.advance(Mat3::Zero(), dt, 1);
  const double e0 = rve.energy().kinetic0 + rve.energy().stored0;
  const std::size_t contacts0 = rve.contact_count();
  double highest = 0.0;
  for (int k = 0; k < 100; ++k) {
    rve.advance(Mat3::Zero(), dt, 200);
    expect_whole(rve, 200);
    highest = std::max(highest, rve.energy().kinetic + rve.energy().stored);
  }
  std::printf("overlaps: deepest %.3g r, E0 %.4g J, highest %.4g J, stored %.3g -> %.3g J, contacts %zu -> %zu\n",
              deepest, e0, highest, rve.energy().stored0, rve.energy().stored, contacts0, rve.contact_count());
  // Verlet's energy error at this step is ~1e-4 of the energy in flight (ledger residuals above).
  EXPECT_LT(highest, e0 * (1.0 + 1e-3));
  EXPECT_LT(rve.energy().stored, 0.05 * rve.energy().stored0);  // pushed apart
}

// Isochoric compression (Lzz shrinks, Lxx Lyy grow, the porosity stays 0.738):
// only the thin-box guard can stop it. It names the axis, and keeps the last
// good step: valid, whole, the volume unchanged, restorable and runnable.
TEST(Stability, IsochoricCompressionStopsAtTheThinBoxWithTheLastGoodStateKept) {
  // 32 spheres, porosity 0.92: room to spread in x, y (a denser packing is
  // squeezed into the overlap guard first, which is not this case).
  Packing pk = fcc_packing(2, 1.2, 0.2, rho);
  Rve rve(ledger_params(), pk.particles, pk.lattice);
  const double rate = 2.0, dt = 1e-4;  // Lzz 1.2 m → 2 r_c = 0.44 m in 0.5 s
  Mat3 G = Mat3::Zero();
  G(0, 0) = G(1, 1) = 0.5 * rate, G(2, 2) = -rate;
  std::string message;
  try {
    for (int k = 0; k < 100; ++k) {
      rve.advance(G, dt, 100);
      expect_whole(rve, 32);
      ASSERT_FALSE(HasFatalFailure());
    }
  } catch (const RveError& e) {
    message = e.what();
  }
  std::printf("thin box: %s\n", message.c_str());
  EXPECT_NE(message.find("too thin along z"), std::string::npos) << message;
  expect_whole(rve, 32);
  EXPECT_GE(rve.lattice()(2, 2), 2.0 * rve.cutoff());
  EXPECT_LT(rve.lattice()(2, 2) * (1.0 - rate * dt), 2.0 * rve.cutoff());  // one more step breaks it
  // L ← (I + U dt) L (design.md): each step scales V by det(I + U dt) = (1 + ε̇dt/2)²(1 − ε̇dt), 1 − O(dt²).
  const double per_step = std::pow(1.0 + 0.5 * rate * dt, 2) * (1.0 - rate * dt);
  EXPECT_NEAR(rve.volume(), 1.728 * std::pow(per_step, static_cast<double>(rve.steps())), 1e-12);
  EXPECT_GT(rve.porosity(), 0.0);
  EXPECT_LT(rve.porosity(), 1.0);
  Rve resumed = Rve::restore(rve.params(), rve.state());
  EXPECT_NO_THROW(resumed.advance(-G, dt, 100));  // expanding back runs on
}

}  // namespace
}  // namespace talus::dem

