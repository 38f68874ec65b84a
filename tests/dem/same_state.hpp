// Two RVE states compared bit for bit, every field (a round trip through a file or a
// byte image, a restore, a replay must give back exactly what went in).
#pragma once

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "dem/rve.hpp"

namespace talus::test {

inline bool same_bits(const std::vector<dem::Vec3>& a, const std::vector<dem::Vec3>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(dem::Vec3)) == 0);
}
inline bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}
inline bool same_bits(const dem::Mat3& a, const dem::Mat3& b) { return std::memcmp(a.data(), b.data(), sizeof(dem::Mat3)) == 0; }

inline void expect_same_particles(const dem::Particles& a, const dem::Particles& b) {
  EXPECT_TRUE(same_bits(a.x, b.x));
  EXPECT_TRUE(same_bits(a.v, b.v));
  EXPECT_TRUE(same_bits(a.omega, b.omega));
  EXPECT_TRUE(same_bits(a.force, b.force));
  EXPECT_TRUE(same_bits(a.torque, b.torque));
  EXPECT_TRUE(same_bits(a.radius, b.radius));
  EXPECT_TRUE(same_bits(a.mass, b.mass));
  EXPECT_TRUE(same_bits(a.inertia, b.inertia));
}

inline void expect_same_state(const dem::Rve::State& a, const dem::Rve::State& b) {
  expect_same_particles(a.particles, b.particles);
  EXPECT_TRUE(same_bits(a.L, b.L));
  EXPECT_TRUE(same_bits(a.Q, b.Q));
  EXPECT_TRUE(same_bits(a.L_at_build, b.L_at_build));
  EXPECT_TRUE(same_bits(a.L0, b.L0));
  EXPECT_TRUE(same_bits(a.Q0, b.Q0));
  EXPECT_EQ(a.basis, b.basis);
  EXPECT_EQ(a.rebases, b.rebases);
  EXPECT_TRUE(same_bits(a.x_at_build, b.x_at_build));
  ASSERT_EQ(a.history.size(), b.history.size());
  for (std::size_t k = 0; k < a.history.size(); ++k) {
    EXPECT_EQ(a.history[k].i, b.history[k].i);
    EXPECT_EQ(a.history[k].j, b.history[k].j);
    EXPECT_EQ(std::memcmp(a.history[k].force.data(), b.history[k].force.data(), sizeof(dem::Vec3)), 0);
  }
  EXPECT_TRUE(same_bits(a.rolling, b.rolling));
  EXPECT_EQ(std::memcmp(&a.energy.rolling, &b.energy.rolling, sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(&a.time, &b.time, sizeof(double)), 0);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.neighbour_builds, b.neighbour_builds);
  EXPECT_EQ(std::memcmp(&a.energy, &b.energy, sizeof(dem::EnergyLedger)), 0);
  EXPECT_EQ(std::memcmp(a.frame_spin.data(), b.frame_spin.data(), sizeof(dem::Vec3)), 0);
  EXPECT_EQ(a.frame_spin_known, b.frame_spin_known);
}

}  // namespace talus::test
