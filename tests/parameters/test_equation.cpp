// The equation language (manual 5.4): literals of 2.4, operators, functions,
// constants, ax:: functions (appendix G), derivative references, matrix
// elements and gc through the context, errors with columns, and AD gradients
// of user equations against central finite differences.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "flaps/parameters/constants.h"
#include "flaps/parameters/definition.h"
#include "flaps/parameters/equation.h"

using namespace flaps::parameters;

namespace {

// Parameters x, y, z, w are the actives 0..3; anything else is an error.
struct Ctx : EquationContext {
  std::map<std::string, cplx> vals{{"x", 0.7}, {"y", 2.5}, {"z", -1.3}, {"w", cplx(0.4, 0.9)}};
  std::map<std::string, int> index{{"x", 0}, {"y", 1}, {"z", 2}, {"w", 3}};
  Ad parameter(const std::string& n) override {
    auto it = vals.find(n);
    if (it == vals.end()) throw flaps::Error("undefined parameter " + n);
    return Ad::variable(it->second, index[n], 4);
  }
  Ad matrixElement(const std::string& mid, int r, int c) override {
    return Ad(double(mid.size()) * 100.0 + r * 10.0 + c);
  }
  Ad gc(GcKind k, int i) override { return Ad(cplx(static_cast<int>(k) + 1.0, i)); }
  Ad matrixTimesGc(const std::string& mid, GcKind k) override {
    return Ad(double(mid.size()) + 0.5 * static_cast<int>(k));
  }
  Ad currentElement() override { return Ad(42.0); }
};

cplx eval(const std::string& s) {
  Ctx c;
  return Equation::parse(s).evaluate(c).value();
}

void expectNear(cplx a, cplx b, double tol = 1e-14) {
  EXPECT_LE(std::abs(a - b), tol * std::max(1.0, std::abs(b))) << a << " vs " << b;
}

}  // namespace

TEST(Equation, NumbersOfSection24) {
  for (const char* s : {"314", "314.0", "0.0314e+4", "31400.00D-2", ".314E+3", "31400.00d-2"})
    expectNear(eval(s), 314.0);
  expectNear(eval("(3.14+i6.28)"), cplx(3.14, 6.28));
  expectNear(eval("(0.0314e+2 + i.628d+1)"), cplx(3.14, 6.28));
  expectNear(eval("(314D-2 + 0.628e+1i)"), cplx(3.14, 6.28));
  expectNear(eval("(1-j2)"), cplx(1, -2));
  expectNear(eval("(1 - 2j)"), cplx(1, -2));
  expectNear(eval("(-1.5+2.5i)"), cplx(-1.5, 2.5));
  std::complex<double> v;
  EXPECT_TRUE(parseScalar(" -2.5e-3 ", v));
  EXPECT_EQ(v, cplx(-2.5e-3));
  EXPECT_FALSE(parseScalar("2.5x", v));
  EXPECT_FALSE(parseScalar("", v));
}

TEST(Equation, OperatorsAndPrecedence) {
  expectNear(eval("1+2*3"), 7.0);
  expectNear(eval("(1+2)*3"), 9.0);
  expectNear(eval("8/4/2"), 1.0);
  expectNear(eval("8-4-2"), 2.0);
  expectNear(eval("-2*-3"), 6.0);
  expectNear(eval("- (2+3)"), -5.0);
  expectNear(eval("2*x+y/z"), 2 * 0.7 + 2.5 / -1.3);
  expectNear(eval("w*w"), cplx(0.4, 0.9) * cplx(0.4, 0.9));
}

TEST(Equation, ConstantsAndFunctions) {
  expectNear(eval("G*sin(PI/2)"), kGravity);  // the 5.4.1 example
  expectNear(eval("HZPRS*2*PI"), 1.0);
  expectNear(eval("RSRPM*60/(2*PI)"), 1.0);
  expectNear(eval("KPIPS"), 0.0493736500, 1e-9);
  expectNear(eval("DPR*RPD"), 1.0);
  expectNear(eval("abs(-3)+acos(0.5)+asin(0.5)+atan(1)"), 3 + std::acos(0.5) + std::asin(0.5) + std::atan(1.0));
  expectNear(eval("cos(1)*exp(2)/log(3)"), std::cos(1.0) * std::exp(2.0) / std::log(3.0));
  expectNear(eval("log10(1000)"), 3.0);
  expectNear(eval("max(2,5)+min(2,5)"), 7.0);
  expectNear(eval("pow(2,10)"), 1024.0);
  expectNear(eval("sign(-4)+sign(4)"), 0.0);
  expectNear(eval("sqrt(16)*tan(0.3)*tanh(0.2)"), 4 * std::tan(0.3) * std::tanh(0.2));
  expectNear(eval("sqrt(-4)"), cplx(0, 2));
  expectNear(eval("abs((3+i4))"), 5.0);
}

TEST(Equation, DescribingFunctionsOfAppendixG) {
  const double pi = kPi;
  // G.6 in the manual's own form, pi - 2 asin(r) - sin(2 asin(r)), with r = d/x0.
  for (double x0 : {0.15, 0.3, 1.0, 5.0}) {
    const double r = 0.1 / x0;
    const double g6 = (pi - 2 * std::asin(r) - std::sin(2 * std::asin(r))) / pi;
    expectNear(eval("ax::gapdf(0.1," + std::to_string(x0) + ")"), g6, 1e-12);
    expectNear(eval("gapdf(0.1,-" + std::to_string(x0) + ")"), g6, 1e-12);
    const double g8 = 0.5 + (std::asin(r) + r * std::sqrt(1 - r * r)) / pi;
    expectNear(eval("ax::ffwpdf(0.1," + std::to_string(x0) + ")"), g8, 1e-12);
    expectNear(eval("ax::ffnasdf(0.1," + std::to_string(x0) + ")"), 1.0 - g8, 1e-12);
  }
  expectNear(eval("ax::gapdf(0.1,0.05)"), 0.0);
  expectNear(eval("ax::ffwpdf(0.2,0.1)"), 1.0);
  expectNear(eval("ax::ffwpdf(-0.2,0.1)"), 0.0);
  expectNear(eval("ax::ffnasdf(0.2,0.1)"), 0.0);
  // The exact freeplay of 6.3.3.
  expectNear(eval("ax::gap(0.1,0.5)"), 0.4 / 0.5);
  expectNear(eval("gap(0.1,-0.5)"), 0.4 / 0.5);
  expectNear(eval("ax::gap(0.1,0.05)"), 0.0);
}

TEST(Equation, MatrixElementsGcAndTheCurrentElement) {
  expectNear(eval("\"gaf\"[3,5]"), 300 + 35);
  expectNear(eval("gaf[65,65]*2"), 2 * (300 + 650 + 65));
  expectNear(eval("\"AEMHH,MASSID=OEW\" [6,6]"), 1600 + 66);
  expectNear(eval("'k,x=1'[1,2]"), 500 + 12);
  expectNear(eval("gc[33]"), cplx(1, 33));
  expectNear(eval("gcdot[2]+gcdotdot[1]"), cplx(2, 2) + cplx(3, 1));
  expectNear(eval("n7tz*gcdot"), 4 + 0.5);
  expectNear(eval("x*n7tz*gcdotdot"), 0.7 * (4 + 1.0));
  expectNear(eval("\"n7tz\"*gc"), 4.0);
  expectNear(eval("[]*ax::gap(0.1,0.5)"), 42 * 0.8);
  const Equation e = Equation::parse("x*n7tz*gc + gaf[1,1]");
  EXPECT_EQ(e.refs().parameters, std::vector<std::string>{"x"});
  EXPECT_TRUE(e.refs().matrices);
  EXPECT_TRUE(e.refs().gc);
}

TEST(Equation, DefaultContextSaysWhatIsMissing) {
  struct Bare : EquationContext {
    Ad parameter(const std::string&) override { return Ad(1.0); }
  } bare;
  try {
    Equation::parse("gc[3]").evaluate(bare);
    FAIL();
  } catch (const flaps::Error& e) {
    EXPECT_NE(std::string(e.what()).find("gc[3]"), std::string::npos);
  }
  EXPECT_THROW(Equation::parse("gaf[1,1]").evaluate(bare), flaps::Error);
  EXPECT_THROW(Equation::parse("d(growth)/d(vtas)").evaluate(bare), flaps::Error);
}

TEST(Equation, DerivativeReference) {
  const Equation e = Equation::parse("d(growth)/d(vtas)");
  EXPECT_EQ(e.refs().derivatives, std::vector<std::string>{"growth/vtas"});
  EXPECT_TRUE(e.refs().parameters.empty());
}

TEST(Equation, ParseErrorsGiveTheColumn) {
  struct Case {
    const char* text;
    int column;
  };
  const Case cases[] = {{"2*+", 4}, {"sqrt(2", 7}, {"foo(2)", 1}, {"2 $ 3", 3}, {"pow(2)", 1},
                        {"gc*2", 1}, {"\"mid\"[1]", 8}, {"ax::bad(1,2)", 1}, {"", 1},
                        {"d(a)/b", 6}, {"(1+2))", 6}};
  for (const auto& c : cases) {
    try {
      Equation::parse(c.text);
      ADD_FAILURE() << "no error for " << c.text;
    } catch (const flaps::Error& e) {
      EXPECT_EQ(e.where().column, c.column) << c.text << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find("column " + std::to_string(c.column)), std::string::npos) << e.what();
    }
  }
  // With a location, the column is relative to the deck line.
  flaps::SourceLoc at{"deck.ax", 12, 20, "", ""};
  try {
    Equation::parse("\"1 + * 2\"", at);
    FAIL();
  } catch (const flaps::Error& e) {
    EXPECT_EQ(e.where().line, 12);
    EXPECT_EQ(e.where().column, 20 + 5);  // the '*' is the 6th character of the quoted text
  }
  try {
    Equation::parse("sqrtt(2)");
    FAIL();
  } catch (const flaps::Error& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean sqrt"), std::string::npos) << e.what();
  }
}

TEST(Equation, GradientsOfUserEquationsAgainstFiniteDifferences) {
  const char* eqs[] = {
      "x*y - z/x",
      "sqrt(5.65e-5*y)/(pow(x,0.02)*17.34)",  // the dp example of 5.4.8
      "exp(2*PI)*x*DPR",
      "378*y*y",
      "pow(1.0 + 0.2*x*x, 3.5)",  // pratio of 5.6
      "(x/HZPRS)*2/(y/KPIPS)",
      "abs(z)+sign(z)*atan(x)+tanh(y)",
      "max(x,y)*min(x,z)+log10(y)+log(x)",
      "acos(x/2)+asin(x/3)+cos(y)*sin(z)+tan(x)",
      "w*w*x + (1+i2)*w/y",
      "abs(w)*x",
      "ax::gapdf(0.1, y) + ax::gap(0.1, x) + ax::ffwpdf(0.3, y) + ax::ffnasdf(0.2, y*x)",
      "[]*((PI - 2*asin(x/y) - sin(2*asin(x/y)))/PI)",
  };
  for (const char* text : eqs) {
    const Equation e = Equation::parse(text);
    Ctx c;
    const Ad r = e.evaluate(c);
    for (const auto& [n, j] : c.index) {
      const double h = 1e-6;
      Ctx cp, cm;
      cp.vals[n] += h;
      cm.vals[n] -= h;
      const cplx fd = (e.evaluate(cp).value() - e.evaluate(cm).value()) / (2 * h);
      EXPECT_LE(std::abs(r.d(j) - fd), 1e-6 * std::max(1.0, std::abs(fd)))
          << text << " d/d" << n << ": ad " << r.d(j) << " fd " << fd;
    }
  }
}

TEST(Equation, BadInputOnlyEverGivesFlapsErrors) {
  // Mutations of valid equations and definitions: each either parses or throws
  // flaps::Error (anything else, a crash or a hang fails the test).
  const std::vector<std::string> seeds = {
      "sqrt(5.65e-5*vcas)/(pow(mach,0.02)*17.34)", "\"AEMHH,MASSID=OEW\" [6,6]*d(growth)/d(vtas)",
      "(3.14+i6.28)*ax::gapdf(gap,gc33)-n7tz*gcdot", "[]*gap(fp,gc[33])"};
  unsigned seed = 12345;
  auto rnd = [&] { return seed = seed * 1103515245u + 12345u, (seed >> 16) & 0x7fff; };
  const std::string alphabet = "()[]<>,:=+-*/\"'ijdDeE.0123456789 axgc";
  int parsed = 0, errors = 0;
  for (const auto& s0 : seeds)
    for (int k = 0; k < 2000; ++k) {
      std::string s = s0;
      for (int m = 0, n = 1 + rnd() % 4; m < n; ++m) {
        const std::size_t at = rnd() % (s.size() + 1);
        switch (rnd() % 3) {
          case 0: s.insert(at, 1, alphabet[rnd() % alphabet.size()]); break;
          case 1: if (at < s.size()) s.erase(at, 1); break;
          default: if (at < s.size()) s[at] = alphabet[rnd() % alphabet.size()]; break;
        }
      }
      try {
        Equation::parse(s);
        ++parsed;
      } catch (const flaps::Error&) {
        ++errors;
      }
      try {
        parseParameterDefinition("x(d)[0:1]<KPIPS> = " + s, {});
      } catch (const flaps::Error&) {
      }
    }
  EXPECT_GT(parsed, 0);
  EXPECT_GT(errors, 0);
  EXPECT_THROW(Equation::parse(std::string(100000, '(') + "1"), flaps::Error);
  EXPECT_THROW(parseParameterDefinition("x = (1 to 1e308 by 1e-308)", {}), flaps::Error);
}
