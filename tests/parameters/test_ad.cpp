// Forward-mode AD (manual appendix K): every function of 5.4.4 and the
// arithmetic operators against central finite differences, along real and
// imaginary directions, for real and complex arguments.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "flaps/parameters/ad.h"

using namespace flaps::parameters;

namespace {

// Checks d f(x0 + t dir) / dt at t = 0 from AD against a central difference.
void checkUnary(const std::function<Ad(const Ad&)>& f, cplx x0, cplx dir, const char* what) {
  Gradient g(1);
  g[0] = dir;
  const Ad r = f(Ad(x0, g));
  const double h = 1e-6 * std::max(1.0, std::abs(x0));
  const cplx fd = (f(Ad(x0 + h * dir)).value() - f(Ad(x0 - h * dir)).value()) / (2.0 * h);
  EXPECT_NEAR(std::abs(r.d(0) - fd), 0.0, 1e-6 * std::max(1.0, std::abs(fd)))
      << what << " at " << x0 << " direction " << dir << ": ad " << r.d(0) << " fd " << fd;
}

}  // namespace

TEST(Ad, ProductQuotientChain) {
  // The appendix K example: sqrt(3 s + s^2 + s^3) at s = 1 gives 2.23607, derivative 1.78885.
  const Ad s = Ad::variable(1.0, 0, 1);
  const Ad a = sqrt(3.0 * s + s * s + s * s * s);
  EXPECT_NEAR(a.real(), std::sqrt(5.0), 1e-15);
  EXPECT_NEAR(a.d(0).real(), (3.0 + 2.0 + 3.0) / (2.0 * std::sqrt(5.0)), 1e-15);
  EXPECT_NEAR(a.d(0).real(), 1.78885, 1e-5);
}

TEST(Ad, ConstantsHaveNoGradientAndMixSizes) {
  const Ad c(2.0);
  EXPECT_TRUE(c.gradient().empty());
  const Ad x = Ad::variable(3.0, 1, 3);
  const Ad y = c * x + c;
  ASSERT_EQ(y.gradient().size(), 3u);
  EXPECT_EQ(y.d(0), cplx(0.0));
  EXPECT_EQ(y.d(1), cplx(2.0));
  EXPECT_EQ(y.d(7), cplx(0.0));  // beyond the end: zero
}

TEST(Ad, GradientSpillsToHeapBeyondInline) {
  const std::size_t n = Gradient::kInline + 3;
  Ad sum(0.0);
  for (std::size_t i = 0; i < n; ++i) sum += double(i + 1) * Ad::variable(1.0, i, n);
  for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(sum.d(i), cplx(double(i + 1)));
  Gradient g = sum.gradient();
  g.resize(2);
  EXPECT_EQ(g[1], cplx(2.0));
}

TEST(Ad, EveryFunctionAgainstFiniteDifferences) {
  struct F {
    const char* name;
    std::function<Ad(const Ad&)> f;
    std::vector<cplx> at;
  };
  const cplx z(0.3, 0.4);
  const std::vector<F> fs = {
      {"abs", [](const Ad& a) { return abs(a); }, {-2.0, 3.0, z}},
      {"acos", [](const Ad& a) { return acos(a); }, {0.3, -0.7, z}},
      {"asin", [](const Ad& a) { return asin(a); }, {0.3, -0.7, z}},
      {"atan", [](const Ad& a) { return atan(a); }, {0.3, -7.0, z}},
      {"cos", [](const Ad& a) { return cos(a); }, {0.3, 2.0, z}},
      {"exp", [](const Ad& a) { return exp(a); }, {0.3, -2.0, z}},
      {"log", [](const Ad& a) { return log(a); }, {0.3, 20.0, z, -2.0}},
      {"log10", [](const Ad& a) { return log10(a); }, {0.3, 20.0, z}},
      {"sin", [](const Ad& a) { return sin(a); }, {0.3, 2.0, z}},
      {"sqrt", [](const Ad& a) { return sqrt(a); }, {0.3, 20.0, z, -4.0}},
      {"tan", [](const Ad& a) { return tan(a); }, {0.3, 1.2, z}},
      {"tanh", [](const Ad& a) { return tanh(a); }, {0.3, -1.2, z}},
      {"pow(x,2.5)", [](const Ad& a) { return pow(a, 2.5); }, {0.3, 2.0, z}},
      {"pow(x,3)", [](const Ad& a) { return pow(a, 3.0); }, {-1.5, 2.0, z}},
      {"pow(2,x)", [](const Ad& a) { return pow(Ad(2.0), a); }, {0.3, -2.0, z}},
      {"pow(x,x)", [](const Ad& a) { return pow(a, a); }, {0.3, 2.0, z}},
      {"max(x,1)", [](const Ad& a) { return max(a, Ad(1.0)); }, {0.3, 2.0}},
      {"min(x,1)", [](const Ad& a) { return min(a, Ad(1.0)); }, {0.3, 2.0}},
      {"x/(1+x*x)-x", [](const Ad& a) { return a / (1.0 + a * a) - a; }, {0.3, z}},
      {"Re", [](const Ad& a) { return realPart(a); }, {0.3, z}},
      {"Im", [](const Ad& a) { return imagPart(a); }, {0.3, z}},
  };
  for (const auto& f : fs)
    for (cplx x : f.at) {
      checkUnary(f.f, x, 1.0, f.name);
      // Imaginary directions only for holomorphic functions at complex points;
      // abs, max, min, Re, Im are functions of real variables (5.4.4).
      const std::string n = f.name;
      // Nor across the branch cut of log and sqrt on the negative real axis.
      const bool onCut = (n == "log" || n == "sqrt") && x.imag() == 0.0 && x.real() < 0.0;
      if (n != "abs" && n != "max(x,1)" && n != "min(x,1)" && !onCut) checkUnary(f.f, x, cplx(0.0, 1.0), f.name);
    }
}

TEST(Ad, SignHasZeroGradientAndPowAtZero) {
  const Ad x = Ad::variable(-0.5, 0, 1);
  EXPECT_EQ(sign(x).real(), -1.0);
  EXPECT_EQ(sign(x).d(0), cplx(0.0));
  EXPECT_EQ(sign(Ad(2.0)).real(), 1.0);
  const Ad zero = Ad::variable(0.0, 0, 1);
  EXPECT_EQ(pow(zero, 2.0).d(0), cplx(0.0));
  EXPECT_EQ(pow(zero, 1.0).d(0), cplx(1.0));
  EXPECT_EQ(pow(zero, 2.0).real(), 0.0);
  // A negative base with a fractional exponent is complex (principal branch).
  const Ad r = pow(Ad(-8.0), Ad(1.0 / 3.0));
  EXPECT_NEAR(std::abs(r.value() - std::pow(cplx(-8.0), 1.0 / 3.0)), 0.0, 1e-14);
}
