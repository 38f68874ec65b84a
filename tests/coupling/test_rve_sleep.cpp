// Quiescent RVEs (materials[].rve.sleep, coupling/rve_sleep.hpp). The oracle is an RVE
// frozen by hand: a copy of the point's RVE taken when it falls asleep and never
// advanced. Bitwise: the sleeping point's RVE image and the stress it returns against
// the frozen copy and the stress it had; after waking, every stress against the frozen
// copy advanced directly under the same loading (the same RVE, the same substeps).
// Within a stated tolerance: the RVE clock plus the slept time against the run's
// (sums of the same steps in another order: round-off) and the deformation a sleep
// skips against an awake twin (first order in the skipped strain, which sleep_strain
// bounds). Rollback and the state image keep the sleep exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>

#include "coupling/dem_rve_keys.hpp"
#include "coupling/dem_rve_material.hpp"
#include "coupling/rve_state_bytes.hpp"
#include "scene/scene.hpp"
#include "seed_packing.hpp"

using namespace talus;
using coupling::DemRve;
using coupling::RvePointState;
using dem::Mat3;

namespace {

constexpr double kSleepStrain = 1e-4;

// The dense FCC packing of the 7-cell seed case, 3 cells of it (108 spheres: seconds under ASan), with sleep on: falls asleep at a strain
// increment of 1e-6 per step, skips at most 1e-4 per sleep; equilibrium at the
// preparation's 1e-3 unbalanced ratio and K/(pV) 1e-6.
DemRve sleeping_material() {
  auto packing = std::make_shared<const coupling::PreparedPacking>(seed_fcc_packing(3, "history", 3 * 2.0 / 7));
  return DemRve(packing, {.dt_dem = kDtDem,
                          .sleep = true,
                          .sleep_tolerances = {.strain_increment = 1e-6,
                                               .strain = kSleepStrain,
                                               .unbalanced_force = 1e-3, .kinetic_energy = 1e-6}});
}

mpm::StateRef ref(mpm::MaterialState& s) {
  static std::array<double, mpm::kStateValues> values{};
  return {std::span<double, mpm::kStateValues>(values), &s, 7};
}

RvePointState& point(std::unique_ptr<mpm::MaterialState>& s) { return static_cast<RvePointState&>(*s); }

std::vector<std::byte> image(const dem::Rve& rve) {
  std::vector<std::byte> out;
  coupling::pack_rve_state(rve.state(), out);
  return out;
}

Mat3 squeeze() {
  Mat3 G = Mat3::Zero();
  G(2, 2) = -0.5;  // 5e-4 per step: awake
  return G;
}
Mat3 shear() {
  Mat3 G = Mat3::Zero();
  G(0, 2) = 5.0;  // 5e-3 per step: wakes any sleeper
  return G;
}
// Pure extension in x, contraction in y: |G| dt = sqrt(2) 1.5e-5 per step: a sleeper sleeps on
// (4 steps within 1e-4), an awake point stays awake (above 1e-6).
Mat3 creep() {
  Mat3 G = Mat3::Zero();
  G(0, 0) = 0.015, G(1, 1) = -0.015;
  return G;
}

// A point squeezed into contact (80 steps, awake), then held until it falls asleep.
std::unique_ptr<mpm::MaterialState> asleep_point(const DemRve& m, Mat3* held_stress = nullptr, int* steps = nullptr) {
  auto s = m.make_state();
  int n = 0;
  for (; n < 80; ++n) {
    m.update(squeeze(), kDtMpm, Mat3::Zero(), ref(*s));
    EXPECT_FALSE(point(s).sleep.asleep) << "step " << n << ": a strain of 5e-4 per step is above the tolerance";
  }
  Mat3 sigma = Mat3::Zero();
  for (int hold = 0; hold < 50 && !point(s).sleep.asleep; ++hold, ++n) sigma = m.update(Mat3::Zero(), kDtMpm, Mat3::Zero(), ref(*s));
  EXPECT_TRUE(point(s).sleep.asleep) << "held still, the squeezed lattice is in equilibrium";
  if (held_stress) *held_stress = sigma;
  if (steps) *steps = n;
  return s;
}

}  // namespace

TEST(RveSleep, AWokenRveContinuesAsTheFrozenOne) {
  const DemRve m = sleeping_material();
  const int n = m.substeps(kDtMpm);
  Mat3 held;
  int steps = 0;
  auto s = asleep_point(m, &held, &steps);
  const dem::Rve frozen = point(s).rve();
  const std::vector<std::byte> frozen_image = image(frozen);
  ASSERT_GT(held.norm(), 0.0) << "the squeeze should leave a stress";
  const double spent = point(s).particle_steps;
  // Asleep under a loading below the tolerance: the stress it had, its RVE untouched.
  for (int k = 0; k < 4; ++k, ++steps) {
    const Mat3 sigma = m.update(creep(), kDtMpm, held, ref(*s));  // the point's stress, as the solver passes it
    EXPECT_EQ(sigma, held) << "sleeping step " << k;
    EXPECT_TRUE(point(s).sleep.asleep);
  }
  EXPECT_EQ(image(point(s).rve()), frozen_image) << "a sleeping RVE is not stepped";
  EXPECT_EQ(point(s).particle_steps, spent);
  EXPECT_EQ(point(s).run.slept_updates, 4u);
  EXPECT_EQ(point(s).run.particle_steps_saved, 4.0 * n * 108);
  const double skipped = 4 * creep().norm() * kDtMpm;
  EXPECT_DOUBLE_EQ(point(s).sleep.strain, skipped);
  // The deformation the sleep skipped, against an awake twin of the frozen RVE under the same
  // creep: first order in the skipped strain (|ΔF| <= |Σ G dt| |F|), plus its square (1e-8).
  dem::Rve twin = frozen;
  for (int k = 0; k < 4; ++k) twin.advance(creep(), kDtMpm / n, n);
  const Mat3 F = frozen.deformation_gradient();
  EXPECT_LE((twin.deformation_gradient() - F).norm(), skipped * F.norm() * (1 + 1e-3));
  EXPECT_GT((twin.deformation_gradient() - F).norm(), 0.5 * skipped) << "the twin did deform";
  // A loading change wakes it: from then on, the frozen copy advanced directly, bitwise.
  dem::Rve direct = frozen;
  for (int k = 0; k < 20; ++k, ++steps) {
    const Mat3 sigma = m.update(shear(), kDtMpm, held, ref(*s));
    ASSERT_EQ(sigma, direct.advance(shear(), kDtMpm / n, n).last) << "woken step " << k;
    EXPECT_FALSE(point(s).sleep.asleep);
  }
  EXPECT_EQ(image(point(s).rve()), image(direct));
  EXPECT_EQ(point(s).sleep.strain, 0.0) << "waking ends the sleep's strain sum";
  // Its clock plus the time it slept is the run's: sums of the same steps, round-off apart.
  const double t = steps * kDtMpm;
  EXPECT_NEAR(point(s).rve().time() + point(s).sleep.skipped_time, t, 1e-12 * t);
  EXPECT_DOUBLE_EQ(point(s).sleep.skipped_time, 4 * kDtMpm);
}

TEST(RveSleep, ASpinAndAStrainPastTheToleranceWakeIt) {
  const DemRve m = sleeping_material();
  auto s = asleep_point(m);
  // A rigid spin: a sleeping point does not rotate its stress, so a spin is loading too.
  Mat3 W = Mat3::Zero();
  W(0, 2) = 0.05, W(2, 0) = -0.05;  // |W| dt = 7.1e-5: one step stays asleep, the second wakes it
  m.update(W, kDtMpm, Mat3::Zero(), ref(*s));
  EXPECT_TRUE(point(s).sleep.asleep);
  m.update(W, kDtMpm, Mat3::Zero(), ref(*s));
  EXPECT_FALSE(point(s).sleep.asleep) << "the summed rotation 1.4e-4 passed the tolerance 1e-4";
  EXPECT_EQ(point(s).run.slept_updates, 1u);
  // A steady creep above the increment to fall asleep keeps it awake: it is stepped, not skipped.
  for (int k = 0; k < 10; ++k) {
    m.update(creep(), kDtMpm, Mat3::Zero(), ref(*s));
    EXPECT_FALSE(point(s).sleep.asleep) << "creep step " << k;
  }
  EXPECT_EQ(point(s).run.slept_updates, 1u);
}

TEST(RveSleep, AnRveThatMovesStaysAwake) {
  // The squeezed lattice, its particles given peculiar velocities: held still (no loading),
  // it is not in equilibrium. The kinetic ratio is K / (p V) of the state after the step.
  const DemRve m = sleeping_material();
  auto s = m.make_state();
  for (int k = 0; k < 80; ++k) m.update(squeeze(), kDtMpm, Mat3::Zero(), ref(*s));
  dem::Rve::State st = point(s).rve().state();
  for (std::size_t i = 0; i < st.particles.size(); ++i)
    st.particles.v[i] = 0.05 * dem::Vec3(std::sin(1.0 * i), std::cos(2.0 * i), std::sin(3.0 * i));
  point(s).rve() = dem::Rve::restore(point(s).rve().params(), st);
  const Mat3 sigma = m.update(Mat3::Zero(), kDtMpm, Mat3::Zero(), ref(*s));
  EXPECT_FALSE(point(s).sleep.asleep);
  double K = 0.0;
  const dem::Particles& p = point(s).rve().particles();
  for (std::size_t i = 0; i < p.size(); ++i) K += 0.5 * p.mass[i] * p.v[i].squaredNorm();
  const double pressure = -sigma.trace() / 3.0;
  EXPECT_NEAR(point(s).kinetic_ratio, K / (pressure * point(s).rve().volume()), 1e-10 * point(s).kinetic_ratio);
  EXPECT_GT(point(s).kinetic_ratio, 1e-6);
}

TEST(RveSleep, ARolledBackStepRestoresTheSleep) {
  const DemRve m = sleeping_material();
  Mat3 held;
  auto s = asleep_point(m, &held);
  const std::vector<std::byte> frozen_image = image(point(s).rve());
  const coupling::SleepState asleep = point(s).sleep;
  // A step that woke it, rolled back: asleep again, the same RVE, the stress it had.
  s->mark_step_start();
  EXPECT_NE(m.update(shear(), kDtMpm, Mat3::Zero(), ref(*s)), held);
  EXPECT_FALSE(point(s).sleep.asleep);
  s->roll_back_step();
  EXPECT_EQ(point(s).sleep, asleep);
  EXPECT_EQ(image(point(s).rve()), frozen_image);
  s->mark_step_start();
  EXPECT_EQ(m.update(creep(), kDtMpm, held, ref(*s)), held) << "the retried step sleeps on";
  // A step that put an awake point to sleep, rolled back: awake again.
  auto a = m.make_state();
  for (int k = 0; k < 80; ++k) m.update(squeeze(), kDtMpm, Mat3::Zero(), ref(*a));
  a->mark_step_start();
  const Mat3 first = m.update(Mat3::Zero(), kDtMpm, Mat3::Zero(), ref(*a));
  ASSERT_TRUE(point(a).sleep.asleep);
  const std::uint64_t sleeps = point(a).run.sleeps;
  a->roll_back_step();
  EXPECT_FALSE(point(a).sleep.asleep);
  EXPECT_EQ(point(a).run.sleeps, sleeps - 1);
  EXPECT_EQ(m.update(Mat3::Zero(), kDtMpm, Mat3::Zero(), ref(*a)), first) << "the replay is bitwise";
}

TEST(RveSleep, TheStateImageKeepsTheSleep) {
  const DemRve m = sleeping_material();
  Mat3 held;
  auto s = asleep_point(m, &held);
  m.update(creep(), kDtMpm, held, ref(*s));  // a sleep with some strain summed
  std::vector<std::byte> bytes;
  s->pack(bytes);
  auto b = m.make_state();
  std::span<const std::byte> in(bytes);
  b->unpack(in);
  EXPECT_TRUE(in.empty());
  EXPECT_EQ(point(b).sleep, point(s).sleep);
  EXPECT_EQ(point(b).run.slept_updates, point(s).run.slept_updates);
  EXPECT_EQ(point(b).run.particle_steps_saved, point(s).run.particle_steps_saved);
  Mat3 sigma_s = held, sigma_b = held;  // each point's stress, passed back as the solver does
  for (const Mat3& G : {creep(), creep(), shear(), shear()}) {
    sigma_s = m.update(G, kDtMpm, sigma_s, ref(*s)), sigma_b = m.update(G, kDtMpm, sigma_b, ref(*b));
    EXPECT_EQ(sigma_s, sigma_b);
  }
  // A sleep record of values no run makes is refused.
  std::vector<std::byte> bad = bytes;
  const double minus = -1.0;
  std::memcpy(bad.data() + bad.size() - 8 * sizeof(double), &minus, sizeof minus);  // its strain
  std::span<const std::byte> bad_in(bad);
  EXPECT_THROW(m.make_state()->unpack(bad_in), std::runtime_error);
}

TEST(RveSleep, ItsKeysNeedTheSwitch) {
  scene::Schema schema("dem_rve keys");
  schema.add({.path = "materials[].type", .kind = scene::Kind::string, .help = "model", .required = true});
  coupling::add_dem_rve_keys(schema);
  const std::string text = "[[materials]]\ntype = \"dem_rve\"\n[materials.rve]\nsleep_strain = 1e-4\n";
  try {
    scene::Scene::parse(schema, text, "scene.toml");
    FAIL() << "sleep_strain without sleep = true was accepted";
  } catch (const scene::SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("scene.toml:4: key 'materials.0.rve.sleep_strain': is a key of an effect "
                                         "this scene does not declare: materials.0.rve.sleep = false (remove the "
                                         "key, or set materials.0.rve.sleep = true)"),
              std::string::npos)
        << e.what();
  }
  const scene::Scene on = scene::Scene::parse(schema, "[[materials]]\ntype = \"dem_rve\"\n[materials.rve]\nsleep = true\n",
                                              "scene.toml");
  // sleep_strain 1e-6: about 0.6 % of p0 per sleep on the stiff default's M (README "Quiescent RVEs").
  EXPECT_EQ(on.real("materials.0.rve.sleep_strain_increment"), 1e-7);
  EXPECT_EQ(on.real("materials.0.rve.sleep_strain"), 1e-6);
  EXPECT_EQ(on.real("materials.0.rve.sleep_unbalanced_force"), 1e-3);
  EXPECT_EQ(on.real("materials.0.rve.sleep_kinetic_energy"), 1e-6);
  // The tolerances' struct (direct construction: tests, tools) keeps the keys' defaults.
  const coupling::SleepTolerances tol;
  EXPECT_EQ(tol.strain_increment, on.real("materials.0.rve.sleep_strain_increment"));
  EXPECT_EQ(tol.strain, on.real("materials.0.rve.sleep_strain"));
  EXPECT_EQ(tol.unbalanced_force, on.real("materials.0.rve.sleep_unbalanced_force"));
  EXPECT_EQ(tol.kinetic_energy, on.real("materials.0.rve.sleep_kinetic_energy"));
}
