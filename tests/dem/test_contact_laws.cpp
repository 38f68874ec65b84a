// The contact-law kernels on their own, against closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "dem/contact/contact_laws.hpp"
#include "dem/contact/normal_hertz.hpp"
#include "dem/contact/normal_linear.hpp"
#include "dem/contact/tangential_history.hpp"

namespace talus::dem::contact {
namespace {

TEST(ContactLaws, NormalSprings) {
  // paper Eq. 16 with k_n = 2e7 N/m^1.5 at δ = 1 mm: 2e7 · 1e-4.5 N.
  EXPECT_NEAR(hertz_force(2e7, 1e-3), 2e7 * std::pow(1e-3, 1.5), 1e-9);
  EXPECT_NEAR(hertz_stiffness(2e7, 1e-3), 1.5 * 2e7 * std::sqrt(1e-3), 1e-6);
  EXPECT_DOUBLE_EQ(linear_force(1e5, 0.01), 1000.0);
}

TEST(ContactLaws, RegistryByName) {
  EXPECT_EQ(normal_law("hertz"), NormalLaw::hertz);
  EXPECT_EQ(normal_law("linear"), NormalLaw::linear);
  EXPECT_EQ(tangential_law("history"), TangentialLaw::history);
  EXPECT_EQ(tangential_law("none"), TangentialLaw::none);
  try {
    normal_law("hooke");
    FAIL() << "unknown law accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("hooke"), std::string::npos);
  }
}

TEST(ContactLaws, RotationOntoTangentPlaneKeepsMagnitude) {
  const Vec3 f(3.0, 0.0, 4.0);
  const Vec3 n = Vec3(0.1, 0.0, 1.0).normalized();
  const Vec3 r = rotate_onto_plane(f, n);
  EXPECT_NEAR(r.dot(n), 0.0, 1e-14);  // round-off of unit vectors
  EXPECT_NEAR(r.norm(), 5.0, 1e-14);
}

TEST(ContactLaws, ASpringAlongTheNormalOrNoSpringRotatesToZero) {
  // The branch-free rotation selects 0 where the spring has no tangential part (no NaN from 0/0).
  const Vec3 n = Vec3(1.0, 2.0, 2.0) / 3.0;
  EXPECT_EQ(rotate_onto_plane(Vec3::Zero(), n), Vec3::Zero());
  EXPECT_EQ(rotate_onto_plane(Vec3(0, 0, 0.5), Vec3(0, 0, 1)), Vec3::Zero());
  // A new contact (no spring) sticking: force = spring = k_t v_t dt exactly.
  const HistoryTangential law{2e6, 0.3, 0.0};
  Vec3 spring = Vec3::Zero();
  const Vec3 f = law.force(spring, Vec3(0, 0, 1), Vec3(0.01, 0, 0), 1000.0, 1e-5);
  EXPECT_EQ(f, Vec3(2e6 * 1e-5 * 0.01, 0, 0));
  EXPECT_EQ(spring, f);
}

TEST(ContactLaws, SlidingSpringIsCappedAtCoulomb) {
  // Constant normal force and tangential slip rate: the spring grows k_t v dt
  // per step until |f_t| = μ f_n, then stays there, along the slip direction.
  const HistoryTangential law{2e6, 0.3, 0.0};
  const Vec3 n(0, 0, 1), vt(0.01, 0.0, 0.0);
  const double fn = 1000.0, dt = 1e-5;
  Vec3 spring = Vec3::Zero();
  double largest = 0.0;
  for (int step = 1; step <= 2000; ++step) {
    const Vec3 f = law.force(spring, n, vt, fn, dt);
    largest = std::max(largest, f.norm());
    if (step * 2e6 * 0.01 * dt < 0.3 * fn - 1e-9) {  // still sticking: elastic, exact
      EXPECT_NEAR(f.x(), step * 2e6 * 0.01 * dt, 1e-9);
    }
  }
  EXPECT_NEAR(spring.x(), 0.3 * fn, 1e-9);  // cap, to round-off
  EXPECT_NEAR(spring.y(), 0.0, 1e-12);
  EXPECT_LE(largest, 0.3 * fn * (1 + 1e-14));
  // Reversing the slip unloads elastically from the cap.
  const Vec3 back = law.force(spring, n, -vt, fn, dt);
  EXPECT_NEAR(back.x(), 0.3 * fn - 2e6 * 0.01 * dt, 1e-9);
}

}  // namespace
}  // namespace talus::dem::contact
