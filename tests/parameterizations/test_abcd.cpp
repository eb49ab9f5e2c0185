// ABCD control laws: the appendix D reader (data and error locations) and T(s) of eq. C.18
// against an independent element-by-element evaluation, the transfer function, and finite
// differences for every derivative.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "flaps/core/error.h"
#include "flaps/formats/abcd.h"
#include "flaps/parameterizations/control_law.h"

using namespace flaps::parameterizations;
using flaps::formats::AbcdData;
using Eigen::MatrixXcd;

namespace {

// A hand-written law: 2 states, 2 inputs (displacement, velocity), 1 output; A(1,1) and
// A(2,1) interpolated in alt on 3 breakpoints; A(1,2) and A(2,1) share an internal delay.
const std::vector<std::string> kLines = {
    "# Test control law for the parameterization tests",
    "#  ns ni no nb nix nin",
    "   2  2  1  3  2   1",
    "# interpolation parameter",
    "alt",
    "# breakpoints",
    "0", "10000", "25000",
    "# interpolated elements",
    "1 1", "2 1",
    "# constant elements",
    "2 2",
    "# input delays",
    "0.01", "0",
    "# output delays",
    "0.02",
    "# exponents of s",
    "0", "1",
    "# A by rows",
    "-1.0", "0.5", "2.0", "-3.0",
    "# B",
    "1.0", "0", "0", "2.0",
    "# C",
    "0.7", "-0.4",
    "# D",
    "0.05", "0.1",
    "# spline coefficients: A(1,1) intervals 1, 2 then A(2,1) intervals 1, 2",
    "0", "0", "-1e-5", "-1.0",
    "0", "1e-9", "-1.0D-5", "-1.1",
    "1e-13", "0", "2e-5", "2.0",
    "0", "0", "5e-5", "2.3",
    "# internal time delays",
    "1",
    "2",
    "1 2",
    "2 1",
    "0.005",
};

std::string join(const std::vector<std::string>& lines, const char* eol = "\n") {
  std::string s;
  for (const auto& l : lines) s += l + eol;
  return s;
}

int lineOf(const std::vector<std::string>& lines, const std::string& text, int nth = 1) {
  for (size_t i = 0; i < lines.size(); ++i)
    if (lines[i] == text && --nth == 0) return static_cast<int>(i) + 1;
  return -1;
}

// The test's own A(x) (the polynomials the coefficients above encode) and slope.
double a11(double x, double* d) {
  if (x <= 10000) { *d = -1e-5; return -1.0 - 1e-5 * x; }
  double t = x - 10000;
  *d = -1e-5 + 2e-9 * t;
  return -1.1 - 1e-5 * t + 1e-9 * t * t;
}
double a21(double x, double* d) {
  if (x <= 10000) { *d = 3e-13 * x * x + 2e-5; return 2.0 + 2e-5 * x + 1e-13 * x * x * x; }
  *d = 5e-5;
  return 2.3 + 5e-5 * (x - 10000);
}

// Appendix F's hold outside [0, 25000], eq. F.6 with w the end interval.
double held(double (*fn)(double, double*), double x) {
  double d;
  if (x > 25000) {
    double f = fn(25000, &d), w = 15000, t = std::min(x - 25000, w);
    return f + (t + t * t / w - t * t * t / (w * w)) * d;
  }
  if (x < 0) {
    double f = fn(0, &d), w = 10000, t = std::min(-x, w);
    return f - (t + t * t / w - t * t * t / (w * w)) * d;
  }
  return fn(x, &d);
}

// Eq. C.18 written out element by element (independent of the library's block algebra).
MatrixXcd directT(const AbcdData& f, const MatrixXcd& psi, const MatrixXcd& KE, cplx s,
                  double x, const std::vector<double>& ig, const std::vector<double>& ip,
                  double og, double op) {
  const cplx I(0, 1);
  const int ne = psi.cols(), ns = 2, ni = 2, no = 1;
  double Ax[2][2] = {{held(a11, x), 0.5}, {held(a21, x), -3.0}};
  double tdel[2][2] = {{0, 0.005}, {0.005, 0}};
  cplx g[2], sig[2] = {1.0, s};
  double tin[2] = {0.01, 0.0};
  for (int i = 0; i < ni; ++i) g[i] = ig[i] * std::exp(I * ip[i]) * std::exp(-s * tin[i]);
  cplx h = og * std::exp(I * op) * std::exp(-s * 0.02);
  MatrixXcd T = MatrixXcd::Zero(ne + ns, ne + ns);
  for (int r = 0; r < ne; ++r)
    for (int c = 0; c < ne; ++c) {
      cplx sum = 0;
      for (int j = 0; j < no; ++j)
        for (int i = 0; i < ni; ++i) sum += KE(r, j) * h * f.D(j, i) * g[i] * sig[i] * psi(i, c);
      T(r, c) = -sum;
    }
  for (int r = 0; r < ne; ++r)
    for (int k = 0; k < ns; ++k) T(r, ne + k) = -KE(r, 0) * h * f.C(0, k);
  for (int k = 0; k < ns; ++k)
    for (int c = 0; c < ne; ++c) {
      cplx sum = 0;
      for (int i = 0; i < ni; ++i) sum += f.B(k, i) * g[i] * sig[i] * psi(i, c);
      T(ne + k, c) = sum;
    }
  for (int k = 0; k < ns; ++k)
    for (int l = 0; l < ns; ++l)
      T(ne + k, ne + l) = Ax[k][l] * std::exp(-s * tdel[k][l]) - (k == l ? s : cplx(0));
  return T;
}

struct Fixture {
  AbcdData file = flaps::formats::parseAbcdText(join(kLines), "law.abcd");
  MatrixXcd psi = MatrixXcd(2, 3);
  MatrixXcd KE = MatrixXcd(3, 1);
  Fixture() {
    psi << 1.0, 0.2, -0.5, 0.0, 1.5, 0.3;
    KE << 2.0, -1.0, 0.25;
  }
  ControlLawState state(cplx s, double x) const {
    ControlLawState st;
    st.s = s;
    st.x = x;
    st.igain = Eigen::Vector2d(1.3, 0.8);
    st.iphase = Eigen::Vector2d(0.2, -0.1);
    st.ogain = Eigen::VectorXd::Constant(1, 0.9);
    st.ophase = Eigen::VectorXd::Constant(1, 0.05);
    st.KE = KE;
    return st;
  }
};

}  // namespace

TEST(AbcdFile, ReadsEveryBlock) {
  Fixture fx;
  const AbcdData& a = fx.file;
  EXPECT_EQ(a.ns, 2);
  EXPECT_EQ(a.ni, 2);
  EXPECT_EQ(a.no, 1);
  EXPECT_EQ(a.parameter, "alt");
  EXPECT_EQ(a.breakpoints, (std::vector<double>{0, 10000, 25000}));
  ASSERT_EQ(a.interpolated.size(), 2u);
  EXPECT_EQ(a.interpolated[1], (flaps::formats::AbcdElement{1, 0}));
  ASSERT_EQ(a.constant.size(), 1u);
  EXPECT_EQ(a.constant[0], (flaps::formats::AbcdElement{1, 1}));
  EXPECT_EQ(a.inputDelay, (std::vector<double>{0.01, 0.0}));
  EXPECT_EQ(a.outputDelay, (std::vector<double>{0.02}));
  EXPECT_EQ(a.sExponent, (std::vector<int>{0, 1}));
  EXPECT_EQ(a.A(0, 1), 0.5);
  EXPECT_EQ(a.A(1, 0), 2.0);
  EXPECT_EQ(a.B(1, 1), 2.0);
  EXPECT_EQ(a.C(0, 1), -0.4);
  EXPECT_EQ(a.D(0, 1), 0.1);
  ASSERT_EQ(a.coef.size(), 2u);
  EXPECT_EQ(a.coef[0](1, 1), 1e-9);
  EXPECT_EQ(a.coef[0](1, 2), -1e-5);  // Fortran D exponent
  EXPECT_EQ(a.coef[1](0, 0), 1e-13);
  ASSERT_EQ(a.internalDelays.size(), 1u);
  EXPECT_EQ(a.internalDelays[0].delay, 0.005);
  EXPECT_EQ(a.internalDelays[0].elements.size(), 2u);
  // Windows line ends read the same.
  AbcdData crlf = flaps::formats::parseAbcdText(join(kLines, "\r\n"), "law.abcd");
  EXPECT_EQ(crlf.A, a.A);
  EXPECT_EQ(crlf.internalDelays[0].delay, 0.005);
}

TEST(AbcdFile, ErrorsNameFileLineAndColumn) {
  struct Case {
    std::string find, replace;
    int nth;
    std::string expect;
  };
  std::vector<Case> cases = {
      {"   2  2  1  3  2   1", "   2  2  1  3  2", 1, "6 items"},
      {"-3.0", "-3.O", 1, "must be a number"},
      {"2 1", "3 1", 1, "outside"},
      {"10000", "-5", 1, "increasing"},
      {"1", "3", 1, "0, 1 or 2"},
      {"0.7", "0.7 # sensor gain", 1, "1 item"},
      {"0.02", "-0.02", 1, "negative"},
      {"alt", "alt vcas", 1, "1 item"},
      {"2 2", "1 1", 1, "listed twice"},
  };
  for (const auto& c : cases) {
    auto lines = kLines;
    int ln = lineOf(lines, c.find, c.nth);
    ASSERT_GT(ln, 0) << c.find;
    lines[ln - 1] = c.replace;
    try {
      flaps::formats::parseAbcdText(join(lines), "bad.abcd");
      ADD_FAILURE() << "no error for: " << c.replace;
    } catch (const flaps::Error& e) {
      EXPECT_EQ(e.where().file, "bad.abcd");
      EXPECT_EQ(e.where().line, ln) << e.what();
      EXPECT_GT(e.where().column, 0);
      EXPECT_NE(std::string(e.what()).find(c.expect), std::string::npos) << e.what();
      EXPECT_NE(e.formatted().find("bad.abcd:" + std::to_string(ln)), std::string::npos)
          << e.formatted();
    }
  }
  // Truncated: refused at the header before anything is allocated.
  auto cut = kLines;
  cut.resize(cut.size() - 12);
  try {
    flaps::formats::parseAbcdText(join(cut), "cut.abcd");
    ADD_FAILURE() << "no error for a truncated file";
  } catch (const flaps::Error& e) {
    EXPECT_EQ(e.where().line, 3);
    EXPECT_NE(std::string(e.what()).find("promises"), std::string::npos) << e.what();
  }
  // Truncated in the delay blocks (the header count is met): the end of file is named.
  auto cut2 = kLines;
  cut2.pop_back();
  try {
    flaps::formats::parseAbcdText(join(cut2), "cut2.abcd");
    ADD_FAILURE();
  } catch (const flaps::Error& e) {
    EXPECT_EQ(e.where().file, "cut2.abcd");
    EXPECT_NE(std::string(e.what()).find("ends"), std::string::npos) << e.what();
  }
  auto extra = kLines;
  extra.push_back("42");
  try {
    flaps::formats::parseAbcdText(join(extra), "x.abcd");
    ADD_FAILURE();
  } catch (const flaps::Error& e) {
    EXPECT_EQ(e.where().line, static_cast<int>(extra.size()));
  }
  // An absurd header is an error, not an allocation failure.
  auto huge = kLines;
  huge[2] = "999999 2 1 3 2 1";
  EXPECT_THROW(flaps::formats::parseAbcdText(join(huge), "h.abcd"), flaps::Error);
  EXPECT_THROW(flaps::formats::readAbcd("/nonexistent/dir/law.abcd"), flaps::Error);
}

TEST(AbcdFile, ReadsFromDisk) {
  std::string path = ::testing::TempDir() + "paramz_law.abcd";
  {
    std::ofstream o(path);
    o << join(kLines);
  }
  AbcdData a = flaps::formats::readAbcd(path);
  EXPECT_EQ(a.source, path);
  EXPECT_EQ(a.coef[1](1, 3), 2.3);
  std::remove(path.c_str());
}

TEST(ControlLaw, InterpolatesAWithHeldEnds) {
  Fixture fx;
  ControlLaw law(fx.file, fx.psi);
  for (double x : {0.0, 3000.0, 10000.0, 17000.0, 25000.0}) {
    Eigen::MatrixXd dA;
    Eigen::MatrixXd A = law.aReal(x, &dA);
    double d11, d21;
    EXPECT_NEAR(A(0, 0), a11(x, &d11), 1e-14);
    EXPECT_NEAR(A(1, 0), a21(x, &d21), 1e-14);
    EXPECT_NEAR(dA(0, 0), d11, 1e-18);
    EXPECT_NEAR(dA(1, 0), d21, 1e-18);
    EXPECT_EQ(A(0, 1), 0.5);
    EXPECT_EQ(A(1, 1), -3.0);
    EXPECT_EQ(dA(0, 1), 0.0);
  }
  // Beyond 25000 the transition (width 15000, the end interval) then a hold at f + w f'.
  double d;
  double f = a21(25000, &d);
  Eigen::MatrixXd dA;
  EXPECT_NEAR(law.aReal(25000 + 1e-3, &dA)(1, 0), f + 1e-3 * d, 1e-12);
  EXPECT_NEAR(dA(1, 0), d, 1e-10);
  EXPECT_NEAR(law.aReal(40000, &dA)(1, 0), f + 15000 * d, 1e-12);
  EXPECT_NEAR(dA(1, 0), 0.0, 1e-18);
  EXPECT_NEAR(law.aReal(90000, &dA)(1, 0), f + 15000 * d, 1e-12);
  // below 0: mirror, width 10000
  f = a11(0, &d);
  EXPECT_NEAR(law.aReal(-20000, &dA)(0, 0), f - 10000 * d, 1e-12);
}

TEST(ControlLaw, MatchesEquationC18) {
  Fixture fx;
  ControlLaw law(fx.file, fx.psi);
  for (cplx s : {cplx(0, 5.0), cplx(-0.3, 12.0), cplx(0.5, 0.0)})
    for (double x : {2000.0, 18000.0, 30000.0, -4000.0, 60000.0}) {
      ControlLawState st = fx.state(s, x);
      MatrixXcd T = law.evaluate(st).T;
      MatrixXcd ref = directT(fx.file, fx.psi, fx.KE, s, x, {1.3, 0.8}, {0.2, -0.1}, 0.9, 0.05);
      EXPECT_LT((T - ref).norm(), 1e-12 * ref.norm()) << s << " " << x;
    }
  // Shared gains (one value for all inputs) are the same as repeating it.
  ControlLawState one = fx.state(cplx(0, 3), 5000), two = one;
  one.igain = Eigen::VectorXd::Constant(1, 1.7);
  two.igain = Eigen::Vector2d(1.7, 1.7);
  EXPECT_EQ((law.evaluate(one).T - law.evaluate(two).T).norm(), 0.0);
}

TEST(ControlLaw, EliminatingStatesGivesTheTransferFunction) {
  // With no internal delays, the Schur complement of A - sI in T is
  //   -KE H (D + C (sI - A)^-1 B) G S Psi,
  // the closed-form frequency response of the state-space law.
  Fixture fx;
  AbcdData f = fx.file;
  f.internalDelays.clear();
  ControlLaw law(f, fx.psi);
  cplx s(-0.2, 7.0);
  double x = 12000;
  ControlLawState st = fx.state(s, x);
  MatrixXcd T = law.evaluate(st).T;
  const int ne = 3;
  MatrixXcd schur = T.topLeftCorner(ne, ne) -
                    T.topRightCorner(ne, 2) *
                        T.bottomRightCorner(2, 2).partialPivLu().solve(T.bottomLeftCorner(2, ne));
  double d;
  Eigen::Matrix2cd A;
  A << a11(x, &d), 0.5, a21(x, &d), -3.0;
  Eigen::Matrix2cd sIA = s * Eigen::Matrix2cd::Identity() - A;
  Eigen::MatrixXcd tf = f.D.cast<cplx>() + f.C.cast<cplx>() * sIA.inverse() * f.B.cast<cplx>();
  const cplx I(0, 1);
  cplx h = 0.9 * std::exp(I * 0.05) * std::exp(-s * 0.02);
  Eigen::Vector2cd gs(1.3 * std::exp(I * 0.2) * std::exp(-s * 0.01) * 1.0,
                      0.8 * std::exp(-I * 0.1) * s);
  MatrixXcd ref = -fx.KE * h * tf * gs.asDiagonal() * fx.psi;
  EXPECT_LT((schur - ref).norm(), 1e-12 * ref.norm());
}

TEST(ControlLaw, DerivativesMatchFiniteDifferences) {
  Fixture fx;
  for (double smooth : {0.0, 3.0}) {
    ControlLaw law(fx.file, fx.psi, smooth);
    for (double x : {4000.0, 16000.0, 27000.0, -3000.0}) {
      ControlLawState st = fx.state(cplx(-0.4, 6.0), x);
      ControlLawValue v = law.evaluate(st);
      auto fd = [&](auto modify, double h) {
        ControlLawState p = st, m = st;
        modify(p, h);
        modify(m, -h);
        return MatrixXcd((law.evaluate(p).T - law.evaluate(m).T) / (2 * h));
      };
      auto near = [](const MatrixXcd& a, const MatrixXcd& b, const char* what) {
        EXPECT_LT((a - b).norm(), 1e-6 * (1 + b.norm())) << what;
      };
      near(v.dTds, fd([](ControlLawState& s, double h) { s.s += h; }, 1e-6), "s real");
      // analytic in s: the same derivative along the imaginary direction
      {
        ControlLawState p = st, m = st;
        p.s += cplx(0, 1e-6);
        m.s -= cplx(0, 1e-6);
        MatrixXcd d = (law.evaluate(p).T - law.evaluate(m).T) / cplx(0, 2e-6);
        near(v.dTds, d, "s imaginary");
      }
      near(v.dTdx, fd([](ControlLawState& s, double h) { s.x += h; }, 1e-2), "x");
      for (int i = 0; i < 2; ++i) {
        near(v.dIgain[i], fd([i](ControlLawState& s, double h) { s.igain(i) += h; }, 1e-6),
             "igain");
        near(v.dIphase[i], fd([i](ControlLawState& s, double h) { s.iphase(i) += h; }, 1e-6),
             "iphase");
      }
      near(v.dOgain[0], fd([](ControlLawState& s, double h) { s.ogain(0) += h; }, 1e-6), "ogain");
      near(v.dOphase[0], fd([](ControlLawState& s, double h) { s.ophase(0) += h; }, 1e-6),
           "ophase");
      MatrixXcd dKE(3, 1);
      dKE << 0.3, cplx(0, 1), -2.0;
      near(law.dTdKE(st, dKE), fd([&](ControlLawState& s, double h) { s.KE += h * dKE; }, 1e-6),
           "KE");
    }
  }
}

TEST(ControlLaw, SmoothingKeepsTheValuesClose) {
  Fixture fx;
  ControlLaw exact(fx.file, fx.psi), smooth(fx.file, fx.psi, 1.0), flat(fx.file, fx.psi, 1e12);
  for (double x : {0.0, 10000.0, 25000.0}) {
    // small smoothing changes the A(1,1) and A(2,1) elements little at the breakpoints
    EXPECT_NEAR(smooth.aReal(x)(1, 0), exact.aReal(x)(1, 0), 0.02);
  }
  // an enormous factor gives the least-squares line through the three breakpoint values
  double d, y0 = a21(0, &d), y1 = a21(10000, &d), y2 = a21(25000, &d);
  double xm = 35000.0 / 3, ym = (y0 + y1 + y2) / 3;
  double slope = ((0 - xm) * (y0 - ym) + (10000 - xm) * (y1 - ym) + (25000 - xm) * (y2 - ym)) /
                 ((0 - xm) * (0 - xm) + (10000 - xm) * (10000 - xm) + (25000 - xm) * (25000 - xm));
  Eigen::MatrixXd dA;
  EXPECT_NEAR(flat.aReal(17000, &dA)(1, 0), ym + slope * (17000 - xm), 1e-6);
  EXPECT_NEAR(dA(1, 0), slope, 1e-10);
}

TEST(ControlLaw, BadShapesAreErrors) {
  Fixture fx;
  EXPECT_THROW(ControlLaw(fx.file, MatrixXcd::Zero(3, 3)), flaps::Error);
  ControlLaw law(fx.file, fx.psi);
  ControlLawState st = fx.state(cplx(0, 1), 0);
  st.KE = MatrixXcd::Zero(2, 1);
  EXPECT_THROW(law.evaluate(st), flaps::Error);
  st = fx.state(cplx(0, 1), 0);
  st.igain = Eigen::Vector3d(1, 1, 1);
  EXPECT_THROW(law.evaluate(st), flaps::Error);
}

TEST(ControlLaw, SaveRestoreIsBitExact) {
  Fixture fx;
  ControlLaw law(fx.file, fx.psi, 2.0, 500.0);
  flaps::xdr::Writer w;
  law.write(w);
  flaps::xdr::Reader r(w.bytes(), "test");
  ControlLaw back = ControlLaw::read(r);
  EXPECT_TRUE(r.atEnd());
  flaps::xdr::Writer w2;
  back.write(w2);
  EXPECT_EQ(w.bytes(), w2.bytes());
  ControlLawState st = fx.state(cplx(-0.1, 4.0), 26000);
  EXPECT_EQ((law.evaluate(st).T - back.evaluate(st).T).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(back.data().parameter, "alt");
  auto bytes = w.bytes();
  for (size_t cut : {size_t(10), bytes.size() / 3, bytes.size() - 4}) {
    flaps::xdr::Reader rc(bytes.data(), cut, "cut");
    EXPECT_THROW(ControlLaw::read(rc), flaps::Error);
  }
}
