// Too-thin boxes stop with a named axis; state()/restore() and copies continue bitwise.
#include <gtest/gtest.h>

#include <atomic>
#include <limits>
#include <string>
#include <utility>

#include "dem/packing.hpp"
#include "dem/rve.hpp"
#include "dem/rve_state_fields.hpp"

namespace talus::dem {
namespace {

// The seed RVE scenes' DEM step (cases/rve/*.toml, talus rve's default loading.dt), s: the
// step these tests' counts and measured figures were taken at. It is 2.6 % of the critical
// step of their fcc packings under RveParams{} (1.42e-3 s), so no test here sits near a limit.
constexpr double kSeedDemStep = 3.688e-5;

TEST(RveState, TooThinBoxThrowsNamingTheAxisAndKeepsTheLastGoodStep) {
  Packing pk = fcc_packing(2, 1.0, 0.2, 2650.0);
  Rve rve(RveParams{}, pk.particles, pk.lattice);
  Mat3 G = Mat3::Zero();
  G(1, 1) = -2.0;  // squeeze y fast: 1 m → 2 r_c = 0.44 m within ~0.4 s
  const double dt = 1e-4;
  std::string message;
  try {
    for (int k = 0; k < 100; ++k) rve.advance(G, dt, 100);
    FAIL() << "no error";
  } catch (const RveError& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("along y"), std::string::npos) << message;
  // Last good step: the box still valid, and one more step would break it.
  EXPECT_GE(rve.lattice()(1, 1), 2.0 * rve.cutoff());
  EXPECT_LT(rve.lattice()(1, 1) * (1.0 - 2.0 * dt), 2.0 * rve.cutoff());
  EXPECT_NEAR(static_cast<double>(rve.steps()) * dt, rve.time(), 1e-12);  // summed dt: round-off
  EXPECT_NO_THROW(rve.advance(Mat3::Zero(), dt, 10));  // still usable
  // Other axes are named too.
  Rve thin(RveParams{}, pk.particles, pk.lattice);
  Mat3 Gz = Mat3::Zero();
  Gz(2, 2) = -2.0;
  try {
    thin.advance(Gz, dt, 10000);
    FAIL() << "no error";
  } catch (const RveError& e) {
    EXPECT_NE(std::string(e.what()).find("along z"), std::string::npos) << e.what();
  }
}

void expect_bitwise_equal(const Rve& a, const Rve& b) {
  ASSERT_EQ(a.particles().size(), b.particles().size());
  for (std::size_t i = 0; i < a.particles().size(); ++i) {
    EXPECT_EQ(a.particles().x[i], b.particles().x[i]) << i;
    EXPECT_EQ(a.particles().v[i], b.particles().v[i]) << i;
    EXPECT_EQ(a.particles().omega[i], b.particles().omega[i]) << i;
  }
  EXPECT_EQ(a.lattice(), b.lattice());
  EXPECT_EQ(a.rotation(), b.rotation());
  EXPECT_EQ(a.steps(), b.steps());
}

// The springs of two RVEs, pair by pair (state(): i, j, f_t).
void expect_same_springs(const Rve& a, const Rve& b) {
  const Rve::State sa = a.state(), sb = b.state();
  ASSERT_EQ(sa.history.size(), sb.history.size());
  for (std::size_t k = 0; k < sa.history.size(); ++k) {
    EXPECT_EQ(sa.history[k].j, sb.history[k].j) << k;
    EXPECT_EQ(sa.history[k].force, sb.history[k].force) << k;
  }
  EXPECT_EQ(sa.particles.force, sb.particles.force);
}

// A dense frictional packing under shear, a lower-triangle part (turning frame) and compression.
Rve sheared_dense_rve(Mat3& G) {
  Packing pk = random_packing(200, 1.6, 0.19, 0.28, 2650.0, 5);
  for (auto& r : pk.particles.radius.edit()) r *= 1.1;  // start in contact: ~140 contacts
  G = Mat3::Zero();
  G(0, 2) = 2.0, G(1, 0) = 0.7, G(2, 2) = -0.2;
  return Rve(RveParams{}, pk.particles, pk.lattice);
}

// advance() leaves a substep's second half kick to the next substep's pass, but for a call's
// last substep: one call of 600 substeps must end bitwise where 600 calls of one substep (no
// deferral at all) end, with a turning frame, friction and rotation.
TEST(RveState, OneLongCallEndsBitwiseWhereSingleSubstepCallsEnd) {
  Mat3 G;
  Rve once = sheared_dense_rve(G), single = once;
  once.advance(G, 2e-5, 600);
  for (int k = 0; k < 600; ++k) single.advance(G, 2e-5, 1);
  ASSERT_GT(once.contact_count(), 50u);
  expect_bitwise_equal(once, single);
  expect_same_springs(once, single);
}

// The rollback copy keeps its springs by place in the mark's pair list: rolled back and
// replayed at every one of 40 calls (as a coupled point whose MPM steps all fail once), an RVE
// ends bitwise where its twin that never rolled back ends, springs and forces included.
TEST(RveState, RollingBackEveryCallReplaysBitwiseSpringsIncluded) {
  Mat3 G;
  Rve replayed = sheared_dense_rve(G), twin = replayed;
  for (int call = 0; call < 40; ++call) {
    replayed.mark_rollback();
    replayed.advance(G, 2e-5, 20);
    replayed.rollback();
    replayed.advance(G, 2e-5, 20);
    twin.advance(G, 2e-5, 20);
  }
  ASSERT_GT(replayed.contact_count(), 50u);
  expect_bitwise_equal(replayed, twin);
  expect_same_springs(replayed, twin);
}

void check_restore(Packing pk, const Mat3& G, int before, int after) {
  RveParams prm;
  Rve original(prm, pk.particles, pk.lattice);
  original.set_at_rest_in_lab(G);  // collisions with the sliding images load the springs
  const double dt = kSeedDemStep;
  original.advance(G, dt, before);
  for (int k = 0; k < 100 && original.contact_count() == 0; ++k) original.advance(G, dt, 100);
  ASSERT_GT(original.contact_count(), 0u);  // save while springs are loaded
  const Rve::State saved = original.state();
  EXPECT_NE(saved.x_at_build, saved.particles.x);  // saved between two neighbour builds
  Rve restored = Rve::restore(prm, saved);
  Rve copy = original;  // a value: copies continue identically too
  const StressAverage so = original.advance(G, dt, after);
  const StressAverage sr = restored.advance(G, dt, after);
  copy.advance(G, dt, after);
  expect_bitwise_equal(original, restored);
  expect_bitwise_equal(original, copy);
  EXPECT_EQ(so.contact, sr.contact);
  EXPECT_EQ(so.contacts, sr.contacts);
  EXPECT_GT(original.neighbour_builds(), saved.neighbour_builds);  // rebuilds happened after the restore
  EXPECT_EQ(original.neighbour_builds(), restored.neighbour_builds());
}

TEST(RveState, RestoreContinuesBitwiseInSimpleShear) {
  Mat3 G = Mat3::Zero();
  G(0, 2) = 0.5;
  check_restore(fcc_packing(6, 2.0, 0.2, 2650.0), G, 5500, 3000);
}

TEST(RveState, RestoreContinuesBitwiseUnderComplexLoadingWithRotation) {
  Mat3 G = Mat3::Zero();
  G(0, 2) = 1.5, G(0, 0) = -0.03, G(2, 0) = 0.4;  // lower shear: the frame rotates
  check_restore(random_packing(200, 1.6, 0.19, 0.28, 2650.0, 3), G, 4000, 3000);
}

TEST(RveState, RunawayParticleStopsAndResetsToTheStartOfTheAdvance) {
  Packing pk = fcc_packing(2, 1.0, 0.2, 2650.0);
  Rve rve(RveParams{}, pk.particles, pk.lattice);
  rve.advance(Mat3::Zero(), 1e-4, 10);
  const Rve::State before = rve.state();
  Rve::State bad = before;
  bad.particles.v[3] = Vec3(1e6, 0, 0);  // 100 m per step in a 1 m box: leaves the box
  Rve broken = Rve::restore(RveParams{}, bad);
  EXPECT_THROW(broken.advance(Mat3::Zero(), 1e-4, 5), RveError);
  EXPECT_EQ(broken.steps(), before.steps);  // back at the start of the failed advance()
  EXPECT_EQ(broken.particles().x, before.particles.x);
}

// restore() checks a state before using it: each corruption is refused with a
// message naming what is wrong; the intact state and one perturbed by far less
// than the tolerances are accepted.
TEST(RveState, RestoreRefusesACorruptStateNamingWhatIsWrong) {
  Packing pk = fcc_packing(2, 0.6, 0.2, 2650.0);  // dense: springs loaded within a second of shear
  Rve rve(RveParams{}, pk.particles, pk.lattice);
  Mat3 G = Mat3::Zero();
  G(0, 2) = 0.5, G(2, 0) = 0.3;  // with a lower shear, so the frame Q rotates
  rve.set_at_rest_in_lab(G);
  for (int k = 0; k < 400 && rve.state().history.empty(); ++k) rve.advance(G, kSeedDemStep, 500);
  const Rve::State good = rve.state();
  ASSERT_FALSE(good.history.empty());
  ASSERT_FALSE(good.Q.isIdentity(1e-6));
  EXPECT_NO_THROW(Rve::restore(RveParams{}, good));
  Rve::State nudged = good;  // 1e-14: round-off of a legitimate long run, well inside 1e-12
  nudged.Q *= 1.0 + 1e-14;
  EXPECT_NO_THROW(Rve::restore(RveParams{}, nudged));

  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  struct Case {
    const char* what;
    void (*corrupt)(Rve::State&);
  };
  static double bad_value;
  bad_value = nan;
  const Case cases[] = {
      {"Q is not orthonormal", [](Rve::State& s) { s.Q *= 1.0 + 1e-9; }},
      {"Q is a reflection", [](Rve::State& s) { s.Q.col(2) *= -1.0; }},
      {"Q is not orthonormal", [](Rve::State& s) { s.Q(0, 0) = bad_value; }},
      {"lattice L is not upper triangular", [](Rve::State& s) { s.L(2, 0) = 1e-3; }},
      {"lattice L has a diagonal entry <= 0", [](Rve::State& s) { s.L(1, 1) = -s.L(1, 1); }},
      {"L_at_build is not upper triangular", [](Rve::State& s) { s.L_at_build(1, 0) = 0.1; }},
      {"lattice L is not finite", [](Rve::State& s) { s.L(0, 2) = bad_value; }},
      {"position x of particle 3 is not finite", [](Rve::State& s) { s.particles.x[3].y() = bad_value; }},
      {"velocity v of particle 5 is not finite", [](Rve::State& s) { s.particles.v[5].x() = bad_value; }},
      {"angular velocity omega of particle 2", [](Rve::State& s) { s.particles.omega[2].z() = bad_value; }},
      {"x_at_build of particle 1 is not finite", [](Rve::State& s) { s.x_at_build[1].x() = bad_value; }},
      {"x_at_build does not match", [](Rve::State& s) { s.x_at_build.pop_back(); }},
      {"history entry 0", [](Rve::State& s) { s.history[0].j = static_cast<std::uint32_t>(s.particles.size()); }},
      {"history entry 0", [](Rve::State& s) { std::swap(s.history[0].i, s.history[0].j); }},
      {"history entry 0 has a non-finite force", [](Rve::State& s) { s.history[0].force.x() = bad_value; }},
      {"particle 4 lies outside the box along z", [](Rve::State& s) { s.particles.x[4].z() = 0.9 * s.L(2, 2); }},
      {"particle 6 is farther than skin/2 from its x_at_build", [](Rve::State& s) { s.x_at_build[6].x() += 0.05; }},
      {"time", [](Rve::State& s) { s.time = bad_value; }},
  };
  for (double value : {nan, inf})
    for (const Case& c : cases) {
      bad_value = value;
      Rve::State s = good;
      c.corrupt(s);
      try {
        Rve::restore(RveParams{}, s);
        ADD_FAILURE() << "accepted a state with: " << c.what;
      } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find(c.what), std::string::npos) << "expected '" << c.what << "' in: " << e.what();
      }
    }
}

// A frame turning for 2e6 steps: the product of exact rotation increments
// drifts from orthonormal by round-off (7e-11 here without the correction,
// measured), past restore()'s 1e-12; advance() re-orthonormalises Q, so the
// state stays restorable.
TEST(RveState, LongRotationKeepsTheFrameOrthonormal) {
  Particles p;
  p.add(Vec3::Zero(), 0.1, 2650.0);
  Rve rve(RveParams{}, p, Mat3(Vec3(1.0, 1.0, 1.0).asDiagonal()));
  Mat3 G = Mat3::Zero();
  G(0, 1) = -0.4, G(1, 0) = 0.4, G(0, 2) = 0.2, G(2, 0) = -0.2, G(1, 2) = -0.1, G(2, 1) = 0.1;  // rigid rotation
  for (int k = 0; k < 20; ++k) rve.advance(G, kSeedDemStep, 100000);
  const Mat3& Q = rve.rotation();
  // Newton-Schulz leaves |QᵀQ − I| at a few ulp: 1e-14 is 50 ulp.
  EXPECT_LT((Q.transpose() * Q - Mat3::Identity()).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_NO_THROW(Rve::restore(RveParams{}, rve.state()));
}

// The coupling's rollback: mark at the start of an MPM step, advance, roll back;
// the replay is bitwise the first attempt, a failing advance resets to the mark,
// and the mark costs no second copy (memory_bytes as without it).
TEST(RveState, MarkAndRollbackReplayBitwiseWithOneCopy) {
  Packing pk = fcc_packing(3, 1.0, 0.2, 2650.0);
  Mat3 G = Mat3::Zero();
  G(0, 2) = 2.0, G(2, 0) = 0.5;
  Rve rve(RveParams{}, pk.particles, pk.lattice), plain(RveParams{}, pk.particles, pk.lattice);
  rve.set_at_rest_in_lab(G);
  plain.set_at_rest_in_lab(G);
  rve.advance(G, kSeedDemStep, 4000);
  plain.advance(G, kSeedDemStep, 4000);
  ASSERT_GT(rve.contact_count(), 0u);
  EXPECT_THROW(Rve(rve).rollback(), std::logic_error);  // no mark yet
  rve.mark_rollback();
  const Rve::State marked = rve.state();
  const StressAverage first = rve.advance(G, kSeedDemStep, 700);
  plain.advance(G, kSeedDemStep, 700);
  EXPECT_EQ(rve.memory_bytes(), plain.memory_bytes());  // one copy each: the mark, or advance()'s own
  rve.rollback();
  EXPECT_EQ(rve.state().particles.x, marked.particles.x);
  EXPECT_EQ(rve.state().particles.v, marked.particles.v);
  EXPECT_EQ(rve.steps(), marked.steps);
  const StressAverage again = rve.advance(G, kSeedDemStep, 700);
  EXPECT_EQ(first.contact, again.contact);
  rve.rollback();  // repeatable
  EXPECT_EQ(rve.steps(), marked.steps);
  // A failing advance (a runaway particle) resets to the mark, two advances later.
  rve.advance(G, kSeedDemStep, 10);
  // A fast compression at a coarse dt: an overlap deep enough to make dt unstable.
  EXPECT_THROW(rve.advance(Mat3(-30.0 * Mat3::Identity()), 1e-3, 1000), RveError);
  EXPECT_EQ(rve.steps(), marked.steps);
  EXPECT_EQ(rve.state().particles.x, marked.particles.x);
}

// The mark is lazy (the copy is taken by the first call that changes the RVE): every such call
// takes it first, so a rollback after measure() (frame rates, forces, a rebuild) or
// set_at_rest_in_lab() (velocities) gives the marked state back, field by field as state()
// lists it, and a rollback with no change since the mark leaves the RVE as it is.
TEST(RveState, EveryChangeAfterALazyMarkRollsBackToIt) {
  Mat3 G;
  Rve rve = sheared_dense_rve(G);
  rve.advance(G, 2e-5, 50);
  auto expect_state = [](const Rve& r, const Rve::State& s) {
    const Rve::State now = r.state();
    EXPECT_EQ(now.particles.x, s.particles.x);
    EXPECT_EQ(now.particles.v, s.particles.v);
    EXPECT_EQ(now.particles.omega, s.particles.omega);
    EXPECT_EQ(now.particles.force, s.particles.force);
    EXPECT_EQ(now.particles.torque, s.particles.torque);
    EXPECT_EQ(now.x_at_build, s.x_at_build);
    EXPECT_EQ(now.frame_spin, s.frame_spin);
    EXPECT_EQ(now.L, s.L);
    EXPECT_EQ(now.steps, s.steps);
    ASSERT_EQ(now.history.size(), s.history.size());
    for (std::size_t k = 0; k < s.history.size(); ++k) EXPECT_EQ(now.history[k].force, s.history[k].force) << k;
  };
  rve.mark_rollback();
  const Rve::State marked = rve.state();
  rve.rollback();  // nothing changed: nothing to restore
  expect_state(rve, marked);
  rve.measure(Mat3(3.0 * G));  // another rate: other frame rates, dashpot forces
  EXPECT_NE(rve.state().particles.force, marked.particles.force);
  rve.rollback();
  expect_state(rve, marked);
  rve.set_at_rest_in_lab(G);
  EXPECT_NE(rve.state().particles.v, marked.particles.v);
  rve.rollback();
  expect_state(rve, marked);
  Rve twin = rve;  // a copy carries the mark: both replay like the RVE that never rolled back
  rve.rollback();
  const StressAverage a = rve.advance(G, 2e-5, 50), b = twin.advance(G, 2e-5, 50);
  EXPECT_EQ(a.last, b.last);
  expect_bitwise_equal(rve, twin);
}

// Radius, mass and inertia are the packing's: the RVEs made from one packing hold one array of
// each (a copy shares it; memory_bytes() counts each holder's share), through advance, rollback,
// state() and restore(); a copy that writes one gets its own, and the others keep theirs. An RVE
// with arrays of its own advances bitwise like one that shares them.
TEST(RveState, RvesOfOnePackingShareTheirRadiusMassAndInertia) {
  Packing pk = fcc_packing(3, 1.0, 0.2, 2650.0);
  const std::size_t n = pk.particles.size();
  // Exactly sized, as a prepared packing reads them from its file (add()'s push_back leaves room).
  pk.particles.radius = std::vector<double>(pk.particles.radius.values());
  pk.particles.mass = std::vector<double>(pk.particles.mass.values());
  pk.particles.inertia = std::vector<double>(pk.particles.inertia.values());
  Mat3 G = Mat3::Zero();
  G(0, 2) = 2.0, G(2, 0) = 0.5;
  Rve a(RveParams{}, pk.particles, pk.lattice), b(RveParams{}, pk.particles, pk.lattice);
  Particles own = pk.particles;  // the same values in arrays of its own
  own.radius = std::vector<double>(pk.particles.radius.values());
  own.mass = std::vector<double>(pk.particles.mass.values());
  own.inertia = std::vector<double>(pk.particles.inertia.values());
  Rve c(RveParams{}, own, pk.lattice);
  own = Particles{};  // c the only holder of its arrays
  EXPECT_EQ(a.particles().radius.data(), pk.particles.radius.data());
  EXPECT_EQ(b.particles().inertia.data(), pk.particles.inertia.data());
  EXPECT_NE(c.particles().mass.data(), pk.particles.mass.data());
  // Three doubles a particle, held by pk, a and b: a third each; c holds its own whole.
  EXPECT_EQ(a.memory_parts().constants_whole, 3 * n * sizeof(double));
  EXPECT_EQ(a.memory_parts().constants, n * sizeof(double));
  EXPECT_EQ(c.memory_parts().constants, 3 * n * sizeof(double));
  for (Rve* r : {&a, &c}) {
    r->set_at_rest_in_lab(G);
    r->advance(G, kSeedDemStep, 2000);
    r->mark_rollback();
    r->advance(G, kSeedDemStep, 300);
    r->rollback();
    r->advance(G, kSeedDemStep, 300);
  }
  ASSERT_GT(a.contact_count(), 0u);
  expect_bitwise_equal(a, c);
  expect_same_springs(a, c);
  EXPECT_EQ(a.particles().radius.data(), pk.particles.radius.data());  // still shared after the rollback
  const Rve restored = Rve::restore(RveParams{}, a.state());
  EXPECT_EQ(restored.particles().mass.data(), pk.particles.mass.data());
  // Writing one copy leaves the packing and the other RVEs as they were.
  Particles edited = pk.particles;
  edited.radius.edit()[0] *= 2.0;
  EXPECT_EQ(pk.particles.radius[0], b.particles().radius[0]);
  EXPECT_EQ(edited.radius[0], 2.0 * pk.particles.radius[0]);
  EXPECT_EQ(edited.mass.data(), pk.particles.mass.data());  // only the written array was copied
  // Equal values are adopted (an RVE read back from its image takes its packing's arrays).
  Particles read = c.particles();
  EXPECT_TRUE(read.share_constants(pk.particles));
  EXPECT_EQ(read.inertia.data(), pk.particles.inertia.data());
  EXPECT_FALSE(edited.share_constants(pk.particles));  // the radius differs: kept
  EXPECT_NE(edited.radius.data(), pk.particles.radius.data());
}

// A caller's cancellation flag (RveWorkspace::cancel, set by talus's signal handler) is
// seen within one substep: advance() resets the RVE to its start (or to the mark) and
// throws RveCancelled, which is no RveError; the reset state then continues exactly as an
// RVE that was never cancelled.
TEST(RveState, ACancelledAdvanceResetsAndThrowsItsOwnError) {
  Packing pk = fcc_packing(2, 1.0, 0.2, 2650.0);
  Mat3 G = Mat3::Zero();
  G(0, 2) = 0.5;
  Rve rve(RveParams{}, pk.particles, pk.lattice), reference(RveParams{}, pk.particles, pk.lattice);
  rve.set_at_rest_in_lab(G);
  reference.set_at_rest_in_lab(G);
  rve.advance(G, kSeedDemStep, 2000);
  reference.advance(G, kSeedDemStep, 2000);
  const Rve::State start = rve.state();
  std::atomic<int> flag{0};
  Rve::workspace().cancel = &flag;
  flag = 2;  // SIGINT
  bool cancelled = false;
  try {
    rve.advance(G, kSeedDemStep, 1000);
  } catch (const RveError&) {
    ADD_FAILURE() << "a cancellation is no numerical trouble";
  } catch (const RveCancelled&) {
    cancelled = true;
  }
  EXPECT_TRUE(cancelled);
  EXPECT_EQ(rve.steps(), start.steps);
  EXPECT_EQ(rve.state().particles.x, start.particles.x);
  EXPECT_EQ(rve.state().particles.v, start.particles.v);
  // With a mark (the coupling's step start) it resets to the mark.
  flag = 0;
  rve.mark_rollback();
  rve.advance(G, kSeedDemStep, 10);
  flag = 15;  // SIGTERM
  EXPECT_THROW(rve.advance(G, kSeedDemStep, 10), RveCancelled);
  EXPECT_EQ(rve.steps(), start.steps);
  flag = 0;
  Rve::workspace().cancel = nullptr;
  rve.rollback();
  rve.advance(G, kSeedDemStep, 500);
  reference.advance(G, kSeedDemStep, 500);
  expect_bitwise_equal(rve, reference);
}

// Every term of the ledger (its one list, ledger_terms), so a new term is compared too.
void expect_same_ledger(const EnergyLedger& a, const EnergyLedger& b) {
  for (const LedgerTerm& t : ledger_terms) EXPECT_EQ(a.*t.value, b.*t.value) << t.name;
}

// Issue 12: a restart is bitwise in the energy ledger too. The state is saved
// between two advance() calls whose gradients spin the frame differently (an MPM
// step boundary): the continuation books the lab spins' energy change against
// the saved frame spin w', as the uninterrupted run does (without w' in the
// state, imposed_work differs by 27 J of 673 J here: measured).
TEST(RveState, RestoreContinuesEveryLedgerTermBitwiseWhenTheSpinChanges) {
  Packing pk = fcc_packing(3, 1.0, 0.2, 2650.0);
  Mat3 G1 = Mat3::Zero(), G2 = Mat3::Zero();
  G1(0, 2) = 2.0, G1(2, 0) = 0.5;  // spin (G_xz − G_zx)/2 about y
  G2(0, 2) = 1.0, G2(2, 0) = -1.5, G2(0, 1) = 0.4, G2(1, 0) = -0.4;  // another spin, about y and z
  const double dt = kSeedDemStep;
  Rve original(RveParams{}, pk.particles, pk.lattice);
  original.set_at_rest_in_lab(G1);
  original.advance(G1, dt, 4000);
  ASSERT_GT(original.contact_count(), 0u);
  const Rve::State saved = original.state();
  EXPECT_TRUE(saved.frame_spin_known);
  EXPECT_GT(saved.frame_spin.norm(), 0.0);
  Rve restored = Rve::restore(RveParams{}, saved);
  for (const Mat3& G : {G2, G1, G2}) {
    original.advance(G, dt, 300);
    restored.advance(G, dt, 300);
  }
  expect_bitwise_equal(original, restored);
  expect_same_ledger(original.energy(), restored.energy());
  EXPECT_NE(original.energy().imposed_work, saved.energy.imposed_work);
}

}  // namespace
}  // namespace talus::dem
