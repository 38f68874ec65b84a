// Shape functions: partition of unity, gradients summing to zero, linear completeness,
// B-spline C1 continuity across cell faces, and derivative = finite difference.
#include <gtest/gtest.h>

#include <cmath>

#include "mpm/shape/ugimp.hpp"
#include "mpm/shape_function.hpp"

using namespace talus::mpm;

namespace {
struct Eval {
  double value[8] = {}, deriv[8] = {};  // by node offset from node -2 .. 5
};
// Weights of nodes -2..5 for a point at xi (all kernels touch only these for xi in [0, 3]).
Eval eval(const ShapeFunction& s, double xi, double half) {
  int first = 0;
  double w[kMaxSupport], dw[kMaxSupport];
  s.weights(xi, half, first, w, dw);
  Eval e;
  for (int k = 0; k < s.support(); ++k) {
    e.value[first + k + 2] = w[k];
    e.deriv[first + k + 2] = dw[k];
  }
  return e;
}
}  // namespace

class EachShape : public ::testing::TestWithParam<std::string> {};

TEST_P(EachShape, PartitionOfUnityGradientSumAndLinearReproduction) {
  const auto s = make_shape_function(GetParam());
  for (double xi = 0.0; xi <= 3.0; xi += 0.0137) {
    const Eval e = eval(*s, xi, 0.25);
    double sum = 0, dsum = 0, first_moment = 0;
    for (int n = 0; n < 8; ++n) {
      sum += e.value[n];
      dsum += e.deriv[n];
      first_moment += e.value[n] * (n - 2);
      EXPECT_GE(e.value[n], -1e-15) << "weights are non-negative";
    }
    // Round-off of a handful of products of O(1) numbers.
    EXPECT_NEAR(sum, 1.0, 1e-14) << GetParam() << " xi " << xi;
    EXPECT_NEAR(dsum, 0.0, 1e-14) << GetParam() << " xi " << xi;
    // Sum_i N_i x_i = x for all three kernels (they reproduce linear fields).
    EXPECT_NEAR(first_moment, xi, 1e-13) << GetParam() << " xi " << xi;
  }
}

TEST_P(EachShape, DerivativeMatchesFiniteDifference) {
  const auto s = make_shape_function(GetParam());
  const double h = 1e-6;
  for (double xi = 0.05; xi <= 2.95; xi += 0.0731) {
    const Eval a = eval(*s, xi - h, 0.25), b = eval(*s, xi + h, 0.25), c = eval(*s, xi, 0.25);
    for (int n = 0; n < 8; ++n) {
      // Central difference error O(h^2 w''') plus round-off 1e-16/h; kinks (linear at nodes) are avoided by the xi grid.
      EXPECT_NEAR(c.deriv[n], (b.value[n] - a.value[n]) / (2 * h), 1e-6) << GetParam() << " xi " << xi << " node " << n - 2;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Shapes, EachShape, ::testing::Values("linear", "ugimp", "bspline2"));

TEST(ShapeFunctions, QuadraticBSplineIsC1AcrossCellFaces) {
  const auto s = make_shape_function("bspline2");
  // Faces of the B-spline pieces are at half-integers (knots) for node-centred splines
  // and integers for the cell faces; check both, value and slope, from each side.
  for (double knot : {0.5, 1.0, 1.5, 2.0, 2.5}) {
    const double eps = 1e-9;
    const Eval l = eval(*s, knot - eps, 0), r = eval(*s, knot + eps, 0);
    for (int n = 0; n < 8; ++n) {
      EXPECT_NEAR(l.value[n], r.value[n], 1e-8) << "value jump at " << knot;  // slope * 2 eps
      EXPECT_NEAR(l.deriv[n], r.deriv[n], 1e-8) << "slope jump at " << knot;  // curvature * 2 eps
    }
  }
  // The linear kernel, for contrast, has slope jumps at nodes: that is the cell-crossing noise.
  const auto lin = make_shape_function("linear");
  const Eval l = eval(*lin, 1.0 - 1e-9, 0), r = eval(*lin, 1.0 + 1e-9, 0);
  EXPECT_NEAR(std::abs(l.deriv[3] - r.deriv[3]), 2.0, 1e-12);
}

TEST(ShapeFunctions, QuadraticBSplineKnownValues) {
  // N(0) = 3/4, N(+-1) = 1/8 at a node (Steffen et al. 2008, Eq. 8).
  const auto s = make_shape_function("bspline2");
  const Eval e = eval(*s, 1.0, 0);
  EXPECT_NEAR(e.value[3], 0.75, 1e-15);
  EXPECT_NEAR(e.value[2], 0.125, 1e-15);
  EXPECT_NEAR(e.value[4], 0.125, 1e-15);
}

TEST(ShapeFunctions, UgimpIsTheCellAverageOfTheTent) {
  // uGIMP weight = (1 / 2lp) * integral of the linear tent over [r - lp, r + lp]; check by quadrature.
  for (double lp : {0.125, 0.25, 0.5}) {
    for (double r = -1.6; r <= 1.6; r += 0.0917) {
      double w = 0, dw = 0;
      ugimp_weight(r, lp, w, dw);
      const int n = 20000;
      double q = 0;
      for (int k = 0; k < n; ++k) {
        const double x = r - lp + (k + 0.5) * 2 * lp / n;
        q += std::max(0.0, 1 - std::abs(x));
      }
      q /= n;
      EXPECT_NEAR(w, q, 1e-7) << "lp " << lp << " r " << r;  // midpoint rule, error ~ (2lp/n)^2 at kinks
    }
  }
}

TEST(ShapeFunctions, UnknownNameListsKnownOnes) {
  try {
    make_shape_function("cubic");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("bspline2"), std::string::npos);
  }
}
