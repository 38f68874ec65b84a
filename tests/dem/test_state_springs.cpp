// check_state_springs (dem/state_check.hpp): the springs of a stored state against the
// contact law at the overlaps of the stored positions. Genuine states of a sheared,
// compressed packing (sliding contacts, rolling resistance, dashpots) all pass; a spring
// just past the Coulomb cap, one on a pair that does not touch and a 1e6 x one are
// refused naming the field, the entry and the pair. The cap of the two-sphere test is the
// closed form mu k_n delta^1.5 of the test's own geometry.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "dem/packing.hpp"
#include "dem/rve.hpp"
#include "dem/state_check.hpp"

namespace talus::dem {
namespace {

// The message of check_state_springs, or "" when it accepts the state.
std::string refusal(const Rve::State& s, const RveParams& prm, double dt, double rate) {
  try {
    check_state_springs(s, prm, dt, rate);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

RveParams frictional(bool dashpots, bool rolling) {
  RveParams prm;
  prm.contact.friction = 0.3;
  if (dashpots) prm.contact.normal_damping = 500.0, prm.contact.tangential_damping = 200.0;  // N s/m (critical ~5e3)
  if (rolling) prm.contact.rolling = "elastic_plastic", prm.contact.rolling_friction = 0.05;
  return prm;
}

// 32 spheres of 0.21 m in FCC (a 2 mm gap), compressed and sheared into a frictional flow.
Mat3 loading() {
  Mat3 G = Mat3::Zero();
  G(0, 2) = 2.0;
  G(0, 0) = G(1, 1) = G(2, 2) = -0.05;
  return G;
}

struct Sheared {
  int states = 0, sliding = 0;  // states checked; states where a spring 1 + 1e-6 past its entry is refused
};

// Checks every step's state of the run; with `probe_cap`, also that the spring with the
// largest |f_t| of each state scaled by 1 + 1e-6 is refused whenever it is at its cap.
Sheared shear_and_check(const RveParams& prm, int steps, bool probe_cap) {
  Packing pk = fcc_packing(2, 0.6, 0.21, 2650.0, 0.0005, 7);
  Rve rve(prm, pk.particles, pk.lattice);
  const double dt = 0.25 * rve.critical_time_step();
  const Mat3 G = loading();
  Sheared out;
  for (int s = 0; s < steps; ++s) {
    rve.advance(G, dt, 1);
    const Rve::State st = rve.state();
    const std::string r = refusal(st, prm, dt, 2.0 * G.norm());
    EXPECT_EQ(r, "") << "a genuine state at step " << s + 1;
    if (!r.empty()) return out;
    ++out.states;
    if (!probe_cap || st.history.empty()) continue;
    for (std::size_t k = 0; k < st.history.size(); ++k) {
      Rve::State edited = st;
      edited.history[k].force *= 1.0 + 1e-6;
      if (!refusal(edited, prm, dt, 2.0 * G.norm()).empty()) {
        ++out.sliding;
        break;
      }
    }
  }
  return out;
}

TEST(StateSprings, GenuineStatesOfAFrictionalShearPassAndTheirSlidingSpringsSitAtTheCap) {
  // Without dashpots the bound is the law's cap itself (to 1e-9): sliding contacts sit on it.
  const Sheared plain = shear_and_check(frictional(false, false), 1500, true);
  EXPECT_EQ(plain.states, 1500);
  std::printf("states with a spring at its cap (refused 1e-6 past it): %d of %d\n", plain.sliding, plain.states);
  EXPECT_GT(plain.sliding, 50) << "a sliding spring 1e-6 past mu f_n is refused";
  const Sheared rolling = shear_and_check(frictional(false, true), 1500, false);
  EXPECT_EQ(rolling.states, 1500);
  // Dashpots raise f_n and the sticking spring by a force the bound allows from the stored speeds.
  const Sheared damped = shear_and_check(frictional(true, true), 1500, false);
  EXPECT_EQ(damped.states, 1500);
}

// Two spheres of 0.1 m pressed 1 mm together along x in a 2 m box (no image near), slid along y.
struct Pair {
  RveParams prm;
  Rve rve;
  double dt = 1e-6;
  Pair() : prm(frictional(false, true)), rve(prm, particles(), Mat3::Identity() * 2.0) {
    for (int s = 0; s < 200; ++s) rve.advance(Mat3::Zero(), dt, 1);
  }
  static Particles particles() {
    Particles p;
    p.add(Vec3(-0.0995, 0, 0), 0.1, 2650.0);
    p.add(Vec3(0.0995, 0, 0), 0.1, 2650.0);
    p.v[0] = Vec3(0, 0.5, 0);  // slides: the spring reaches mu f_n within ~20 steps
    p.v[1] = Vec3(0, -0.5, 0);
    p.omega[0] = Vec3(0, 0, 30.0);  // rolls: a rolling spring builds up
    return p;
  }
  // mu k_n delta^1.5 at the stored positions: the test's own Hertz law and geometry.
  double coulomb_cap(const Rve::State& s) const {
    const double delta = 0.2 - (s.particles.x[1] - s.particles.x[0]).norm();
    return prm.contact.friction * prm.contact.kn * std::pow(delta, 1.5);
  }
};

TEST(StateSprings, ASpringPastTheCoulombCapOrOnAPairApartIsRefusedNamingIt) {
  Pair pair;
  const Rve::State s = pair.rve.state();
  ASSERT_EQ(s.history.size(), 1u);
  const double cap = pair.coulomb_cap(s), ft = s.history[0].force.norm();
  ASSERT_GT(cap, 0.0);
  EXPECT_NEAR(ft, cap, 1e-9 * cap) << "the pair slides: its spring sits at mu f_n";
  EXPECT_EQ(refusal(s, pair.prm, pair.dt, 0.0), "");

  Rve::State past = s;
  past.history[0].force *= (1 + 1e-6) * cap / ft;
  const std::string r = refusal(past, pair.prm, pair.dt, 0.0);
  EXPECT_NE(r.find("'history' entry 0 (pair 0, 1) holds |f_t| = "), std::string::npos) << r;
  EXPECT_NE(r.find("more than the mu f_n = "), std::string::npos) << r;
  Rve::State below = s;
  below.history[0].force *= (1 - 1e-6) * cap / ft;
  EXPECT_EQ(refusal(below, pair.prm, pair.dt, 0.0), "");

  Rve::State huge = s;
  huge.history[0].force *= 1e6;
  EXPECT_NE(refusal(huge, pair.prm, pair.dt, 0.0).find("'history' entry 0"), std::string::npos);
  Rve::State rolling = s;
  rolling.rolling[0] *= 1e6;
  const std::string rr = refusal(rolling, pair.prm, pair.dt, 0.0);
  EXPECT_NE(rr.find("'history/rolling' entry 0 (pair 0, 1) holds |M_r| = "), std::string::npos) << rr;
  EXPECT_NE(rr.find("mu_r R_r f_n"), std::string::npos) << rr;

  // The pair moved 1.5 mm apart (0.5 mm gap): the pair loop would have released the spring.
  Rve::State apart = s;
  apart.particles.x[1].x() += 0.0015;
  const std::string a = refusal(apart, pair.prm, pair.dt, 0.0);
  EXPECT_NE(a.find("does not touch at the stored positions (gap 0.0005"), std::string::npos) << a;
  // A law that keeps no tangential spring.
  RveParams none = pair.prm;
  none.contact.tangential = "none";
  EXPECT_NE(refusal(s, none, pair.dt, 0.0).find("contact.tangential = none keeps none"), std::string::npos);
}

}  // namespace
}  // namespace talus::dem
