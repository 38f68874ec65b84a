// Re-basis of a thin box (design.md Conventions, LAMMPS UEF): lower-triangle
// shear, which the flip cannot reduce, runs to large strain; the physics is
// unchanged across a re-basis; the deformation history survives it.
#include <gtest/gtest.h>

#include <cmath>

#include "dem/lattice.hpp"
#include "dem/packing.hpp"
#include "dem/rve.hpp"

namespace talus::dem {
namespace {

constexpr double seed_dt = 3.688e-5;  // s, the seed cases' DEM step
// 1/s: γ = 10 in 5400 steps; the flow step stays near 1.7e-3 m, 15 times below 0.25 r_min = 0.025 m.
constexpr double fast = 50.0;

// The seed's material 100 × stiffer (k_n = 2e9): 100 × the seed rate with the
// soft k_n drives overlaps past Rve::overlap_limit (half the radius), which
// these lattice tests are not about; stiffer, the deepest stays near 0.1 r.
RveParams stiff() {
  RveParams p;
  p.contact.kn = 2e9;
  return p;
}

Mat3 lower_shear(double rate) {
  Mat3 G = Mat3::Zero();
  G(2, 0) = rate;  // ∂v_z/∂x
  return G;
}

// Brute force over the full lattice of the current basis: pairs overlapping
// through any image x_j + L n (the RVE itself uses reduced imaging vectors).
std::size_t brute_force_contacts(const Rve& rve) {
  const auto& p = rve.particles();
  const Mat3 L = reduced_lattice(rve.lattice(), reduction_of(rve.lattice()));  // same lattice, short vectors
  std::size_t count = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double reach = p.radius[i] + p.radius[j];
      for (int c = -1; c <= 1; ++c)
        for (int b = -1; b <= 1; ++b)
          for (int a = -2; a <= 2; ++a)
            if ((p.x[j] + L * Vec3(a, b, c) - p.x[i]).squaredNorm() < reach * reach) ++count;
    }
  return count;
}

void expect_inside_box(const Rve& rve) {
  for (std::size_t i = 0; i < rve.particles().size(); ++i)
    for (int a = 0; a < 3; ++a) {
      ASSERT_GE(rve.particles().x[i][a], -0.5 * rve.lattice()(a, a)) << i;
      ASSERT_LT(rve.particles().x[i][a], 0.5 * rve.lattice()(a, a)) << i;
    }
}

// The review case: 864 FCC spheres under ∂v_z/∂x stopped with the thin-box
// error at γ ≈ 4.4 (Lzz = L/√(1+γ²) < 2 r_c). With the re-basis it runs past γ = 10.
TEST(LatticeRebase, LowerShearOfTheSeedPackingRunsPastStrainTen) {
  const Packing pk = fcc_packing(6, 2.0, 0.2, 2650.0);
  Rve rve(stiff(), pk.particles, pk.lattice);
  const Mat3 G = lower_shear(fast);
  rve.set_at_rest_in_lab(G);  // the seed's start: collisions with the sliding images
  double thinnest = 2.0;
  while (fast * rve.time() < 10.2) {
    ASSERT_NO_THROW(rve.advance(G, seed_dt, 200)) << "at γ = " << fast * rve.time();
    ASSERT_EQ(rve.particles().size(), 864u);
    expect_inside_box(rve);
    for (int a = 0; a < 3; ++a) thinnest = std::min(thinnest, rve.lattice()(a, a));
  }
  // Without re-basis Lzz would be 2/√(1+10.2²) = 0.195 m; with it the box stays
  // within 0.75 of a cube (Lxx Lyy Lzz = 8 m³, the gate of Rve::rebase_gate).
  EXPECT_GE(thinnest, Rve::rebase_gate * 2.0);
  EXPECT_GE(rve.rebases(), 1u);
  EXPECT_NEAR(rve.volume(), 8.0, 1e-10);  // isochoric flow, det(L B) = det L
  // F = Q L B⁻¹ L0⁻¹ against the analytic I + γ e_z⊗e_x: the exact lattice step
  // leaves round-off of 5500 products (measured 2e-12).
  Mat3 F = Mat3::Identity();
  F(2, 0) = fast * rve.time();
  EXPECT_LT((rve.deformation_gradient() - F).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(rve.basis_change().cast<double>().determinant(), 1.0);
  // Every contact is found in the re-based box.
  const StressAverage s = rve.advance(G, seed_dt, 1);
  ASSERT_GT(s.contacts, 0u);
  EXPECT_EQ(s.contacts, brute_force_contacts(rve));
}

// Shear the 864 packing to γ = 0.6 (below the gate: no automatic re-basis yet).
Rve sheared_before_rebase() {
  const Packing pk = fcc_packing(6, 2.0, 0.2, 2650.0);
  Rve rve(stiff(), pk.particles, pk.lattice);
  rve.set_at_rest_in_lab(lower_shear(fast));
  rve.advance(lower_shear(fast), seed_dt, 325);  // γ = 0.60
  return rve;
}

TEST(LatticeRebase, ForcedRebaseLeavesTheLabStressAndContactsUnchanged) {
  Rve rve = sheared_before_rebase();
  const Mat3 G = lower_shear(fast);
  EXPECT_EQ(rve.rebases(), 0u);
  const Mat3 F_before = rve.deformation_gradient();
  const double V_before = rve.volume();
  const StressAverage before = rve.measure(G);
  ASSERT_GT(before.contacts, 100u);
  const Mat3 L_before = rve.lattice();
  // Gain 1: re-base whenever a better basis exists (at γ = 0.6, a1 − a3 is shorter than a1).
  ASSERT_TRUE(rve.rebase(G, 1.0));
  EXPECT_EQ(rve.rebases(), 1u);
  EXPECT_GT(std::min({rve.lattice()(0, 0), rve.lattice()(1, 1), rve.lattice()(2, 2)}),
            std::min({L_before(0, 0), L_before(1, 1), L_before(2, 2)}));
  const StressAverage after = rve.measure(G);
  EXPECT_EQ(after.contacts, before.contacts);
  // Same contacts, branch vectors and springs, rotated: round-off of a few
  // products per contact on stresses of 1e5 Pa.
  const double scale = before.contact.cwiseAbs().maxCoeff();
  EXPECT_LT((after.contact - before.contact).cwiseAbs().maxCoeff(), 1e-12 * scale);
  EXPECT_LT((after.reynolds - before.reynolds).cwiseAbs().maxCoeff(), 1e-12 * before.reynolds.cwiseAbs().maxCoeff());
  EXPECT_NEAR(after.kinetic_energy, before.kinetic_energy, 1e-12 * before.kinetic_energy);
  EXPECT_LT((rve.deformation_gradient() - F_before).cwiseAbs().maxCoeff(), 1e-14);  // same lattice, new basis
  EXPECT_NEAR(rve.volume(), V_before, 1e-13);
  expect_inside_box(rve);
  EXPECT_EQ(after.contacts, brute_force_contacts(rve));
  // The lattice is the same set of points: Q L = (Q L)_before B.
  // (deformation_gradient() above checks it through B; here the basis itself.)
  // A second call finds nothing better.
  EXPECT_FALSE(rve.rebase(G, 1.0));
}

TEST(LatticeRebase, UpperShearAndTheSeedLoadingNeverRebase) {
  // Upper shear keeps min L_ii = V^(1/3) (the flip reduces it); the complex
  // loading of the seed compresses x, where the short vector a1 caps any basis.
  const Packing pk = fcc_packing(3, 1.0, 0.2, 2650.0);
  Mat3 Gu = Mat3::Zero(), Gc = Mat3::Zero();
  Gu(0, 2) = fast;
  Gc(0, 0) = -3.0, Gc(0, 2) = 15.0;  // the seed's, 100 × faster
  Rve upper(stiff(), pk.particles, pk.lattice), complex(stiff(), pk.particles, pk.lattice);
  upper.set_at_rest_in_lab(Gu);
  complex.set_at_rest_in_lab(Gc);
  upper.advance(Gu, seed_dt, 6000);  // γ = 11
  complex.advance(Gc, seed_dt, 2700);  // Lxx → 0.74
  EXPECT_EQ(upper.rebases(), 0u);
  EXPECT_EQ(complex.rebases(), 0u);
  EXPECT_FALSE(upper.rebase(Gu, 1.0));
  EXPECT_FALSE(complex.rebase(Gc, 1.0));
  EXPECT_EQ(upper.basis_change(), IMat3::Identity());
  EXPECT_EQ(upper.rotation(), Mat3::Identity());
}

TEST(LatticeRebase, RestoreContinuesBitwiseAcrossARebase) {
  const Mat3 G = lower_shear(fast);
  Rve original = sheared_before_rebase();
  original.advance(G, seed_dt, 130);  // γ = 0.84: the gate (γ = 0.88) is 20 steps ahead
  ASSERT_EQ(original.rebases(), 0u);
  const Rve::State saved = original.state();
  Rve restored = Rve::restore(stiff(), saved);
  original.advance(G, seed_dt, 300);
  restored.advance(G, seed_dt, 300);
  ASSERT_EQ(original.rebases(), 1u);
  // And a state saved after the re-basis, between two neighbour builds.
  for (int k = 0; k < 100 && original.state().x_at_build == original.particles().x; ++k) {
    original.advance(G, seed_dt, 1);
    restored.advance(G, seed_dt, 1);
  }
  const Rve::State later = original.state();
  ASSERT_NE(later.x_at_build, later.particles.x);
  EXPECT_EQ(later.rebases, 1u);
  Rve restored_later = Rve::restore(stiff(), later);
  const StressAverage a = original.advance(G, seed_dt, 300);
  const StressAverage b = restored.advance(G, seed_dt, 300);
  const StressAverage c = restored_later.advance(G, seed_dt, 300);
  for (const Rve* r : {&restored, &restored_later}) {
    for (std::size_t i = 0; i < original.particles().size(); ++i) {
      ASSERT_EQ(original.particles().x[i], r->particles().x[i]) << i;
      ASSERT_EQ(original.particles().v[i], r->particles().v[i]) << i;
      ASSERT_EQ(original.particles().omega[i], r->particles().omega[i]) << i;
    }
    EXPECT_EQ(original.lattice(), r->lattice());
    EXPECT_EQ(original.rotation(), r->rotation());
    EXPECT_EQ(original.basis_change(), r->basis_change());
    EXPECT_EQ(original.deformation_gradient(), r->deformation_gradient());
  }
  EXPECT_EQ(a.contact, b.contact);
  EXPECT_EQ(a.contact, c.contact);
  EXPECT_GT(a.contacts, 0u);
}

TEST(LatticeRebase, RestoreRefusesABasisChangeThatIsNotUnimodular) {
  Rve::State s = sheared_before_rebase().state();
  s.basis = IMat3::Identity();
  s.basis(0, 0) = 2;  // det 2: not a basis of the same lattice
  EXPECT_THROW(Rve::restore(stiff(), s), std::invalid_argument);
}

TEST(LatticeRebase, GaussReductionFindsTheCubeOfAnIntegerShear) {
  // L of the lower shear at γ = 2 in the QR frame: the lattice is the cube again.
  Mat3 F = Mat3::Identity();
  F(2, 0) = 2.0;
  Mat3 Q, L;
  positive_qr(F, Q, L);
  Rebasis r;
  ASSERT_TRUE(find_rebasis(L, Rve::rebase_gain, r));
  EXPECT_LT((r.L - Mat3::Identity()).cwiseAbs().maxCoeff(), 1e-14);  // unit cube, round-off
  EXPECT_LT((L * r.B.cast<double>() - r.R * r.L).cwiseAbs().maxCoeff(), 1e-14);  // L B = R L_new
  EXPECT_EQ(r.B.cast<double>().determinant(), 1.0);
  EXPECT_LT((r.R.transpose() * r.R - Mat3::Identity()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_GT(r.R.determinant(), 0.0);
  EXPECT_EQ(unimodular_inverse(r.B) * r.B.cast<double>(), Mat3::Identity());
}

}  // namespace
}  // namespace talus::dem
