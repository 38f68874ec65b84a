// The force loop's vector kernels are compiled once per x86-64 vector level and chosen at
// run time (dem/isa_dispatch.hpp). Restarts, the rank-count tests and stored references
// rely on every level giving the baseline's bits: the same state through each level the
// CPU runs, every law set, compared bit for bit (a level the CPU lacks is skipped).
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/contact/contact_model.hpp"
#include "dem/contact_cutoff.hpp"
#include "dem/contact_forces.hpp"
#include "dem/isa_dispatch.hpp"
#include "dem/neighbour_list.hpp"
#include "dem/packing.hpp"

namespace talus::dem {
namespace {

// A jittered FCC of 108 spheres in a sheared box, the radii inflated so most neighbours
// overlap (several blocks of contacts), random velocities and spins, every pair's springs
// loaded at random so that contacts stick, slide and (for the open pairs) release.
struct ContactState {
  Particles p;
  PairList pairs;
  std::vector<Image> wraps;
  ContactInputs in;
};

ContactState contact_state() {
  const double box = 0.9, d = 0.2;
  Packing pk = fcc_packing(3, box, d, 2650.0, 0.003, 7);
  ContactState s;
  s.p = pk.particles;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    s.p.radius.edit()[i] *= 1.10 + 0.03 * u(rng);  // neighbours 0.212 apart: overlaps up to ~10 % of a radius
    s.p.v[i] = Vec3(u(rng), u(rng), u(rng));
    s.p.omega[i] = 10.0 * Vec3(u(rng), u(rng), u(rng));
  }
  Mat3 Lr = pk.lattice;
  Lr(0, 2) = 0.2 * box;  // a sheared box: images with an x shift
  const double skin = 0.02, rc = contact_cutoff(0.5 * d * 1.13, skin);
  NeighbourSearch search;
  search.build(s.p.x, s.p.radius, Lr, rc, skin, s.pairs);
  s.pairs.rolling.resize(s.pairs.size());
  for (std::size_t q = 0; q < s.pairs.size(); ++q) {
    s.pairs.spring[q] = 200.0 * Vec3(u(rng), u(rng), u(rng));  // some above μ f_n, some below
    s.pairs.rolling[q] = 5.0 * Vec3(u(rng), u(rng), u(rng));
  }
  s.wraps.assign(s.p.size(), Image::Zero());
  Mat3 U = Mat3::Zero();
  U(0, 2) = 0.5, U(0, 1) = -0.2, U(1, 1) = 0.1, U(2, 2) = -0.1;
  s.in = ContactInputs{U, Vec3(0.1, -0.2, 0.3), Lr, 1e-5, 0.5, false};
  return s;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Runs every law set at `level` and at the baseline on copies of one state; compares the bits.
void expect_level_gives_baseline_bits(isa::Level level) {
  if (!isa::supported(level)) GTEST_SKIP() << "this build or CPU does not run " << isa::name(level) << ": not compared";
  const ContactState s0 = contact_state();
  int law_sets = 0;
  for (const char* normal : {"hertz", "linear"})
    for (const char* tangential : {"history", "none"})
      for (const double gamma_n : {0.0, 50.0})
        for (const char* rolling : {"none", "elastic_plastic"})
          for (const bool ledger : {false, true}) {
            ContactParams c;
            c.normal = normal, c.kn = normal[0] == 'h' ? 2e7 : 1e6, c.tangential = tangential;
            c.normal_damping = gamma_n, c.tangential_damping = 0.5 * gamma_n;
            c.rolling = rolling, c.rolling_friction = 0.1, c.rolling_damping = 0.3;
            const contact::ContactModel model = contact::contact_model(c);
            ContactState a = s0, b = s0;
            a.in.ledger = b.in.ledger = ledger;
            const isa::Level before = isa::set_active(isa::Level::baseline);
            const ContactResult ra = contact_forces(model, a.in, a.p, a.pairs, a.wraps);
            isa::set_active(level);
            const ContactResult rb = contact_forces(model, b.in, b.p, b.pairs, b.wraps);
            isa::set_active(before);
            const std::string set = std::string(normal) + " " + tangential + " gamma_n " + std::to_string(gamma_n) +
                                    " " + rolling + (ledger ? " ledger" : "");
            ASSERT_GT(ra.contacts, 3 * 128u) << set;  // several full blocks and a partial one
            EXPECT_EQ(ra.contacts, rb.contacts) << set;
            EXPECT_TRUE(same_bits(a.p.force, b.p.force)) << set;
            EXPECT_TRUE(same_bits(a.p.torque, b.p.torque)) << set;
            EXPECT_TRUE(same_bits(a.pairs.spring, b.pairs.spring)) << set;
            EXPECT_TRUE(same_bits(a.pairs.rolling, b.pairs.rolling)) << set;
            for (int k = 0; k < 9; ++k) EXPECT_TRUE(same_bits(ra.lf(k), rb.lf(k))) << set << " lf " << k;
            for (const auto m : {&ContactResult::deepest, &ContactResult::overlap_excess, &ContactResult::stored,
                                 &ContactResult::power, &ContactResult::dashpot, &ContactResult::friction,
                                 &ContactResult::rolling})
              EXPECT_TRUE(same_bits(ra.*m, rb.*m)) << set;
            ++law_sets;
          }
  EXPECT_EQ(law_sets, 32);
}

TEST(ContactForcesIsa, Avx2GivesTheBaselineBits) { expect_level_gives_baseline_bits(isa::Level::avx2); }
TEST(ContactForcesIsa, Avx512GivesTheBaselineBits) { expect_level_gives_baseline_bits(isa::Level::avx512); }

TEST(ContactForcesIsa, TheActiveLevelIsOneTheCpuRuns) {
  EXPECT_TRUE(isa::supported(isa::active())) << isa::name(isa::active());
  for (const isa::Level l : {isa::Level::avx2, isa::Level::avx512})
    if (!isa::supported(l)) {
      EXPECT_THROW(isa::set_active(l), std::invalid_argument) << isa::name(l);
    }
}

}  // namespace
}  // namespace talus::dem
