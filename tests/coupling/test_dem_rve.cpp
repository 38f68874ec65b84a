// The dem_rve material through the MPM interface (mpm::Material), against the
// RVE driven directly (dem::Rve, the engine of `talus rve`) and against exact
// kinematics: same substeps, same stress bitwise; a state image restores
// bitwise; a rolled-back step replays bitwise; a rigid spin rotates the stress.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>

#include "coupling/dem_rve_material.hpp"
#include "coupling/rve_state_bytes.hpp"
#include "seed_packing.hpp"

using namespace talus;
using coupling::DemRve;
using coupling::RvePointState;
using dem::Mat3;

namespace {

std::shared_ptr<const coupling::PreparedPacking> packing(int cells = 6, const char* tangential = "history") {
  return std::make_shared<const coupling::PreparedPacking>(seed_fcc_packing(cells, tangential));
}

DemRve material(double time_scale = 1.0, int cells = 6, const char* tangential = "history") {
  return DemRve(packing(cells, tangential), {.dt_dem = kDtDem, .time_scale = time_scale});
}

mpm::StateRef ref(mpm::MaterialState& s) {
  static std::array<double, mpm::kStateValues> values{};
  return {std::span<double, mpm::kStateValues>(values), &s, 7};
}

// Upper simple shear at a rate that brings the loose FCC spheres into contact within 0.1 s.
Mat3 shear(double rate = 5.0) {
  Mat3 G = Mat3::Zero();
  G(0, 2) = rate;
  return G;
}

}  // namespace

TEST(DemRve, MpmStepIsTheLastSubstepOfTheRveDrivenDirectly) {
  const DemRve m = material();
  auto state = m.make_state();
  const int n = m.substeps(kDtMpm);
  ASSERT_EQ(n, 28);  // ceil(1e-3 / 3.688e-5)
  const auto p = packing();
  dem::Rve direct = dem::Rve::restore(p->params, p->state);
  int with_contacts = 0;
  for (int step = 0; step < 150; ++step) {
    state->mark_step_start();  // as the solver's step backup does
    const Mat3 sigma = m.update(shear(), kDtMpm, Mat3::Zero(), ref(*state));
    const dem::StressAverage a = direct.advance(shear(), kDtMpm / n, n);
    // Bitwise: the same RVE, the same substeps. It hands back the step's end, its last substep's
    // stress, and keeps the substeps' mean and scatter for its output.
    ASSERT_EQ(sigma, a.last) << "step " << step;
    const auto& s = static_cast<const RvePointState&>(*state);
    ASSERT_EQ(s.average.contact, a.contact) << "step " << step;
    ASSERT_EQ(s.average.scatter, a.scatter) << "step " << step;
    with_contacts += a.contacts > 0;
  }
  EXPECT_GT(with_contacts, 50) << "the test should see contacts for a good part of its steps";
  const auto& s = static_cast<const RvePointState&>(*state);
  EXPECT_EQ(s.substeps, n);
  EXPECT_DOUBLE_EQ(s.particle_steps, 150.0 * n * 864);
  // The RVE's volume follows tr grad v = 0: simple shear keeps it.
  EXPECT_NEAR(s.rve().volume(), 8.0, 8.0 * 1e-14);
}

TEST(DemRve, TimeScaleKeepsTheStrainIncrementWithFewerSubsteps) {
  const DemRve m1 = material(1.0), m4 = material(4.0);
  EXPECT_EQ(m4.substeps(kDtMpm), 7);  // ceil(1e-3 / 4 / 3.688e-5)
  auto s1 = m1.make_state(), s4 = m4.make_state();
  for (int step = 0; step < 20; ++step) {
    m1.update(shear(), kDtMpm, Mat3::Zero(), ref(*s1));
    m4.update(shear(), kDtMpm, Mat3::Zero(), ref(*s4));
  }
  // Simple shear: L_xz grows by G dt each MPM step exactly, whatever the substeps.
  const auto& r1 = static_cast<const RvePointState&>(*s1).rve();
  const auto& r4 = static_cast<const RvePointState&>(*s4).rve();
  EXPECT_NEAR(r1.lattice()(0, 2), 20 * 5.0 * kDtMpm * 2.0, 1e-12);
  EXPECT_NEAR(r4.lattice()(0, 2), r1.lattice()(0, 2), 1e-12);
  EXPECT_NEAR(r4.time(), r1.time() / 4, 1e-15);  // the RVE's own clock runs s times fewer seconds
  // Its inertial number is that of the 4x faster flow.
  const auto& p4 = static_cast<const RvePointState&>(*s4);
  if (p4.pressure > 0) {
    const double d = m4.packing().mean_diameter();
    EXPECT_NEAR(p4.inertial_number, 4 * 5.0 * d * std::sqrt(2650.0 / p4.pressure), 1e-12 * p4.inertial_number);
  }
}

TEST(DemRve, StateImageRestoresBitwise) {
  const DemRve m = material();
  auto a = m.make_state();
  for (int step = 0; step < 80; ++step) m.update(shear(), kDtMpm, Mat3::Zero(), ref(*a));
  std::vector<std::byte> bytes;
  a->pack(bytes);
  auto b = m.make_state();
  std::span<const std::byte> in(bytes);
  b->unpack(in);
  EXPECT_TRUE(in.empty());
  // The image holds its own radius, mass and inertia; read back, the RVE shares its packing's again.
  const auto& rb = static_cast<const RvePointState&>(*b).rve();
  EXPECT_EQ(rb.particles().radius.data(), m.packing().state.particles.radius.data());
  EXPECT_EQ(rb.particles().inertia.data(), m.packing().state.particles.inertia.data());
  for (int step = 0; step < 40; ++step) {
    const Mat3 sa = m.update(shear(), kDtMpm, Mat3::Zero(), ref(*a));
    const Mat3 sb = m.update(shear(), kDtMpm, Mat3::Zero(), ref(*b));
    ASSERT_EQ(sa, sb) << "step " << step;
  }
  // A cut image is refused with a message, not read past its end.
  std::vector<std::byte> cut(bytes.begin(), bytes.begin() + static_cast<long>(bytes.size() / 2));
  std::span<const std::byte> short_in(cut);
  EXPECT_THROW(m.make_state()->unpack(short_in), std::runtime_error);
}

TEST(DemRve, RolledBackStepReplaysBitwise) {
  const DemRve m = material();
  auto s = m.make_state();
  ASSERT_TRUE(s->rolls_back_itself());
  for (int step = 0; step < 60; ++step) m.update(shear(), kDtMpm, Mat3::Zero(), ref(*s));
  s->mark_step_start();
  const Mat3 first = m.update(shear(), kDtMpm, Mat3::Zero(), ref(*s));
  s->roll_back_step();
  const Mat3 again = m.update(shear(), kDtMpm, Mat3::Zero(), ref(*s));
  EXPECT_EQ(first, again);
}

namespace {
// What a rollback restores: the RVE's state image and the point's counters that roll back with it
// (particle_steps, substeps and the inertial number of the last update stay: spent work, output).
std::vector<std::byte> image(const mpm::MaterialState& state) {
  const auto& s = static_cast<const RvePointState&>(state);
  std::vector<std::byte> b;
  coupling::pack_rve_state(s.rve().state(), b);
  auto add = [&b](const auto& v) {
    const auto* p = reinterpret_cast<const std::byte*>(&v);
    b.insert(b.end(), p, p + sizeof v);
  };
  add(s.run.updates), add(s.run.histogram), add(s.average.contact), add(s.average.scatter), add(s.pressure);
  add(s.resets), add(s.reset_due), add(s.sleep.asleep);
  return b;
}
}  // namespace

// The mark is lazy (dem::Rve::mark_rollback: the copy is taken by the RVE's first advance after
// it). A step that fails with some points updated once, one updated twice and one not at all
// (the failure came before it) rolls every point back to its byte image at the mark, and each
// then replays bitwise like a copy made at the mark that never marked or rolled back (its
// stress, and the byte images above).
TEST(DemRve, ALazyMarkRollsBackPointsThatAdvancedTwiceOnceOrNot) {
  const DemRve m = material();
  auto warm = m.make_state();
  for (int step = 0; step < 150; ++step) m.update(shear(), kDtMpm, Mat3::Zero(), ref(*warm));
  ASSERT_GT(static_cast<const RvePointState&>(*warm).rve().contact_count(), 0u);
  std::unique_ptr<mpm::MaterialState> twice = warm->clone(), once = warm->clone(), idle = warm->clone();
  const std::vector<std::byte> at_mark = image(*warm);
  const std::unique_ptr<mpm::MaterialState> reference = warm->clone();  // never marked
  for (auto* s : {twice.get(), once.get(), idle.get()}) s->mark_step_start();
  m.update(shear(), kDtMpm, Mat3::Zero(), ref(*twice));
  m.update(shear(2.0), kDtMpm, Mat3::Zero(), ref(*twice));  // a second update of the step: marked once
  m.update(shear(), kDtMpm, Mat3::Zero(), ref(*once));
  ASSERT_NE(image(*twice), at_mark);
  for (auto* s : {twice.get(), once.get(), idle.get()}) {
    s->roll_back_step();
    EXPECT_EQ(image(*s), at_mark);
    s->roll_back_step();  // repeatable
    EXPECT_EQ(image(*s), at_mark);
  }
  // The replay, with the next step's mark as the solver takes it, against the unmarked copy.
  for (int step = 0; step < 3; ++step) {
    const Mat3 expected = m.update(shear(), kDtMpm, Mat3::Zero(), ref(*reference));
    for (auto* s : {twice.get(), once.get(), idle.get()}) {
      s->mark_step_start();
      ASSERT_EQ(m.update(shear(), kDtMpm, Mat3::Zero(), ref(*s)), expected) << "step " << step;
      ASSERT_EQ(image(*s), image(*reference)) << "step " << step;
    }
  }
}

TEST(DemRve, RigidSpinLeavesTheRveUndeformedAndRotatesItsStress) {
  // A dense FCC packing squeezed along z (contacts, anisotropic stress), then the
  // same state twice: held (grad v = 0) and spun about y. Objectivity: the spun
  // RVE keeps its box and returns the held one's stress rotated, R σ Rᵀ.
  // Frictional contacts with tangential springs: the spins are kept relative to the
  // frame when the spin starts (dem/rve.hpp), so the grains turn with it and nothing slips.
  const DemRve m = material(1.0, 7, "history");
  auto held = m.make_state();
  Mat3 squeeze = Mat3::Zero();
  squeeze(2, 2) = -0.5;
  for (int step = 0; step < 80; ++step) m.update(squeeze, kDtMpm, Mat3::Zero(), ref(*held));
  auto spun = held->clone();
  const Mat3 L0 = static_cast<RvePointState&>(*spun).rve().lattice();
  const double w = 2.0;  // rad/s
  Mat3 W = Mat3::Zero();
  W(0, 2) = w, W(2, 0) = -w;
  double t = 0.0;
  Mat3 sigma_held, sigma_spun;
  for (int step = 0; step < 100; ++step) {
    sigma_held = m.update(Mat3::Zero(), kDtMpm, Mat3::Zero(), ref(*held));
    sigma_spun = m.update(W, kDtMpm, Mat3::Zero(), ref(*spun));
    t += kDtMpm;
  }
  ASSERT_GT(std::abs(sigma_held(2, 2) - sigma_held(0, 0)), 0.1 * std::abs(sigma_held(2, 2)))
      << "the squeeze should leave an anisotropic stress";
  EXPECT_EQ(static_cast<RvePointState&>(*spun).rve().lattice(), L0) << "a spin must not deform the box";
  // The frame after t: R = exp(W t), rotation by w t about y.
  Mat3 R = Mat3::Identity();
  R(0, 0) = R(2, 2) = std::cos(w * t);
  R(0, 2) = std::sin(w * t), R(2, 0) = -std::sin(w * t);
  auto& spun_rve = static_cast<RvePointState&>(*spun).rve();
  EXPECT_LT((spun_rve.rotation() - R).norm(), 1e-12);
  // Instantaneous stresses of the two configurations: the same in the frame, so rotated
  // exactly (round-off).
  const dem::StressAverage h = static_cast<RvePointState&>(*held).rve().measure(Mat3::Zero());
  const dem::StressAverage r = spun_rve.measure(W);
  const Mat3 sh = h.contact + h.reynolds, sr = r.contact + r.reynolds;
  EXPECT_LT((sr - R * sh * R.transpose()).norm(), 1e-12 * sh.norm());
  // What update() returns is the stress of the step's last substep, turned by w t: the held
  // one's rotated by R exactly (round-off), as the instantaneous stresses above. (The substeps'
  // mean, turned by the mid-step angle, agreed to 2.8e-5 of |σ|.)
  EXPECT_LT((sigma_spun - R * sigma_held * R.transpose()).norm(), 1e-12 * sigma_held.norm());
}

TEST(DemRve, LowerShearReturnsTheRotatedStressOfTheEquivalentUpperShear) {
  // A rotated copy of the packing (initial frame Q0 = R, a quarter turn about y) under
  // R G Rᵀ, a lower shear dv_z/dx, against the packing under the upper shear G = dv_x/dz:
  // the same physics seen turned, so the lab stresses are σ and R σ Rᵀ (objectivity).
  const DemRve m = material();
  Mat3 R = Mat3::Zero();
  R(0, 2) = 1, R(1, 1) = 1, R(2, 0) = -1;
  const auto p = packing();
  auto upper = m.make_state();
  auto turned = std::make_unique<RvePointState>(p, dem::Rve(p->params, p->state.particles, p->state.L, R));
  const Mat3 G = shear(), GR = R * G * R.transpose();
  ASSERT_EQ(GR(2, 0), -5.0);  // a lower-triangle shear (of the opposite sense)
  double largest = 0.0;
  for (int step = 0; step < 120; ++step) {
    const Mat3 a = m.update(G, kDtMpm, Mat3::Zero(), ref(*upper));
    const Mat3 b = m.update(GR, kDtMpm, Mat3::Zero(), ref(*turned));
    largest = std::max(largest, a.norm());
    // Round-off of the two frames' arithmetic, relative to the largest stress seen so far.
    ASSERT_LT((b - R * a * R.transpose()).norm(), 1e-9 * std::max(largest, 1.0)) << "step " << step;
  }
  EXPECT_GT(largest, 1.0) << "the shear should load the packing";
}

// The byte image follows the state's field table (dem/rve_state_fields.hpp): the
// frame spin round-trips exactly, and an image of version 3 (coupled checkpoints
// written before the frame spin was stored: the same fields without the last
// two) still unpacks, the frame spin unknown.
TEST(DemRve, StateImageOfVersionThreeStillUnpacks) {
  dem::Rve rve = dem::Rve::restore(packing()->params, packing()->state);
  Mat3 G = shear();
  G(2, 0) = -1.0;  // a spin, so that w' is not zero
  rve.advance(G, kDtDem, 200);
  const dem::Rve::State s = rve.state();
  ASSERT_TRUE(s.frame_spin_known);
  ASSERT_GT(s.frame_spin.norm(), 0.0);
  std::vector<std::byte> bytes;
  coupling::pack_rve_state(s, bytes);
  std::span<const std::byte> in(bytes);
  const dem::Rve::State back = coupling::unpack_rve_state(in);
  EXPECT_TRUE(in.empty());
  EXPECT_EQ(back.frame_spin, s.frame_spin);
  EXPECT_TRUE(back.frame_spin_known);
  EXPECT_EQ(back.energy.imposed_work, s.energy.imposed_work);

  // Version 3: drop the rolling springs (a count of 0), frame_spin (count + 3 doubles),
  // frame_spin_known (count + 1 byte) and the ledger's last term, energy_rolling (the
  // 8 bytes before frame_spin: version 3's ledger has 8 terms).
  ASSERT_TRUE(s.rolling.empty());
  std::vector<std::byte> v3(bytes.begin(), bytes.end() - 8 - (8 + 24) - (8 + 1) - 8);
  const std::uint64_t three = 3;
  std::memcpy(v3.data() + 24, &three, sizeof three);  // magic (count, word), then version (count, word)
  std::span<const std::byte> in3(v3);
  const dem::Rve::State old = coupling::unpack_rve_state(in3);
  EXPECT_TRUE(in3.empty());
  EXPECT_FALSE(old.frame_spin_known);
  EXPECT_EQ(old.frame_spin, dem::Vec3::Zero());
  EXPECT_EQ(old.particles.x, s.particles.x);
  EXPECT_EQ(old.energy.imposed_work, s.energy.imposed_work);
  EXPECT_NO_THROW(dem::Rve::restore(packing()->params, old).advance(G, kDtDem, 10));
}

namespace {

// Drives a thin_box = reset material under a diagonal grad v (1/s) for `steps` MPM steps
// (or until it stops: the message); the state is left in `out`.
std::string run_diagonal(const DemRve& m, const Mat3& G, int steps, std::unique_ptr<mpm::MaterialState>& out) {
  out = m.make_state();
  try {
    for (int k = 0; k < steps; ++k) {
      out->mark_step_start();
      m.update(G, kDtMpm, Mat3::Zero(), ref(*out));
    }
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// Issue 12: thin_box = "reset" resets only a box made thin by stretching. Isochoric
// extension (volume kept) brings the x and y sides to the limit: reset, the run goes
// on. Uniaxial compression brings z there with the volume lost: no reset (a denser
// copy of the packing nothing guarded), the RVE stops at its limit as with "stop".
TEST(DemRve, ThinBoxResetAppliesToStretchingNotToCompression) {
  const DemRve m(packing(1), {.dt_dem = kDtDem, .thin_box = coupling::DemRveSettings::ThinBox::reset});
  std::unique_ptr<mpm::MaterialState> state;
  // One FCC cell (4 spheres of 0.2 m, 2 m box: no contacts either way); 2 r_c = 0.44 m:
  // x and y reach 1.2 x 2 r_c after ln(2/0.53) = 1.33 of strain, z (compressed) after 1.2.
  const Mat3 extension = Mat3(Eigen::Vector3d(-2.5, -2.5, 5.0).asDiagonal());
  EXPECT_EQ(run_diagonal(m, extension, 700, state), "");
  const auto& stretched = static_cast<const RvePointState&>(*state);
  EXPECT_GE(stretched.resets, 1) << "the stretched box is reset";
  // Isochoric, and a reset keeps the volume; the lattice's substep update (1 - 2.5 h)^2 (1 + 5 h)
  // loses 18.75 h^2 per substep h = 3.6e-5 s: 4.7e-4 over 700 x 28 substeps.
  EXPECT_NEAR(stretched.rve().volume(), 8.0, 8.0 * 1e-3);

  const Mat3 compression = Mat3(Eigen::Vector3d(0.0, 0.0, -5.0).asDiagonal());
  const std::string stop = run_diagonal(m, compression, 700, state);
  EXPECT_NE(stop.find("too thin along z"), std::string::npos) << stop;
  EXPECT_NE(stop.find("thin_box = \"reset\" was not applied: the box lost volume"), std::string::npos) << stop;
  EXPECT_EQ(static_cast<const RvePointState&>(*state).resets, 0);
}

// design.md "Time scaling": below 1 % of the preparation pressure I is undefined (a granular
// gas): NaN in the point field (inf broke ParaView's colour range), counted apart in the statistics.
TEST(DemRve, InertialNumberIsNanWithoutPressure) {
  const DemRve m = material();
  auto s = m.make_state();
  m.update(shear(), kDtMpm, Mat3::Zero(), ref(*s));  // the seed lattice starts apart: no contacts yet
  const auto& p = static_cast<const RvePointState&>(*s);
  ASSERT_LE(p.pressure, 0.01 * m.packing().pressure);  // the seed lattice has p0 = 0 and p = 0 here
  EXPECT_TRUE(std::isnan(p.inertial_number));
  EXPECT_EQ(m.statistics().without_pressure, 1u);
}

// I_RVE = s I_phys: the statistics keep both distributions (summary.json and the warning).
TEST(RveStatistics, KeepsThePhysicalAndTheRveInertialNumber) {
  coupling::RveStatistics st;
  for (int i = 0; i < 100; ++i) st.add_inertial_number(0.04, 4.0);
  st.add_inertial_number(std::numeric_limits<double>::quiet_NaN(), 4.0);
  EXPECT_EQ(st.without_pressure, 1u);
  EXPECT_DOUBLE_EQ(st.largest_inertial_number, 0.04);
  EXPECT_DOUBLE_EQ(st.largest_physical, 0.01);
  // Quantiles are the upper edge of a 0.1-decade bin: within 26 % above the value.
  const double rve = st.quantile(0.95);
  const double phys = coupling::RveStatistics::quantile(st.physical_histogram, 0.95, st.largest_physical);
  EXPECT_GE(rve, 0.04 * (1 - 1e-9));
  EXPECT_LE(rve, 0.04 * 1.26);
  EXPECT_GE(phys, 0.01 / 1.26);  // 0.01 sits on a bin edge: round-off may put it in the lower bin
  EXPECT_LE(phys, 0.01 * 1.26);
}
