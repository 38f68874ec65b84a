// The inertial-number warning of talus run (design.md "Time scaling and the inertial number"):
// each branch from inertial numbers computed here from their definition, I = gamma_dot d sqrt(rho_s / p),
// for a simple shear of rate g (gamma_dot = sqrt(2) |dev D| = g), not from the solver.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "app/inertial_number_warning.hpp"

namespace {
using talus::app::inertial_number_warning;

// The slope's grains (d = 1 mm, rho_s = 2650 kg/m^3) at the preparation pressure 1 kPa.
double inertial_number(double shear_rate) { return shear_rate * 1e-3 * std::sqrt(2650.0 / 1e3); }

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// 4 /s: I_phys = 6.5e-3, quasi-static; time_scale 2 doubles the RVE's to 1.3e-2: the scaling moved it.
TEST(InertialNumberWarning, ATimeScaleThatMovesTheRvesPastTheLimitIsNamedAndToBeLowered) {
  const double phys = inertial_number(4.0), rve = 2 * phys;
  ASSERT_LT(phys, 1e-2);
  ASSERT_GT(rve, 1e-2);
  const std::string w = inertial_number_warning(rve, 1.5 * rve, phys, 1.5 * phys);
  EXPECT_TRUE(has(w, "materials.*.rve.time_scale moves the RVEs into another regime")) << w;
  EXPECT_TRUE(has(w, "lower materials.*.rve.time_scale towards 1")) << w;
  EXPECT_TRUE(has(w, "is 0.013 (largest 0.0195)")) << w;  // the RVE's I, printed to 3 digits
  EXPECT_TRUE(has(w, "without time_scale) is 0.00651")) << w;
  EXPECT_FALSE(has(w, "the flow itself is inertial")) << w;
}

// 10 /s at time_scale 1: I_phys = I_RVE = 1.6e-2: the flow is inertial; no time scale to lower.
TEST(InertialNumberWarning, AnInertialFlowAtTimeScaleOneIsSaidToBeTheFlowsOwn) {
  const double phys = inertial_number(10.0);
  ASSERT_GT(phys, 1e-2);
  const std::string w = inertial_number_warning(phys, 2 * phys, phys, 2 * phys);
  EXPECT_TRUE(has(w, "the flow itself is inertial")) << w;
  EXPECT_TRUE(has(w, "(without time_scale) is 0.0163 (largest 0.0326)")) << w;
  EXPECT_FALSE(has(w, "lower")) << w;
  EXPECT_FALSE(has(w, "moves the RVEs")) << w;
}

// The same inertial flow at time_scale 4: still the flow's own inertia, and no advice to lower the scale.
TEST(InertialNumberWarning, AnInertialFlowUnderATimeScaleIsStillTheFlowsOwn) {
  const double phys = inertial_number(10.0);
  const std::string w = inertial_number_warning(4 * phys, 8 * phys, phys, 2 * phys);
  EXPECT_TRUE(has(w, "the flow itself is inertial")) << w;
  EXPECT_TRUE(has(w, "(RVE I 0.0651)")) << w;
  EXPECT_FALSE(has(w, "lower")) << w;
}

// 2 /s at time_scale 2: I_RVE = 6.5e-3, below the limit: nothing to say.
TEST(InertialNumberWarning, QuasiStaticRvesGetNoWarning) {
  const double phys = inertial_number(2.0);
  EXPECT_EQ(inertial_number_warning(2 * phys, 3 * phys, phys, 1.5 * phys), "");
  // exactly at 1e-2 is still quasi-static ("past 1e-2" warns)
  EXPECT_EQ(inertial_number_warning(1e-2, 1e-2, 5e-3, 5e-3), "");
}
}  // namespace
