// The alge expression engine on its own (no database): manual 4.1 and 10.5.
// References are analytic (hand-computed small matrices, identities that hold
// exactly in exact arithmetic) or computed independently with Eigen/std.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "flaps/commands/alge_expression.h"

namespace alge = flaps::commands::alge;
using alge::Complex;
using alge::Dense;
using Eigen::MatrixXcd;
using Eigen::MatrixXd;

namespace {

// A miniature alge job: named matrices and scalar temporaries, equations run in order.
struct Job : alge::Scope {
  std::map<std::string, Dense> mats;
  std::map<std::string, alge::Scalar> temps;

  std::optional<alge::Scalar> temporary(const std::string& n) const override {
    auto it = temps.find(n);
    if (it == temps.end()) return std::nullopt;
    return it->second;
  }
  bool hasMatrix(const std::string& id) const override { return mats.count(id) > 0; }
  std::string suggestMatrix(const std::string& id) const override {
    std::vector<std::string> names;
    for (auto& [k, v] : mats) names.push_back(k);
    return flaps::nearestName(id, names);
  }

  // Runs one equation; returns the value (matrices are also stored).
  alge::Value run(const std::string& text, int column = 1) {
    flaps::SourceLoc loc{"deck.ax", 3, column, std::string(static_cast<size_t>(column - 1), ' ') + text, ""};
    alge::Equation eq = alge::parseEquation(text, loc);
    alge::resolve(eq, *this);
    alge::Value v = alge::evaluate(eq, [&](int k) -> const Dense& { return mats.at(eq.refs.at(static_cast<size_t>(k)).idText); });
    auto m = alge::finalMatrix(eq, v);
    if (m) mats[eq.lhs] = *m;
    else temps[eq.lhs] = v.scalar;
    return v;
  }
  const Dense& get(const std::string& n) const { return mats.at(n); }
  template <class E> void put(const std::string& n, const Eigen::MatrixBase<E>& m) {
    if constexpr (Eigen::NumTraits<typename E::Scalar>::IsComplex) mats[n] = Dense::cplx(m);
    else mats[n] = Dense::real(m);
  }
  void putd(const std::string& n, MatrixXd m) { mats[n] = Dense::real(std::move(m)); }
  void putc(const std::string& n, MatrixXcd m) { mats[n] = Dense::cplx(std::move(m)); }
};

// The error a run throws, with its column.
struct Fault {
  std::string message;
  int column = 0;
};
Fault faultOf(Job& job, const std::string& text, int column = 1) {
  try {
    job.run(text, column);
  } catch (const flaps::Error& e) {
    return {e.what(), e.where().column};
  }
  ADD_FAILURE() << "no error for: " << text;
  return {};
}

MatrixXd randomMatrix(int r, int c, unsigned seed) {
  std::srand(seed);
  return MatrixXd::Random(r, c);
}

}  // namespace

TEST(AlgeExpression, ShouldBeZeroIdentityOfSection41) {
  Job job;
  job.put("Q", randomMatrix(7, 4, 11));
  job.run("shouldbezero = (Q (T)*Q)(-1)*(Q(t)*Q) - Q(-1)*Q");
  const Dense& z = job.get("shouldbezero");
  ASSERT_EQ(z.rows(), 4);
  ASSERT_EQ(z.cols(), 4);
  EXPECT_FALSE(z.complex);
  EXPECT_LT(z.re.cwiseAbs().maxCoeff(), 1e-12);
  // And each half is the identity on its own (Q has full column rank).
  job.run("p = Q(-1)*Q");
  EXPECT_LT((job.get("p").re - MatrixXd::Identity(4, 4)).norm(), 1e-12);
}

TEST(AlgeExpression, PseudoInverseHandExample) {
  // A = [1;2]: A+ = A^T/(A^T A) = [1/5 2/5].
  Job job;
  MatrixXd a(2, 1);
  a << 1, 2;
  job.put("A", a);
  job.run("P = A(-1)");
  const Dense& p = job.get("P");
  ASSERT_EQ(p.rows(), 1);
  ASSERT_EQ(p.cols(), 2);
  EXPECT_NEAR(p.re(0, 0), 0.2, 1e-15);
  EXPECT_NEAR(p.re(0, 1), 0.4, 1e-15);
}

TEST(AlgeExpression, PenroseConditionsForRectangularAndRankDeficient) {
  Job job;
  MatrixXd wide = randomMatrix(3, 6, 5);
  MatrixXd tall = randomMatrix(6, 3, 6);
  // Rank 2 6x4: product of 6x2 and 2x4.
  MatrixXd deficient = randomMatrix(6, 2, 7) * randomMatrix(2, 4, 8);
  MatrixXcd cx = randomMatrix(5, 3, 9).cast<Complex>() + Complex(0, 1) * randomMatrix(5, 3, 10).cast<Complex>();
  job.put("W", wide);
  job.put("T", tall);
  job.put("D", deficient);
  job.put("C", cx);
  for (std::string m : {"W", "T", "D", "C"}) {
    SCOPED_TRACE(m);
    job.run("r1 = " + m + "*" + m + "(-1)*" + m + " - " + m);                          // A A+ A = A
    job.run("r2 = " + m + "(-1)*" + m + "*" + m + "(-1) - " + m + "(-1)");            // A+ A A+ = A+
    job.run("r3 = (" + m + "*" + m + "(-1))(*) - " + m + "*" + m + "(-1)");           // (A A+)^H = A A+
    job.run("r4 = (" + m + "(-1)*" + m + ")(*) - " + m + "(-1)*" + m);                // (A+ A)^H = A+ A
    for (std::string r : {"r1", "r2", "r3", "r4"})
      EXPECT_LT(job.get(r).asComplex().cwiseAbs().maxCoeff(), 1e-12) << r;
  }
  EXPECT_TRUE(job.get("r1").complex);  // C was complex
}

TEST(AlgeExpression, InverseTransposeAndConjugateTranspose) {
  Job job;
  MatrixXd b(2, 2);
  b << 4, 1, 2, 3;  // det 10, inverse [3 -1; -2 4]/10
  job.put("b", b);
  job.run("x = b(-t)");
  MatrixXd expect(2, 2);
  expect << 0.3, -0.2, -0.1, 0.4;
  EXPECT_LT((job.get("x").re - expect).norm(), 1e-15);
  job.run("y = b(-T) - b(-1)(t)");
  EXPECT_LT(job.get("y").re.norm(), 1e-15);
  MatrixXcd c(1, 2);
  c << Complex(1, 2), Complex(3, -4);
  job.put("c", c);
  job.run("h = c(*)");
  EXPECT_EQ(job.get("h").cx(0, 0), Complex(1, -2));
  EXPECT_EQ(job.get("h").cx(1, 0), Complex(3, 4));
  job.run("tt = c(t)");
  EXPECT_EQ(job.get("tt").cx(1, 0), Complex(3, -4));
}

TEST(AlgeExpression, ComplexScalarTimesRealMatrix) {
  // k = (1/sqrt(1 + i0.03))*AEKHH (4.1); the reference square root is
  // computed in polar form.
  Job job;
  MatrixXd k(2, 2);
  k << 1, 2, 3, 4;
  job.put("AEKHH", k);
  job.run("k = (1/sqrt (1 + i0.03))*AEKHH");
  double r = std::sqrt(std::hypot(1.0, 0.03)), th = 0.5 * std::atan2(0.03, 1.0);
  Complex s = 1.0 / Complex(r * std::cos(th), r * std::sin(th));
  const Dense& out = job.get("k");
  ASSERT_TRUE(out.complex);
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) EXPECT_NEAR(std::abs(out.cx(i, j) - s * k(i, j)), 0.0, 1e-15);
}

TEST(AlgeExpression, MbarEquation41) {
  Job job;
  MatrixXd m(2, 2), t(2, 2);
  m << 2, 0, 0, 4;
  t << 1, 1, 0, 1;
  job.put("M", m);
  job.put("T", t);
  job.run("Mbar = T(t)*M(-1)*T/pow(2,1/3)");
  // T^t M^-1 T = [.5 .5; .5 .75] by hand; cube root of 2 = 1.2599210498948732.
  MatrixXd expect(2, 2);
  expect << 0.5, 0.5, 0.5, 0.75;
  expect /= 1.2599210498948732;
  EXPECT_LT((job.get("Mbar").re - expect).norm(), 1e-15);
}

TEST(AlgeExpression, ScalingSelectedRowsAndColumns) {
  Job job;
  MatrixXd g = MatrixXd::Constant(10, 3, 1.0);
  job.put("GMASS", g);
  job.run("s = 3*GMASS{row=(3 to 10 by 2), col=(1,2)}");
  const MatrixXd& s = job.get("s").re;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 3; ++j) {
      bool selected = (i + 1 == 3 || i + 1 == 5 || i + 1 == 7 || i + 1 == 9) && j < 2;
      EXPECT_EQ(s(i, j), selected ? 3.0 : 1.0) << i << "," << j;
    }
  // 4.1: a complex scalar on a diagonal block; the rest stays as it was.
  MatrixXd k = MatrixXd::Constant(8, 8, 2.0);
  job.put("AEKHH", k);
  job.run("k=(1/sqrt(1 + i0.03))*AEKHH{rows=(3 to 6), cols=(3 to 6) }");
  const Dense& kc = job.get("k");
  ASSERT_TRUE(kc.complex);
  Complex sc = 1.0 / std::sqrt(Complex(1, 0.03));
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j) {
      bool in = i >= 2 && i <= 5 && j >= 2 && j <= 5;
      EXPECT_NEAR(std::abs(kc.cx(i, j) - (in ? 2.0 * sc : Complex(2.0))), 0.0, 1e-15);
    }
  // A divisor after the matrix and repeated scalars keep to the selection.
  job.run("d = GMASS{col=3}/4*2");
  EXPECT_EQ(job.get("d").re(0, 2), 0.5);
  EXPECT_EQ(job.get("d").re(0, 0), 1.0);
}

TEST(AlgeExpression, ExamplesOf1053) {
  Job job;
  MatrixXd x(3, 2), b(3, 3), c(2, 2);
  x << 1, 2, 0, 1, 3, -1;
  b << 4, 1, 0, 1, 3, 1, 0, 1, 2;
  c << 1, 0, 0, 1;
  job.put("x", x);
  job.put("b", b);
  job.put("c", c);
  job.run("a = DPR*((x(t)*b(-1)*x) + c)");
  MatrixXd expect = (180.0 / M_PI) * (x.transpose() * b.fullPivLu().solve(x) + c);
  EXPECT_LT((job.get("a").re - expect).norm(), 1e-12 * expect.norm());

  alge::Value t = job.run("t = \"PI*sqrt(1/3) * pow(3, .5)\"");
  ASSERT_EQ(t.kind, alge::Value::Kind::Scalar);
  EXPECT_NEAR(t.scalar.v.real(), M_PI, 1e-15);
  EXPECT_FALSE(t.scalar.complex);
  job.run("a = t*b");
  job.run("c2 = t*t*b");
  EXPECT_LT((job.get("a").re - M_PI * b).norm(), 1e-14);
  EXPECT_LT((job.get("c2").re - M_PI * M_PI * b).norm(), 1e-13);

  // (G+c)/@G: G is a matrix here, @G the acceleration of gravity.
  job.put("G", c);
  job.run("g = (G+c)/@G");
  EXPECT_NEAR(job.get("g").re(0, 0), 2.0 / 386.0885826, 1e-17);

  MatrixXd m1(2, 1), m2(2, 1);
  m1 << 1, 2;
  m2 << 3, 4;
  job.put("m1", m1);
  job.put("m2", m2);
  job.run("modes = \"(1+i0)*m1 + (0+i1)*m2\"");
  const Dense& modes = job.get("modes");
  ASSERT_TRUE(modes.complex);
  EXPECT_EQ(modes.cx(0, 0), Complex(1, 3));
  EXPECT_EQ(modes.cx(1, 0), Complex(2, 4));
}

TEST(AlgeExpression, ScalarTemporaryAndConstants) {
  Job job;
  job.put("AEMHH", MatrixXd::Identity(3, 3) * 37.4);
  job.run("scale = 1/sqrt(37.4)");
  job.run("M = scale*AEMHH");
  EXPECT_NEAR(job.get("M").re(1, 1), std::sqrt(37.4), 1e-14);
  EXPECT_EQ(job.get("M").re(0, 1), 0.0);
  // 2.5: values from their definitions.
  EXPECT_DOUBLE_EQ(job.run("v = HZPRS").scalar.v.real(), 1.0 / (2.0 * M_PI));
  EXPECT_DOUBLE_EQ(job.run("v = DPR").scalar.v.real(), 180.0 / M_PI);
  EXPECT_DOUBLE_EQ(job.run("v = RPD").scalar.v.real(), M_PI / 180.0);
  EXPECT_DOUBLE_EQ(job.run("v = G").scalar.v.real(), 386.0885826);
  EXPECT_NEAR(job.run("v = KPIPS").scalar.v.real(), 0.0493736500, 1e-10);  // eq. 2.1
  EXPECT_DOUBLE_EQ(job.run("v = RSRPM").scalar.v.real(), 2.0 * M_PI / 60.0);  // the formula of 2.5
  EXPECT_DOUBLE_EQ(job.run("v = PI").scalar.v.real(), 3.14159265358979323846);
}

TEST(AlgeExpression, ComplexLiteralsOf24And105) {
  Job job;
  auto val = [&](const std::string& e) { return job.run("s = " + e).scalar; };
  EXPECT_EQ(val("(1.2+3i)").v, Complex(1.2, 3));
  EXPECT_EQ(val("(1e-4+j6.3)").v, Complex(1e-4, 6.3));
  EXPECT_EQ(val("(3+i3)").v, Complex(3, 3));
  EXPECT_EQ(val("(3.14+i6.28)").v, Complex(3.14, 6.28));
  EXPECT_EQ(val("(314D-2 + 0.628e+1i)").v, Complex(3.14, 6.28));
  EXPECT_EQ(val("31400.00D-2").v, Complex(314, 0));
  EXPECT_EQ(val(".314E+3").v, Complex(314, 0));
  EXPECT_TRUE(val("(1+i0)").complex);
  EXPECT_FALSE(val("2*3").complex);
  EXPECT_EQ(val("i*i").v, Complex(-1, 0));
}

TEST(AlgeExpression, Functions544AgainstLibm) {
  Job job;
  auto r = [&](const std::string& e) { return job.run("s = " + e).scalar.v.real(); };
  EXPECT_DOUBLE_EQ(r("abs(-2.5)"), 2.5);
  EXPECT_DOUBLE_EQ(r("acos(0.3)"), std::acos(0.3));
  EXPECT_DOUBLE_EQ(r("asin(0.3)"), std::asin(0.3));
  EXPECT_DOUBLE_EQ(r("atan(0.3)"), std::atan(0.3));
  EXPECT_DOUBLE_EQ(r("arctan(0.3)"), std::atan(0.3));
  EXPECT_DOUBLE_EQ(r("cos(0.3)"), std::cos(0.3));
  EXPECT_DOUBLE_EQ(r("exp(0.3)"), std::exp(0.3));
  EXPECT_DOUBLE_EQ(r("log(0.3)"), std::log(0.3));
  EXPECT_DOUBLE_EQ(r("log10(0.3)"), std::log10(0.3));
  EXPECT_DOUBLE_EQ(r("max(0.3, -2)"), 0.3);
  EXPECT_DOUBLE_EQ(r("min(0.3, -2)"), -2);
  EXPECT_DOUBLE_EQ(r("pow(2, 10)"), 1024);
  EXPECT_DOUBLE_EQ(r("pow(-2, 3)"), -8);
  EXPECT_DOUBLE_EQ(r("sign(-0.3)"), -1);
  EXPECT_DOUBLE_EQ(r("sign(4)"), 1);
  EXPECT_DOUBLE_EQ(r("sin(0.3)"), std::sin(0.3));
  EXPECT_DOUBLE_EQ(r("sqrt(0.3)"), std::sqrt(0.3));
  EXPECT_DOUBLE_EQ(r("tan(0.3)"), std::tan(0.3));
  EXPECT_DOUBLE_EQ(r("tanh(0.3)"), std::tanh(0.3));
  EXPECT_DOUBLE_EQ(r("G*sin(PI/2)"), 386.0885826);  // 5.4.1
  // Outside the real domain the complex branch answers: sqrt(-4) = 2i.
  alge::Scalar s = job.run("s = sqrt(-4)").scalar;
  EXPECT_TRUE(s.complex);
  EXPECT_NEAR(std::abs(s.v - Complex(0, 2)), 0.0, 1e-15);
  alge::Scalar e = job.run("s = exp(i*PI)").scalar;
  EXPECT_NEAR(std::abs(e.v - Complex(-1, 0)), 0.0, 1e-15);
  EXPECT_NE(faultOf(job, "s = max((1+2i), 3)").message.find("real"), std::string::npos);
}

TEST(AlgeExpression, IdentityAndSizes) {
  Job job;
  job.run("A = 3*I{size=5}");
  EXPECT_EQ(job.get("A").re, 3.0 * MatrixXd::Identity(5, 5));
  MatrixXd k(2, 2);
  k << 5, 1, 1, 7;
  job.put("K", k);
  job.run("B = K - I");
  MatrixXd expect = k - MatrixXd::Identity(2, 2);
  EXPECT_EQ(job.get("B").re, expect);
  job.run("C = (2*I)*K + K*I/2 - I{size=2}");
  EXPECT_EQ(job.get("C").re, 2.5 * k - MatrixXd::Identity(2, 2));
  Fault f = faultOf(job, "D = 2*I");
  EXPECT_NE(f.message.find("size of I cannot be deduced"), std::string::npos) << f.message;
  f = faultOf(job, "D = K + I{size=3}");
  EXPECT_NE(f.message.find("does not conform"), std::string::npos) << f.message;
}

TEST(AlgeExpression, DiagRealImagConj) {
  Job job;
  MatrixXd b(3, 1);
  b << 1, 4, 9;
  job.put("b", b);
  job.run("a = diag(sqrt(2)*b)");
  MatrixXd expect = MatrixXd::Zero(3, 3);
  expect.diagonal() << std::sqrt(2.0), 4 * std::sqrt(2.0), 9 * std::sqrt(2.0);
  EXPECT_LT((job.get("a").re - expect).norm(), 1e-15);
  job.run("dd = diag(a)");  // square -> column of its diagonal
  EXPECT_EQ(job.get("dd").rows(), 3);
  EXPECT_EQ(job.get("dd").cols(), 1);
  EXPECT_DOUBLE_EQ(job.get("dd").re(2, 0), 9 * std::sqrt(2.0));

  MatrixXcd z(2, 2), w(2, 2);
  z << Complex(1, 2), Complex(0, 1), Complex(3, 0), Complex(-1, -1);
  w << Complex(2, 0), Complex(1, 1), Complex(0, -2), Complex(5, 3);
  job.put("z", z);
  job.put("w", w);
  job.run("r = real(z+w)");
  EXPECT_FALSE(job.get("r").complex);
  EXPECT_EQ(job.get("r").re, MatrixXd((z + w).real()));
  job.run("s = imag(z(*)*z)");
  const MatrixXd& s = job.get("s").re;
  EXPECT_LT((s + s.transpose()).norm(), 1e-14);  // skew-symmetric (10.5)
  job.run("c = conj((z-w)(-1))");
  MatrixXcd ref = (z - w).inverse().conjugate();
  EXPECT_LT((job.get("c").cx - ref).norm(), 1e-14);
}

TEST(AlgeExpression, MacHandValuesAndSelection) {
  Job job;
  MatrixXd b(2, 3), c(2, 3);
  b << 1, 0, 1,
       0, 1, 1;
  c << 1, 1, 0,
       0, 1, 1;
  job.put("b", b);
  job.put("c", c);
  job.run("a = MAC(b, c)");
  MatrixXd expect(3, 3);
  // columns b: e1, e2, (1,1); c: e1, (1,1), e2.
  expect << 1, 0.5, 0,
            0, 0.5, 1,
            0.5, 1, 0.5;
  EXPECT_LT((job.get("a").re - expect).norm(), 1e-15);
  job.run("m = MAC(b{col=(1,3)}, c{col=(2 to 3)})");
  MatrixXd sel(2, 2);
  sel << 0.5, 0, 1, 0.5;
  EXPECT_LT((job.get("m").re - sel).norm(), 1e-15);
  // Complex modes: MAC of a vector with itself times a complex scalar is 1.
  job.run("m2 = MAC(b, (2+3i)*b)");
  EXPECT_NEAR(job.get("m2").re(2, 2), 1.0, 1e-15);
  EXPECT_FALSE(job.get("m2").complex);
}

TEST(AlgeExpression, ElementAccess) {
  Job job;
  MatrixXd b(2, 2);
  b << 1, 2, 3, 4;
  job.put("b", b);
  EXPECT_EQ(job.run("e = b[2,1]").scalar.v, Complex(3, 0));
  EXPECT_EQ(job.run("e = (b*b)[1,2]").scalar.v, Complex(10, 0));
  Fault f = faultOf(job, "e = b[3,1]");
  EXPECT_NE(f.message.find("row 3 is outside"), std::string::npos) << f.message;
}

TEST(AlgeExpression, ErrorsCarryTheColumn) {
  Job job;
  job.put("A", MatrixXd::Ones(2, 3));
  job.put("B", MatrixXd::Ones(2, 2));
  job.put("AEKHH", MatrixXd::Ones(2, 2));
  job.put("S", MatrixXd::Ones(3, 3));  // singular (rank 1)

  // The deck line is "alge { x = A*A }" with the equation at column 8.
  Fault f = faultOf(job, "x = A*A", 8);
  EXPECT_NE(f.message.find("dimension mismatch in '*': left is 2 by 3, right is 2 by 3"), std::string::npos) << f.message;
  EXPECT_EQ(f.column, 8 + 5);  // the '*'

  f = faultOf(job, "x = A + B", 1);
  EXPECT_NE(f.message.find("dimension mismatch in '+'"), std::string::npos) << f.message;
  EXPECT_EQ(f.column, 7);

  f = faultOf(job, "x = 2*S(-1)", 1);
  EXPECT_NE(f.message.find("singular"), std::string::npos) << f.message;
  EXPECT_EQ(f.column, 8);  // the '(' of (-1)

  f = faultOf(job, "x = 3*AEKH", 1);
  EXPECT_NE(f.message.find("no matrix 'AEKH'"), std::string::npos) << f.message;
  EXPECT_NE(f.message.find("did you mean 'AEKHH'?"), std::string::npos) << f.message;
  EXPECT_EQ(f.column, 7);

  f = faultOf(job, "x = (A + B", 1);
  EXPECT_NE(f.message.find("expected ')'"), std::string::npos) << f.message;

  f = faultOf(job, "x = B/B", 1);  // B is 2x2
  EXPECT_NE(f.message.find("division by a matrix"), std::string::npos) << f.message;
  EXPECT_EQ(f.column, 6);

  f = faultOf(job, "x = B{row=1} + B", 1);
  EXPECT_NE(f.message.find("applies only to scaling"), std::string::npos) << f.message;

  f = faultOf(job, "x = 2*B{row=5}", 1);
  EXPECT_NE(f.message.find("row 5 is outside the 2 by 2 matrix"), std::string::npos) << f.message;
  EXPECT_EQ(f.column, 7);

  f = faultOf(job, "x = 2 + B", 1);
  EXPECT_NE(f.message.find("cannot add a scalar"), std::string::npos) << f.message;

  f = faultOf(job, "x = B(q)", 1);
  EXPECT_NE(f.message.find("expected an operator before '('"), std::string::npos) << f.message;
  EXPECT_EQ(f.column, 6);

  f = faultOf(job, "x = @Q", 1);
  EXPECT_NE(f.message.find("unknown constant '@Q'"), std::string::npos) << f.message;

  f = faultOf(job, "x = B,C", 1);
  EXPECT_NE(f.message.find("quote"), std::string::npos) << f.message;

  f = faultOf(job, "x B", 1);
  EXPECT_NE(f.message.find("expected an equation"), std::string::npos) << f.message;

  f = faultOf(job, "x = 1/0", 1);
  EXPECT_NE(f.message.find("division by zero"), std::string::npos) << f.message;

  f = faultOf(job, "x = sqrt(B)", 1);
  EXPECT_NE(f.message.find("takes scalars"), std::string::npos) << f.message;
}

TEST(AlgeExpression, QuotedIdsAndBraceAttributes) {
  Job job;
  job.put("genforce,rfr=0", MatrixXd::Ones(2, 2));
  job.run("gf = 2*\"genforce,rfr=0\"");
  EXPECT_EQ(job.get("gf").re(1, 1), 2.0);
  // A wholly quoted right side that is just an id.
  job.run("g2 = \"genforce,rfr=0\"");
  EXPECT_EQ(job.get("g2").re(0, 0), 1.0);
  // Extra attributes in braces narrow the id.
  job.run("g3 = 3*genforce{rfr=0}");
  EXPECT_EQ(job.get("g3").re(0, 0), 3.0);
}

TEST(AlgeExpression, IntLists) {
  alge::Equation eq;
  EXPECT_EQ(alge::parseIntList("(3 to 10 by 2)", eq, 0), (std::vector<int64_t>{3, 5, 7, 9}));
  EXPECT_EQ(alge::parseIntList("(1, 3 to 6)", eq, 0), (std::vector<int64_t>{1, 3, 4, 5, 6}));
  EXPECT_EQ(alge::parseIntList("4", eq, 0), (std::vector<int64_t>{4}));
  EXPECT_EQ(alge::parseIntList("(10 to 4 by -3)", eq, 0), (std::vector<int64_t>{10, 7, 4}));
  EXPECT_THROW(alge::parseIntList("(1 to 4 by 0)", eq, 0), flaps::Error);
  EXPECT_THROW(alge::parseIntList("(1, x)", eq, 0), flaps::Error);
}
