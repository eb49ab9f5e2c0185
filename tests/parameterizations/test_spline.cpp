// Tensor-product splines: interpolation, polynomial reproduction, derivatives, appendix F's
// end transition, split breakpoints, smoothing limits and save/restore.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "flaps/core/error.h"
#include "flaps/parameterizations/spline.h"

using namespace flaps::parameterizations;
using Eigen::MatrixXcd;

namespace {

const std::vector<double> kNonUniform{0.0, 0.3, 1.1, 1.5, 2.9, 3.0, 4.7, 5.2};

double poly(const std::vector<double>& c, double x) {
  double s = 0.0;
  for (size_t i = c.size(); i-- > 0;) s = s * x + c[i];
  return s;
}
double dpoly(const std::vector<double>& c, double x) {
  double s = 0.0;
  for (size_t i = c.size(); i-- > 1;) s = s * x + i * c[i];
  return s;
}

Eigen::VectorXd sample(const std::vector<double>& x, const std::vector<double>& c) {
  Eigen::VectorXd y(x.size());
  for (size_t i = 0; i < x.size(); ++i) y(i) = poly(c, x[i]);
  return y;
}

}  // namespace

TEST(SplineAxis, InterpolatesAtNonUniformBreakpoints) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-3, 3);
  for (int k = 1; k <= 5; ++k) {
    SplineAxis ax(kNonUniform, {k, 0.0, -1});
    Eigen::VectorXd y(kNonUniform.size());
    for (auto& v : y) v = U(rng);
    for (size_t i = 0; i < kNonUniform.size(); ++i) {
      double f, df;
      ax.evaluate(y, kNonUniform[i], f, df);
      EXPECT_NEAR(f, y(i), 1e-12) << "degree " << k << " point " << i;
    }
  }
}

TEST(SplineAxis, ReproducesPolynomialsOfItsDegree) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-2, 2);
  for (int k = 1; k <= 5; ++k) {
    std::vector<double> c(k + 1);
    for (auto& v : c) v = U(rng);
    SplineAxis ax(kNonUniform, {k, 0.0, -1});
    Eigen::VectorXd y = sample(kNonUniform, c);
    for (double x = 0.0; x <= 5.2; x += 0.0731) {
      double f, df;
      ax.evaluate(y, x, f, df);
      EXPECT_NEAR(f, poly(c, x), 1e-10 * (1 + std::fabs(poly(c, x)))) << "k=" << k << " x=" << x;
      EXPECT_NEAR(df, dpoly(c, x), 1e-9 * (1 + std::fabs(dpoly(c, x)))) << "k=" << k << " x=" << x;
    }
  }
  // A cubic is not reproduced by a quadratic spline: the test above can fail.
  std::vector<double> cubic{0, 0, 0, 1};
  SplineAxis q(kNonUniform, {2, 0.0, -1});
  double f, df, worst = 0;
  for (double x = 0.0; x <= 5.2; x += 0.05) {
    q.evaluate(sample(kNonUniform, cubic), x, f, df);
    worst = std::max(worst, std::fabs(f - poly(cubic, x)));
  }
  EXPECT_GT(worst, 1e-3);
}

TEST(SplineAxis, DegreeDropsWithFewPoints) {
  SplineAxis three({1.0, 2.0, 4.0});
  EXPECT_EQ(three.degree(0), 2);
  std::vector<double> c{1.0, -2.0, 0.5};  // a quadratic is reproduced by 3 points
  Eigen::VectorXd y = sample({1.0, 2.0, 4.0}, c);
  double f, df;
  three.evaluate(y, 3.1, f, df);
  EXPECT_NEAR(f, poly(c, 3.1), 1e-12);
  SplineAxis two({1.0, 3.0});
  EXPECT_EQ(two.degree(0), 1);
  two.evaluate(Eigen::Vector2d(2.0, 6.0), 2.5, f, df);
  EXPECT_NEAR(f, 5.0, 1e-14);
  EXPECT_NEAR(df, 2.0, 1e-14);
  SplineAxis one({1.0});
  one.evaluate(Eigen::VectorXd::Constant(1, 4.0), 17.0, f, df);
  EXPECT_EQ(f, 4.0);
  EXPECT_EQ(df, 0.0);
}

TEST(SplineAxis, SlopeMatchesCentralDifferences) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1, 1);
  Eigen::VectorXd y(kNonUniform.size());
  for (auto& v : y) v = U(rng);
  for (int k : {2, 3, 4}) {
    SplineAxis ax(kNonUniform, {k, 0.0, -1});
    const double h = 1e-6;
    // inside, in the transitions and beyond them
    for (double x = -1.9; x <= 7.0; x += 0.113) {
      double f, df, fp, fm, d;
      ax.evaluate(y, x, f, df);
      ax.evaluate(y, x + h, fp, d);
      ax.evaluate(y, x - h, fm, d);
      EXPECT_NEAR(df, (fp - fm) / (2 * h), 2e-6) << "k=" << k << " x=" << x;
    }
  }
}

TEST(SplineAxis, AppendixFTransitionIsContinuousAndHolds) {
  std::vector<double> x{0.0, 1.0, 2.5, 3.0, 4.0};
  Eigen::VectorXd y(5);
  y << 1.0, 2.0, 0.5, 3.0, 1.0;  // ends with a steep slope so the transition matters
  SplineAxis ax(x);
  const double w = ax.transitionWidthUpper();
  EXPECT_DOUBLE_EQ(w, 1.0);  // default: the end interval
  EXPECT_DOUBLE_EQ(ax.transitionWidthLower(), 1.0);
  double fn, dfn;
  ax.evaluate(y, 4.0, fn, dfn);
  ASSERT_GT(std::fabs(dfn), 0.5);
  // Value and slope continuous at the end of the data.
  double f, df;
  ax.evaluate(y, 4.0 + 1e-9, f, df);
  EXPECT_NEAR(f, fn + 1e-9 * dfn, 1e-13);
  EXPECT_NEAR(df, dfn, 1e-7);
  // Appendix F eq. F.6 written out: G(t) = (-t^3/w^2 + t^2/w + t) A' + A.
  for (double t = 0.05; t < 2.5 * w; t += 0.05) {
    double tt = std::min(t, w);
    double G = (-tt * tt * tt / (w * w) + tt * tt / w + tt) * dfn + fn;
    double dG = t < w ? (-3 * t * t / (w * w) + 2 * t / w + 1) * dfn : 0.0;
    ax.evaluate(y, 4.0 + t, f, df);
    EXPECT_NEAR(f, G, 1e-12) << t;
    EXPECT_NEAR(df, dG, 1e-12) << t;
  }
  // Slope is zero where the transition meets the held value.
  ax.evaluate(y, 4.0 + w, f, df);
  EXPECT_NEAR(df, 0.0, 1e-13);
  EXPECT_NEAR(f, fn + w * dfn, 1e-13);
  // Lower end: the mirror image, f(a - t) = f(a) - phi(t) f'(a).
  double fa, dfa;
  ax.evaluate(y, 0.0, fa, dfa);
  ax.evaluate(y, -1e-9, f, df);
  EXPECT_NEAR(f, fa - 1e-9 * dfa, 1e-13);
  EXPECT_NEAR(df, dfa, 1e-7);
  ax.evaluate(y, -5.0, f, df);
  EXPECT_NEAR(f, fa - 1.0 * dfa, 1e-13);
  EXPECT_EQ(df, 0.0);
  // A zero width holds the end value with no transition.
  SplineAxis hold(x, {3, 0.0, 0.0});
  hold.evaluate(y, 4.2, f, df);
  EXPECT_DOUBLE_EQ(f, y(4));
  EXPECT_EQ(df, 0.0);
}

TEST(SplineAxis, RepeatedBreakpointSplitsTheSpline) {
  // Piecewise quadratic with a kink at 2: each side is reproduced exactly by its own cubic.
  auto fleft = [](double x) { return (2 - x) + 0.3 * x * x; };
  auto fright = [](double x) { return (x - 2) + 0.3 * x * x; };
  std::vector<double> x{0.0, 0.5, 1.0, 1.5, 2.0, 2.0, 2.7, 3.5, 4.0};
  Eigen::VectorXd y(x.size());
  for (size_t i = 0; i < x.size(); ++i) y(i) = (i <= 4) ? fleft(x[i]) : fright(x[i]);
  SplineAxis ax(x);
  EXPECT_EQ(ax.pieces(), 2);
  double f, df;
  for (double t = 0.0; t <= 4.0; t += 0.0625) {
    ax.evaluate(y, t, f, df);
    double ref = t <= 2.0 ? fleft(t) : fright(t);
    EXPECT_NEAR(f, ref, 1e-12) << t;
  }
  ax.evaluate(y, 2.0 - 1e-12, f, df);
  EXPECT_NEAR(df, -1.0 + 1.2, 1e-9);
  ax.evaluate(y, 2.0 + 1e-12, f, df);
  EXPECT_NEAR(df, 1.0 + 1.2, 1e-9);
  EXPECT_THROW(SplineAxis({0.0, 1.0, 1.0, 1.0, 2.0}), flaps::Error);
  EXPECT_THROW(SplineAxis({0.0, 2.0, 1.0}), flaps::Error);
}

TEST(SplineAxis, SmoothingLimits) {
  std::vector<double> x{0.0, 0.4, 1.0, 1.3, 2.2, 3.0, 3.1, 4.0, 5.5};
  Eigen::VectorXd y(x.size());
  y << 0.1, 1.9, 0.7, 2.5, 1.2, 3.3, 2.0, 4.1, 3.0;
  // Independent least-squares line through the data.
  double n = x.size(), sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    sx += x[i]; sy += y(i); sxx += x[i] * x[i]; sxy += x[i] * y(i);
  }
  double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx), icpt = (sy - slope * sx) / n;
  for (int k : {1, 3}) {
    SplineAxis interp(x, {k, 0.0, -1});
    SplineAxis zero(x, {k, 0.0, -1});
    EXPECT_EQ((interp.dataToCoef() - zero.dataToCoef()).norm(), 0.0);
    // The distance to the line falls like 1/smooth.
    double f, df, lastErr = 1e300;
    for (double s : {1e6, 1e8, 1e10, 1e16}) {
      SplineAxis huge(x, {k, s, -1});
      double err = 0;
      for (double t = 0.0; t <= 5.5; t += 0.25) {
        huge.evaluate(y, t, f, df);
        err = std::max({err, std::fabs(f - icpt - slope * t), std::fabs(df - slope)});
      }
      if (s < 1e11) {
        EXPECT_LT(err, lastErr / 30) << "k=" << k << " smooth=" << s;
      } else {  // no loss of accuracy at extreme factors
        EXPECT_LT(err, 1e-7) << "k=" << k << " smooth=" << s;
      }
      lastErr = err;
    }
    EXPECT_LT(lastErr, 1e-7);
    // Residual grows and roughness falls monotonically with the smoothing factor.
    double lastRes = -1, lastRough = 1e300;
    for (double s : {0.0, 1.0, 10.0, 100.0, 1e4}) {
      SplineAxis sm(x, {k, s, -1});
      double res = 0;
      for (size_t i = 0; i < x.size(); ++i) {
        sm.evaluate(y, x[i], f, df);
        res += (f - y(i)) * (f - y(i));
      }
      double rough = 0, fp, fm, d;
      for (double t = 0.05; t < 5.5; t += 0.05) {
        sm.evaluate(y, t, f, d);
        sm.evaluate(y, t + 0.05, fp, d);
        sm.evaluate(y, t - 0.05, fm, d);
        rough += std::pow((fp - 2 * f + fm) / 0.0025, 2);
      }
      if (s == 0.0) {
        EXPECT_LT(res, 1e-20);
      }
      EXPECT_GE(res, lastRes);
      EXPECT_LE(rough, lastRough * (1 + 1e-12));
      lastRes = res;
      lastRough = rough;
    }
  }
}

TEST(TensorSpline, TwoParametersReproduceTensorPolynomials) {
  // p(x,y) has degree 3 in x and 2 in y, reproduced by degree{x=3, y=2}.
  auto p = [](double x, double y) { return 1 + x - 0.5 * x * x * x + 2 * x * x * y - y * y; };
  auto px = [](double x, double y) { return 1 - 1.5 * x * x + 4 * x * y; };
  auto py = [](double x, double y) { return 2 * x * x - 2 * y; };
  auto q = [](double x, double y) { return x * y - 3; };
  std::vector<double> xs{0.0, 0.2, 0.9, 1.4, 2.0, 2.1}, ys{-1.0, -0.3, 0.5, 1.7};
  std::vector<std::vector<double>> pts;
  std::vector<MatrixXcd> mats;
  MatrixXcd A(2, 3), B(2, 3);
  A << 1.0, cplx(0, 2), 3.0, -1.0, 0.5, cplx(1, 1);
  B << 0.0, 1.0, cplx(0, -1), 2.0, 0.0, 4.0;
  // Given in scrambled order: fromPoints sorts them onto the grid.
  for (int j = static_cast<int>(ys.size()) - 1; j >= 0; --j)
    for (size_t i = 0; i < xs.size(); ++i) {
      pts.push_back({ys[j], xs[i]});
      mats.push_back(A * p(xs[i], ys[j]) + B * q(xs[i], ys[j]));
    }
  AxisOptions oy{2, 0.0, -1}, ox{3, 0.0, -1};
  auto ts = TensorSpline::fromPoints({"y", "x"}, pts, mats, true, {oy, ox});
  EXPECT_EQ(ts.parameters(), 2);
  for (double x = 0.0; x <= 2.1; x += 0.17)
    for (double y = -1.0; y <= 1.7; y += 0.23) {
      ParamMatrix r = ts.evaluate({y, x});
      MatrixXcd ref = A * p(x, y) + B * q(x, y);
      EXPECT_LT((r.value - ref).norm(), 1e-11 * (1 + ref.norm())) << x << " " << y;
      MatrixXcd dx = A * px(x, y) + B * y, dy = A * py(x, y) + B * x;
      EXPECT_LT((r.deriv.at("x") - dx).norm(), 1e-9 * (1 + dx.norm()));
      EXPECT_LT((r.deriv.at("y") - dy).norm(), 1e-9 * (1 + dy.norm()));
    }
  // Linear in y (degree{y=1}) is exact only at the breakpoints.
  auto lin = TensorSpline::fromPoints({"y", "x"}, pts, mats, true, {AxisOptions{1, 0, -1}, ox});
  ParamMatrix at = lin.evaluate({ys[2], xs[3]});
  EXPECT_LT((at.value - (A * p(xs[3], ys[2]) + B * q(xs[3], ys[2]))).norm(), 1e-12);
  ParamMatrix mid = lin.evaluate({0.1, xs[3]});
  EXPECT_GT((mid.value - (A * p(xs[3], 0.1) + B * q(xs[3], 0.1))).norm(), 1e-3);
}

TEST(TensorSpline, ThreeParametersInterpolateAndDifferentiate) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<double> a{0.0, 0.5, 1.5, 2.0}, b{10.0, 12.0, 15.0}, c{-1.0, 0.0, 0.3, 1.0, 2.0};
  std::vector<std::vector<double>> pts;
  std::vector<MatrixXcd> mats;
  for (double z : c)
    for (double y : b)
      for (double x : a) {
        pts.push_back({x, y, z});
        MatrixXcd m(2, 2);
        for (int i = 0; i < 4; ++i) m(i) = cplx(U(rng), U(rng));
        mats.push_back(m);
      }
  AxisOptions o;
  auto ts = TensorSpline::fromPoints({"a", "b", "c"}, pts, mats, true, {o, o, o});
  for (size_t i = 0; i < pts.size(); ++i)
    EXPECT_LT((ts.evaluate(pts[i]).value - mats[i]).norm(), 1e-12);
  const double h = 1e-6;
  const char* nm[] = {"a", "b", "c"};
  for (std::vector<double> x : {std::vector<double>{0.7, 11.1, 0.6}, {1.9, 14.5, -0.4},
                                {-0.3, 15.6, 2.4}, {0.25, 9.0, 1.7}}) {
    ParamMatrix r = ts.evaluate(x);
    for (int d = 0; d < 3; ++d) {
      auto xp = x, xm = x;
      xp[d] += h;
      xm[d] -= h;
      MatrixXcd fd = (ts.evaluate(xp).value - ts.evaluate(xm).value) / (2 * h);
      EXPECT_LT((r.deriv.at(nm[d]) - fd).norm(), 1e-6 * (1 + fd.norm())) << d;
    }
  }
}

TEST(TensorSpline, BadGridsAreErrors) {
  MatrixXcd m = MatrixXcd::Identity(2, 2);
  AxisOptions o;
  // a missing corner
  EXPECT_THROW(TensorSpline::fromPoints({"x", "y"}, {{0, 0}, {1, 0}, {0, 1}}, {m, m, m}, false,
                                        {o, o}),
               flaps::Error);
  // the same point twice with two parameters
  EXPECT_THROW(TensorSpline::fromPoints({"x", "y"}, {{0, 0}, {1, 0}, {0, 1}, {1, 1}, {1, 1}},
                                        {m, m, m, m, m}, false, {o, o}),
               flaps::Error);
  // shapes differ
  EXPECT_THROW(TensorSpline::fromPoints({"x"}, {{0}, {1}}, {m, MatrixXcd::Zero(3, 2)}, false, {o}),
               flaps::Error);
  EXPECT_THROW(SplineAxis({0.0, 1.0}, {0, 0.0, -1}), flaps::Error);
  EXPECT_THROW(SplineAxis({0.0, NAN}), flaps::Error);
}

TEST(TensorSpline, SaveRestoreIsBitExact) {
  std::vector<std::vector<double>> pts;
  std::vector<MatrixXcd> mats;
  for (double y : {0.0, 0.8, 2.0})
    for (double x : {0.0, 0.25, 0.5, 1.5, 3.0}) {
      pts.push_back({x, y});
      MatrixXcd m(2, 1);
      m << cplx(std::sin(x + y), x * y), cplx(std::exp(-x), 0.1 * y);
      mats.push_back(m);
    }
  auto ts = TensorSpline::fromPoints({"rfi", "mach"}, pts, mats, true,
                                     {AxisOptions{3, 2.5, 0.3}, AxisOptions{2, 0.0, -1}});
  flaps::xdr::Writer w;
  ts.write(w);
  flaps::xdr::Reader r(w.bytes(), "test");
  TensorSpline back = TensorSpline::read(r);
  EXPECT_TRUE(r.atEnd());
  flaps::xdr::Writer w2;
  back.write(w2);
  EXPECT_EQ(w.bytes(), w2.bytes());
  for (std::vector<double> x : {std::vector<double>{0.3, 0.1}, {2.9, 1.9}, {-0.2, 2.5}}) {
    ParamMatrix a = ts.evaluate(x), b = back.evaluate(x);
    EXPECT_EQ((a.value - b.value).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ((a.deriv.at("mach") - b.deriv.at("mach")).cwiseAbs().maxCoeff(), 0.0);
  }
  EXPECT_EQ(back.names()[1], "mach");
  EXPECT_EQ(back.axis(0).options().smooth, 2.5);
  // A truncated record is an error, not a crash.
  auto bytes = w.bytes();
  for (size_t cut : {size_t(3), bytes.size() / 2, bytes.size() - 1}) {
    flaps::xdr::Reader rt(bytes.data(), cut, "cut");
    EXPECT_THROW(TensorSpline::read(rt), flaps::Error);
  }
}
