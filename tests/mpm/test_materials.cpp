// Materials against analytic responses: linear elastic uniaxial strain, objectivity of
// the Jaumann update under rigid spin, Drucker-Prager yield, flow direction and a
// constant-mean-stress shear path with a hand-computed yield stress.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "mpm/materials/drucker_prager.hpp"
#include "mpm/materials/linear_elastic.hpp"

using namespace talus::mpm;
using Eigen::Matrix3d;

namespace {
struct Slot {
  std::array<double, kStateValues> v{};
  StateRef ref() { return {std::span<double, kStateValues>(v.data(), kStateValues), nullptr, 0}; }
};
double tau_of(const Matrix3d& s) {
  const Matrix3d dev = s - s.trace() / 3 * Matrix3d::Identity();
  return std::sqrt(0.5 * dev.squaredNorm());
}
}  // namespace

TEST(LinearElastic, UniaxialStrainMatchesConstrainedModulus) {
  const double E = 1e7, nu = 0.25;
  LinearElastic m(E, nu);
  const double lambda = E * nu / ((1 + nu) * (1 - 2 * nu)), mu = E / (2 * (1 + nu));  // Lame constants
  Matrix3d G = Matrix3d::Zero();
  G(0, 0) = -0.02;  // 1/s, compression
  Matrix3d s = Matrix3d::Zero();
  Slot st;
  const double dt = 1e-3;
  for (int i = 0; i < 500; ++i) s = m.update(G, dt, s, st.ref());
  const double eps = -0.02 * 0.5;  // total log strain increment sum (rate form is additive)
  // Additive rate form with no spin: exact up to round-off of 500 additions.
  EXPECT_NEAR(s(0, 0), (lambda + 2 * mu) * eps, 1e-9 * E);
  EXPECT_NEAR(s(1, 1), lambda * eps, 1e-9 * E);
  EXPECT_NEAR(s(2, 2), lambda * eps, 1e-9 * E);
  EXPECT_NEAR(s(0, 1), 0.0, 1e-9 * E);
  EXPECT_NEAR(m.wave_speed(2000, st.ref()), std::sqrt((lambda + 2 * mu) / 2000), 1e-12);
}

TEST(LinearElastic, RigidSpinRotatesPrestressAndKeepsInvariants) {
  LinearElastic m(1e7, 0.3);
  Matrix3d s0;
  s0 << -3e4, 1e3, 0, 1e3, -1e4, 0, 0, 0, -2e4;
  const double w = 2.0;  // rad/s about z: v = w x (-y, x)
  Matrix3d G = Matrix3d::Zero();
  G(0, 1) = -w;
  G(1, 0) = w;
  const double dt = 1e-3;
  const int n = 785;  // ~ pi/2 / (w dt)
  Matrix3d s = s0;
  Slot st;
  for (int i = 0; i < n; ++i) s = m.update(G, dt, s, st.ref());
  // Invariants: the Hughes-Winget rotation is exactly orthogonal, so only round-off.
  EXPECT_NEAR(s.trace(), s0.trace(), 1e-9 * 3e4);
  EXPECT_NEAR(s.squaredNorm(), s0.squaredNorm(), 1e-9 * 1e9);
  EXPECT_NEAR(s.determinant() / s0.determinant(), 1.0, 1e-9);
  // Direction: rotated by angle n * 2 atan(w dt / 2) (the Cayley map's exact angle).
  const double a = n * 2 * std::atan(0.5 * w * dt);
  Matrix3d R = Matrix3d::Identity();
  R(0, 0) = R(1, 1) = std::cos(a);
  R(0, 1) = -std::sin(a);
  R(1, 0) = std::sin(a);
  EXPECT_LT((s - R * s0 * R.transpose()).norm(), 1e-6 * s0.norm());  // accumulated round-off over 785 steps
}

namespace {
DruckerPrager::Parameters sand(double psi, double c = 0) {
  DruckerPrager::Parameters p;
  p.youngs_modulus = 1e7;
  p.poisson_ratio = 0.3;
  p.friction_angle = 30;
  p.dilatancy_angle = psi;
  p.cohesion = c;
  return p;
}
}  // namespace

TEST(DruckerPrager, PlaneStrainConeByHand) {
  DruckerPrager m(sand(10));
  const double t = std::tan(30 * std::numbers::pi / 180), tb = std::tan(10 * std::numbers::pi / 180);
  // de Souza Neto Eq. 6.124 by hand: eta = 3 tan(phi) / sqrt(9 + 12 tan^2 phi).
  EXPECT_NEAR(m.eta(), 3 * t / std::sqrt(9 + 12 * t * t), 1e-15);
  EXPECT_NEAR(m.eta(), 0.480384461, 1e-9);
  EXPECT_NEAR(m.eta_bar(), 3 * tb / std::sqrt(9 + 12 * tb * tb), 1e-15);
}

TEST(DruckerPrager, ConstantMeanStressShearYieldsAtHandComputedStress) {
  // Isochoric deviatoric strain from an isotropic state -p0 I: the mean stress stays -p0
  // elastically, tau = sqrt(3) G e; with psi = 0 it stays -p0 plastically too, and tau
  // saturates at eta p0.
  DruckerPrager m(sand(0));
  const double p0 = 1e5, G = m.shear_modulus();
  Matrix3d s = -p0 * Matrix3d::Identity();
  Slot st;
  Matrix3d Gv = Matrix3d::Zero();
  Gv(0, 0) = -1.0;
  Gv(1, 1) = 0.5;
  Gv(2, 2) = 0.5;  // 1/s
  const double dt = 1e-6, e_yield = m.eta() * p0 / (std::sqrt(3.0) * G);
  const int n_half = int(0.5 * e_yield / dt);
  for (int i = 0; i < n_half; ++i) s = m.update(Gv, dt, s, st.ref());
  EXPECT_NEAR(tau_of(s), std::sqrt(3.0) * G * n_half * dt, 1e-9 * p0);  // elastic branch, round-off
  EXPECT_EQ(st.v[DruckerPrager::kReturn], 0.0);
  for (int i = 0; i < 4 * n_half; ++i) s = m.update(Gv, dt, s, st.ref());
  EXPECT_EQ(st.v[DruckerPrager::kReturn], 1.0);
  EXPECT_NEAR(tau_of(s), m.eta() * p0, 1e-9 * p0);         // on the cone, round-off
  EXPECT_NEAR(s.trace() / 3, -p0, 1e-9 * p0);              // no dilatancy: no mean stress change
  EXPECT_NEAR(st.v[DruckerPrager::kPlasticVolume], 0.0, 1e-15);
}

TEST(DruckerPrager, PlasticFlowDirectionFollowsDilatancy) {
  for (double psi : {0.0, 10.0, 20.0}) {
    DruckerPrager m(sand(psi, 2e3));
    const double K = m.bulk_modulus(), G = m.shear_modulus();
    // A trial stress well outside the cone.
    Matrix3d trial;
    trial << -5e4, 3e4, 0, 3e4, -1e4, 0, 0, 0, -2e4;
    ASSERT_GT(m.yield(trial), 0);
    double dg = 0;
    int kind = 0;
    const Matrix3d out = m.return_map(trial, dg, kind);
    ASSERT_EQ(kind, 1);
    // Plastic strain = C^-1 (trial - out); its volumetric / deviatoric-norm ratio is
    // sqrt(2) eta_bar from dg/dsigma = s / (2 tau) + eta_bar I / 3 (hand derivation).
    const Matrix3d d = trial - out;
    const double ev = d.trace() / (3 * K);
    const Matrix3d dev = (d - d.trace() / 3 * Matrix3d::Identity()) / (2 * G);
    EXPECT_NEAR(ev / dev.norm(), std::sqrt(2.0) * m.eta_bar(), 1e-10) << "psi " << psi;
    // Deviatoric flow is parallel to the trial deviator (radial return).
    const Matrix3d s_tr = trial - trial.trace() / 3 * Matrix3d::Identity();
    EXPECT_NEAR((dev.normalized() - s_tr.normalized()).norm(), 0.0, 1e-10);
    EXPECT_NEAR(m.yield(out), 0.0, 1e-9 * 5e4);
  }
}

TEST(DruckerPrager, RandomStrainPathsStayInsideTheYieldSurface) {
  DruckerPrager::Parameters p = sand(5, 1e3);
  p.tension_cutoff = 500;  // below the apex xi c / eta
  DruckerPrager m(p);
  std::mt19937 rng(7);
  std::normal_distribution<double> n01;
  Matrix3d s = -2e4 * Matrix3d::Identity();
  Slot st;
  int plastic = 0, apex = 0;
  for (int i = 0; i < 20000; ++i) {
    Matrix3d Gv;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) Gv(a, b) = n01(rng);
    Gv += 0.3 * Matrix3d::Identity() * std::sin(i * 1e-3);  // slow swings of compression and extension
    s = m.update(Gv, 2e-4, s, st.ref());
    // Inside or on the cone and the cutoff, to round-off of stresses ~1e4 Pa.
    ASSERT_LE(m.yield(s), 1e-8 * 1e4) << "step " << i;
    ASSERT_LE(s.trace() / 3, m.apex() + 1e-8 * 1e4) << "step " << i;
    plastic += st.v[DruckerPrager::kReturn] == 1;
    apex += st.v[DruckerPrager::kReturn] == 2;
  }
  EXPECT_NEAR(m.apex(), 500.0, 1e-12);
  EXPECT_GT(plastic, 100);  // the path does exercise both returns
  EXPECT_GT(apex, 10);
}
