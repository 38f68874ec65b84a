// A step that fails (a point leaving the grid, det F <= 0, a non-finite stress, a
// material's error) leaves
// the points and the clock exactly as they were at its start, so the trouble checkpoint
// is a consistent state and stepping again from it fails the same way; undo_step()
// does the same for a step that completed on this rank while another rank failed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>

#include "mpm/materials/linear_elastic.hpp"
#include "mpm/solver.hpp"

using namespace talus::mpm;

namespace {

// A heavy per-point state (standing in for an RVE): a history of every update it saw.
class Log final : public MaterialState {
 public:
  std::vector<double> seen;
  std::unique_ptr<MaterialState> clone() const override { return std::make_unique<Log>(*this); }
  bool copy_from(const MaterialState& other) override {
    const auto* o = dynamic_cast<const Log*>(&other);
    if (!o) return false;
    seen = o->seen;
    return true;
  }
  void pack(std::vector<std::byte>& out) const override {
    const auto* b = reinterpret_cast<const std::byte*>(seen.data());
    out.insert(out.end(), b, b + 8 * seen.size());
  }
  void unpack(std::span<const std::byte>& in) override {
    seen.resize(in.size() / 8);
    std::memcpy(seen.data(), in.data(), in.size());
    in = {};
  }
};

// Linear elastic, plus a heavy Log state and inline counter; its stress turns NaN for
// point `bad_id` once that point has been updated `bad_after` times.
class Poisoned final : public Material {
 public:
  Poisoned(std::uint64_t bad_id, double bad_after) : bad_id_(bad_id), bad_after_(bad_after) {}
  std::string_view type() const override { return "test_poisoned"; }
  Matrix3d update(const Matrix3d& G, double dt, const Matrix3d& s, StateRef st) const override {
    st.values[0] += 1;
    static_cast<Log*>(st.object)->seen.push_back(G(0, 0));
    if (st.point_id == bad_id_ && st.values[0] > bad_after_) return Matrix3d::Constant(std::nan(""));
    return elastic_.update(G, dt, s, st);
  }
  double wave_speed(double rho, const StateRef& st) const override { return elastic_.wave_speed(rho, st); }
  std::unique_ptr<MaterialState> make_state() const override { return std::make_unique<Log>(); }

 private:
  LinearElastic elastic_{1e6, 0.3};
  std::uint64_t bad_id_;
  double bad_after_;
};

// 200 points in a box of 8 x 8 cells, random velocities, free walls; material 0 linear
// elastic, material 1 poisoned (every other point).
std::unique_ptr<Solver<2>> make_solver(const std::string& scheme, std::uint64_t bad_id, double bad_after) {
  Grid<2> grid(Eigen::Vector2d::Constant(-1.0), Eigen::Vector2d::Constant(0.25), {8, 8});
  MaterialTable mats;
  mats.push_back(std::make_unique<LinearElastic>(1e6, 0.3));
  mats.push_back(std::make_unique<Poisoned>(bad_id, bad_after));
  MaterialPoints<2> pts;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.7, 0.7), m(0.5, 2.0), vel(-1, 1);
  for (int p = 0; p < 200; ++p) {
    MaterialPoints<2>::Init in;
    in.id = std::uint64_t(p);
    in.position << u(rng), u(rng);
    in.velocity << vel(rng), vel(rng);
    in.mass = m(rng);
    in.volume = 0.01;
    in.material = p % 2;
    pts.append(in, mats);
  }
  SolverSettings st;
  st.gravity << 0, -9.81, 0;
  Walls<2> walls;
  for (auto& w : walls) w.kind = Wall::Kind::free;
  auto s = std::make_unique<Solver<2>>(std::move(grid), std::move(pts), std::move(mats), make_shape_function("bspline2"),
                                       make_scheme<2>(scheme), walls, st);
  s->hooks.log = [](const std::string&) {};
  return s;
}

// Everything a step may change, copied out.
struct Snapshot {
  double time;
  std::uint64_t steps;
  std::vector<double> x, v, F, gv, sig, vol, cost, values;
  std::vector<std::vector<double>> heavy;
  explicit Snapshot(const Solver<2>& s)
      : time(s.time()),
        steps(s.steps()),
        x(s.points().position),
        v(s.points().velocity),
        F(s.points().deformation_gradient),
        gv(s.points().velocity_gradient),
        sig(s.points().stress),
        vol(s.points().volume),
        cost(s.points().cost),
        values(s.points().state_values) {
    for (const auto& o : s.points().state_object) {
      const auto* log = dynamic_cast<const Log*>(o.get());
      heavy.push_back(log ? log->seen : std::vector<double>{});
    }
  }
};

// Bitwise equality (NaN-safe for the stress: memcmp).
void expect_same(const Snapshot& a, const Snapshot& b, const std::string& what) {
  EXPECT_EQ(a.time, b.time) << what;
  EXPECT_EQ(a.steps, b.steps) << what;
  EXPECT_EQ(a.x, b.x) << what;
  EXPECT_EQ(a.v, b.v) << what;
  EXPECT_EQ(a.F, b.F) << what;
  EXPECT_EQ(a.gv, b.gv) << what;
  ASSERT_EQ(a.sig.size(), b.sig.size());
  EXPECT_EQ(std::memcmp(a.sig.data(), b.sig.data(), 8 * a.sig.size()), 0) << what << ": stress";
  EXPECT_EQ(a.vol, b.vol) << what;
  EXPECT_EQ(a.cost, b.cost) << what;
  EXPECT_EQ(a.values, b.values) << what;
  EXPECT_EQ(a.heavy, b.heavy) << what;
}

// Steps until step() throws; returns the message, with `before` the state at the start
// of the failing step.
std::string step_until_failure(Solver<2>& s, std::unique_ptr<Snapshot>& before) {
  for (int i = 0; i < 2000; ++i) {
    before = std::make_unique<Snapshot>(s);
    try {
      s.step();
    } catch (const std::runtime_error& e) {
      return e.what();
    }
  }
  return "";
}

}  // namespace

TEST(StepFailure, NonFiniteStressLeavesTheStartOfStepState) {
  // Point 101 (poisoned, in the middle of the point loop: the 100 points before it have
  // been updated when it fails) turns NaN at its 4th update.
  for (const char* scheme : {"usf", "usl", "musl"}) {
    auto s = make_solver(scheme, 101, 3);
    std::unique_ptr<Snapshot> before;
    const std::string message = step_until_failure(*s, before);
    ASSERT_NE(message.find("material point 101"), std::string::npos) << scheme << ": " << message;
    EXPECT_NE(message.find("not finite"), std::string::npos) << message;
    EXPECT_EQ(s->steps(), 3u) << scheme;  // three good steps, the fourth failed
    expect_same(Snapshot(*s), *before, std::string(scheme) + " after the failed step");
    // Stepping again from the restored state fails in the same way, at the same step.
    try {
      s->step();
      ADD_FAILURE() << scheme << ": the repeated step did not fail";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), message) << scheme;
    }
    expect_same(Snapshot(*s), *before, std::string(scheme) + " after the repeated step");
  }
}

TEST(StepFailure, PointLeavingTheGridLeavesTheStartOfStepState) {
  for (const char* scheme : {"usf", "usl", "musl"}) {
    auto s = make_solver(scheme, 999, 1e9);
    s->points().v(120) << 3e3, 0;  // drags its neighbours out through x_max
    std::unique_ptr<Snapshot> before;
    const std::string message = step_until_failure(*s, before);
    ASSERT_NE(message.find("left the grid"), std::string::npos) << scheme << ": " << message;
    EXPECT_GT(s->steps(), 0u) << scheme;  // it failed after some good steps
    expect_same(Snapshot(*s), *before, std::string(scheme) + " after the failed step");
  }
}

TEST(StepFailure, UndoStepRestoresTheStateBeforeACompletedStep) {
  for (const char* scheme : {"usf", "usl", "musl"}) {
    auto s = make_solver(scheme, 999, 1e9);
    s->step();
    const Snapshot before(*s);
    const double dt_before = s->dt();
    s->step();
    ASSERT_GT(s->time(), before.time);
    s->undo_step();
    expect_same(Snapshot(*s), before, std::string(scheme) + " after undo_step");
    EXPECT_EQ(s->dt(), dt_before) << scheme;
    // Undoing twice is a programming error, not a silent no-op.
    EXPECT_THROW(s->undo_step(), std::logic_error) << scheme;
  }
}

namespace {

// A heavy state that keeps its own start-of-step copy (as an RVE does): the solver must
// not clone it, only mark the step start and ask it to roll back.
class SelfRollback final : public MaterialState {
 public:
  double value = 0, at_start = 0;
  int marks = 0, rollbacks = 0;
  static inline int clones = 0;
  std::unique_ptr<MaterialState> clone() const override {
    ++clones;
    return std::make_unique<SelfRollback>(*this);
  }
  void pack(std::vector<std::byte>&) const override {}
  void unpack(std::span<const std::byte>&) override {}
  bool rolls_back_itself() const override { return true; }
  void mark_step_start() override {
    at_start = value;
    ++marks;
  }
  void roll_back_step() override {
    value = at_start;
    ++rollbacks;
  }
};

// Linear elastic whose points each own a SelfRollback summing grad_v(0,0) dt; update()
// throws std::runtime_error for the points listed in `bad` once `bad_after` updates
// have been done, and its wave speed is the state's `speed` (to see stable_dt use it).
class SelfRollingMaterial final : public Material {
 public:
  std::vector<std::uint64_t> bad;
  double bad_after = 1e9;
  mutable int updates = 0;
  std::string_view type() const override { return "test_self_rolling"; }
  Matrix3d update(const Matrix3d& G, double dt, const Matrix3d& s, StateRef st) const override {
    st.values[0] += 1;
    ++updates;
    static_cast<SelfRollback*>(st.object)->value += G(0, 0) * dt;
    if (std::find(bad.begin(), bad.end(), st.point_id) != bad.end() && st.values[0] > bad_after)
      throw std::runtime_error("test RVE stopped (thin box)");
    return elastic_.update(G, dt, s, st);
  }
  double wave_speed(double rho, const StateRef& st) const override {
    return elastic_.wave_speed(rho, st) * (1.0 + static_cast<const SelfRollback*>(st.object)->marks);
  }
  std::unique_ptr<MaterialState> make_state() const override { return std::make_unique<SelfRollback>(); }

 private:
  LinearElastic elastic_{1e6, 0.3};
};

// The solver of make_solver() with material 1 replaced by a SelfRollingMaterial.
std::unique_ptr<Solver<2>> make_self_rolling_solver(std::vector<std::uint64_t> bad, double bad_after) {
  Grid<2> grid(Eigen::Vector2d::Constant(-1.0), Eigen::Vector2d::Constant(0.25), {8, 8});
  MaterialTable mats;
  mats.push_back(std::make_unique<LinearElastic>(1e6, 0.3));
  auto rolling = std::make_unique<SelfRollingMaterial>();
  rolling->bad = std::move(bad);
  rolling->bad_after = bad_after;
  mats.push_back(std::move(rolling));
  MaterialPoints<2> pts;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.7, 0.7), vel(-1, 1);
  for (int p = 0; p < 200; ++p) {
    MaterialPoints<2>::Init in;
    in.id = std::uint64_t(p);
    in.position << u(rng), u(rng);
    in.velocity << vel(rng), vel(rng);
    in.mass = 1.0;
    in.volume = 0.01;
    in.material = p % 2;
    pts.append(in, mats);
  }
  Walls<2> walls;
  for (auto& w : walls) w.kind = Wall::Kind::free;
  auto s = std::make_unique<Solver<2>>(std::move(grid), std::move(pts), std::move(mats), make_shape_function("bspline2"),
                                       make_scheme<2>("musl"), walls, SolverSettings{});
  s->hooks.log = [](const std::string&) {};
  return s;
}

std::vector<double> rolling_values(const Solver<2>& s) {
  std::vector<double> out;
  for (const auto& o : s.points().state_object)
    if (o) out.push_back(static_cast<const SelfRollback&>(*o).value);
  return out;
}

}  // namespace

TEST(StepFailure, MaterialErrorNamesThePointAndRollsBackSelfRestoringStates) {
  SelfRollback::clones = 0;
  auto s = make_self_rolling_solver({101}, 3);
  std::unique_ptr<Snapshot> before;
  std::vector<double> values_before;
  std::string message;
  for (int i = 0; i < 10 && message.empty(); ++i) {
    before = std::make_unique<Snapshot>(*s);
    values_before = rolling_values(*s);
    try {
      s->step();
    } catch (const std::runtime_error& e) {
      message = e.what();
    }
  }
  // The point's id and position (where the step moved it: within |v| dt < 1 mm of its
  // start), then the material's own message.
  double x = 0, y = 0;
  ASSERT_EQ(std::sscanf(message.c_str(), "material point 101 at (%lf %lf) m: test RVE stopped (thin box)", &x, &y), 2)
      << message;
  EXPECT_NEAR(x, before->x[2 * 101], 1e-3);
  EXPECT_NEAR(y, before->x[2 * 101 + 1], 1e-3);
  EXPECT_NE(message.find(") m: test RVE stopped (thin box)"), std::string::npos) << message;
  EXPECT_EQ(message.find("more points failed"), std::string::npos) << message;  // only one did
  EXPECT_EQ(s->steps(), 3u);
  EXPECT_EQ(SelfRollback::clones, 0);  // never cloned by the step backup
  // Every heavy state was marked once per step (4) and rolled back once (the failed step).
  for (const auto& o : s->points().state_object) {
    if (!o) continue;
    EXPECT_EQ(static_cast<const SelfRollback&>(*o).marks, 4);
    EXPECT_EQ(static_cast<const SelfRollback&>(*o).rollbacks, 1);
  }
  EXPECT_EQ(rolling_values(*s), values_before);
  expect_same(Snapshot(*s), *before, "after the failed step");
}

TEST(StepFailure, AllFailingPointsAreUpdatedAndTheFirstIsNamed) {
  // Points 151, 11 and 75 fail in the same step; the message names the first in point
  // order (11) and counts the others, and every point's update ran (none skipped).
  auto s = make_self_rolling_solver({151, 11, 75}, 0);
  try {
    s->step();
    ADD_FAILURE() << "the step did not fail";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("material point 11 at ("), std::string::npos) << m;
    EXPECT_NE(m.find("(and 2 more points failed in this step)"), std::string::npos) << m;
  }
  EXPECT_EQ(static_cast<const SelfRollingMaterial&>(*s->materials()[1]).updates, 100);  // every odd point
}

TEST(StepFailure, UndoStepRollsBackSelfRestoringStates) {
  auto s = make_self_rolling_solver({}, 1e9);
  s->step();
  const auto values = rolling_values(*s);
  s->step();
  ASSERT_NE(rolling_values(*s), values);
  s->undo_step();
  EXPECT_EQ(rolling_values(*s), values);
  EXPECT_EQ(SelfRollback::clones, 0);
}

TEST(StableTimeStep, WaveSpeedSeesEachPointsState) {
  // The test material's wave speed is the elastic one times (1 + marks): after one step
  // every heavy state has one mark, so its points' speed doubles.
  auto s = make_self_rolling_solver({}, 1e9);
  const auto& P = s->points();
  const LinearElastic elastic(1e6, 0.3);
  auto expected = [&](int marks) {
    double dt = std::numeric_limits<double>::infinity();
    for (std::size_t p = 0; p < P.size(); ++p) {
      const double c0 = elastic.wave_speed(P.mass[p] / P.volume[p], P.state(p));
      const double c = c0 * (P.material[p] == 1 ? 1.0 + marks : 1.0);
      dt = std::min(dt, 0.25 / (c + P.v(p).norm()));
    }
    return 0.5 * dt;  // default cfl
  };
  EXPECT_DOUBLE_EQ(s->stable_dt(), expected(0));
  s->step();
  EXPECT_DOUBLE_EQ(s->stable_dt(), expected(1));
  EXPECT_LT(s->stable_dt(), 0.75 * expected(0));  // the state-dependent speed did shrink it
}

// A clock so far along that t + dt == t (a corrupt restart once gave dt = 2e-154 s at
// t = 0.02 s): the step refuses to run rather than repeat forever.
TEST(StepFailure, StepTooSmallToMoveTheClockStops) {
  auto s = make_solver("musl", 999, 1e9);
  s->restore_clock(1e300, 0);
  try {
    s->step();
    FAIL() << "a step that cannot move the clock ran";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("too small to advance the clock"), std::string::npos) << e.what();
  }
  EXPECT_EQ(s->time(), 1e300);
}
