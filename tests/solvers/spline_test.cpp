// The test-support spline against polynomials it must reproduce exactly.
#include <gtest/gtest.h>

#include "flaps/core/error.h"
#include "flutter_support.h"

using flaps::testsupport::ComplexSpline;
using cd = std::complex<double>;

namespace {
cd cubic(double t) { return cd(1.0 - 2.0 * t + 0.5 * t * t * t, 3.0 * t * t - t * t * t); }
cd dcubic(double t) { return cd(-2.0 + 1.5 * t * t, 6.0 * t - 3.0 * t * t); }
}  // namespace

TEST(SplineSupport, NotAKnotReproducesCubics) {
  std::vector<double> x = {0.0, 0.3, 0.5, 1.1, 1.2, 2.0};
  std::vector<Eigen::MatrixXcd> y;
  for (double t : x) y.push_back(Eigen::MatrixXcd::Constant(2, 1, cubic(t)));
  ComplexSpline sp(x, y, ComplexSpline::EndCondition::NotAKnot);
  Eigen::MatrixXcd v, dv;
  for (double t : {0.0, 0.1, 0.77, 1.15, 1.9, 2.0}) {
    sp.eval(t, v, dv);
    EXPECT_LT(std::abs(v(1, 0) - cubic(t)), 1e-12);
    EXPECT_LT(std::abs(dv(0, 0) - dcubic(t)), 1e-11);
  }
}

TEST(SplineSupport, NaturalReproducesLinesAndInterpolates) {
  std::vector<double> x = {0.0, 1.0, 1.5, 3.0, 4.0};
  std::vector<Eigen::MatrixXcd> y;
  for (double t : x) y.push_back(Eigen::MatrixXcd::Constant(1, 1, cd(2.0 - t, 3.0 * t)));
  ComplexSpline sp(x, y, ComplexSpline::EndCondition::Natural);
  Eigen::MatrixXcd v, dv;
  sp.eval(2.2, v, dv);
  EXPECT_LT(std::abs(v(0, 0) - cd(-0.2, 6.6)), 1e-13);
  EXPECT_LT(std::abs(dv(0, 0) - cd(-1.0, 3.0)), 1e-13);
  EXPECT_THROW(ComplexSpline({0.0, 1.0, 1.0, 2.0}, std::vector<Eigen::MatrixXcd>(4, v)), flaps::Error);
}
