// Parameter definitions (manual 5.1, 5.2, 5.8): every example parses and prints
// back in the standard presentation format.
#include <gtest/gtest.h>

#include <cmath>

#include "flaps/parameters/constants.h"
#include "flaps/parameters/definition.h"
#include "flaps/parameters/table.h"

using namespace flaps::parameters;
using Rhs = ParameterDefinition::Rhs;

namespace {
ParameterDefinition parse(const std::string& s) { return parseParameterDefinition(s, {}); }
}  // namespace

TEST(Definition, FullForm) {
  const auto d = parse("freq(Frequency)[.01:50]<HZPRS> = 0");
  EXPECT_EQ(d.name, "freq");
  EXPECT_EQ(*d.description, "Frequency");
  EXPECT_EQ(*d.min, 0.01);
  EXPECT_EQ(*d.max, 50.0);
  ASSERT_TRUE(d.conversion);
  EXPECT_EQ(d.conversion->form, Conversion::Form::Constant);
  EXPECT_DOUBLE_EQ(d.conversion->factor, 1.0 / (2 * kPi));
  EXPECT_EQ(d.conversion->external, "Hz");
  EXPECT_EQ(d.conversion->internal, "rad/sec");
  EXPECT_EQ(d.rhs, Rhs::Value);
  EXPECT_EQ(d.values[0], cplx(0.0));
}

TEST(Definition, ConversionsOfSection52) {
  auto c = *parse("x<144 psf/psi>").conversion;
  EXPECT_EQ(c.factor, 144.0);
  EXPECT_EQ(c.external, "psf");
  EXPECT_EQ(c.internal, "psi");
  c = *parse("x<0.159154943 Hz/(rad/sec)>").conversion;
  EXPECT_EQ(c.factor, 0.159154943);
  EXPECT_EQ(c.external, "Hz");
  EXPECT_EQ(c.internal, "rad/sec");
  c = *parse("x<20736 (sl/ft^3)/(lbf-sec^2/in^4)>").conversion;
  EXPECT_EQ(c.factor, 20736.0);
  EXPECT_EQ(c.external, "sl/ft^3");
  EXPECT_EQ(c.internal, "lbf-sec^2/in^4");
  c = *parse("vtas(VelTAS)[0:3e+6]<152.727272 (furlong/fortnight)/(in/sec)>").conversion;
  EXPECT_EQ(c.factor, 152.727272);
  EXPECT_EQ(c.external, "furlong/fortnight");
  c = *parse("alt<ft>").conversion;
  EXPECT_EQ(c.form, Conversion::Form::UnitsOnly);
  EXPECT_EQ(c.factor, 1.0);
  EXPECT_EQ(c.internal, "ft");
  c = *parse("spin<rad/sec>").conversion;
  EXPECT_EQ(c.form, Conversion::Form::UnitsOnly);
  EXPECT_EQ(c.external, "rad/sec");
  EXPECT_EQ(c.internal, "rad/sec");
  c = *parse("x<0.0254,in,m>").conversion;
  EXPECT_EQ(c.factor, 0.0254);
  EXPECT_EQ(c.external, "in");
  EXPECT_EQ(c.internal, "m");
  c = *parse("v<KPIPS>").conversion;
  EXPECT_NEAR(c.factor, 0.0493736500, 1e-10);  // eq. 2.1
  EXPECT_EQ(c.external, "knots");
  c = *parse("v<KPIPS kt/(in/s)>").conversion;
  EXPECT_EQ(c.form, Conversion::Form::Constant);
  EXPECT_EQ(c.external, "kt");
  EXPECT_EQ(c.internal, "in/s");
  EXPECT_EQ(c.presentation(), "KPIPS kt/(in/s)");
  c = *parse("n7acc <.259007e-2 g/(in/s**2)>").conversion;
  EXPECT_EQ(c.factor, 0.259007e-2);
  EXPECT_EQ(c.external, "g");
  EXPECT_EQ(c.internal, "in/s**2");
  // Every constant brings its default units.
  for (const auto& k : constants()) {
    const auto cc = *parse("x<" + k.name + ">").conversion;
    EXPECT_EQ(cc.factor, k.value);
    EXPECT_EQ(cc.external, k.external);
    EXPECT_EQ(cc.presentation(), k.name);
  }
}

TEST(Definition, ExamplesOfSection58) {
  auto d = parse("rfi(My Reduced Freq)=\"(freq/HZPRS)*2/(vtas/KPIPS)\"");
  EXPECT_EQ(*d.description, "My Reduced Freq");
  EXPECT_EQ(d.rhs, Rhs::Equation);
  EXPECT_EQ(d.equation.text(), "(freq/HZPRS)*2/(vtas/KPIPS)");
  d = parse("dpress = (2,3,4.1)");
  EXPECT_EQ(d.rhs, Rhs::Values);
  EXPECT_EQ(d.values, (std::vector<cplx>{2.0, 3.0, 4.1}));
  d = parse("dpress<6894.75 ( N/m^2 )/psi>=(2,3,4.1)");
  EXPECT_EQ(d.conversion->factor, 6894.75);
  EXPECT_EQ(d.conversion->external, "N/m^2");
  EXPECT_EQ(d.conversion->internal, "psi");
  EXPECT_EQ(d.values.size(), 3u);
  d = parse("Ail(Aileron Freq) [0:10]<HZPRS> = 12345");
  EXPECT_EQ(d.name, "Ail");
  EXPECT_EQ(d.values[0], cplx(12345.0));
  d = parse("fuel(Percent Fuel) [0:100]");
  EXPECT_EQ(d.rhs, Rhs::None);
  EXPECT_EQ(*d.max, 100.0);
  d = parse("gain = 1.3E-2");
  EXPECT_EQ(d.values[0], cplx(0.013));
  d = parse("s = (3.14 + i6.28)");
  EXPECT_EQ(d.rhs, Rhs::Value);
  EXPECT_EQ(d.values[0], cplx(3.14, 6.28));
  d = parse("n7acc <.259007e-2 g/(in/s**2)> = -.2d-3");
  EXPECT_EQ(d.values[0], cplx(-0.2e-3));
  d = parse("dpress = rho*pow(vtas,2)/2");
  EXPECT_EQ(d.rhs, Rhs::Equation);
  EXPECT_EQ(d.equation.refs().parameters, (std::vector<std::string>{"rho", "vtas"}));
  d = parse("gain = (1,2,3,4)");
  EXPECT_EQ(d.values.size(), 4u);
  d = parse("sigma(Real(Char. Exp)) = 0");
  EXPECT_EQ(*d.description, "Real(Char. Exp)");
  d = parse("vcas(Velocity (CAS))[0:1000]<KPIPS> = 0");
  EXPECT_EQ(*d.description, "Velocity (CAS)");
  d = parse("gc33[0.02:2]");
  EXPECT_EQ(*d.min, 0.02);
  d = parse("x[:5]");
  EXPECT_FALSE(d.min);
  EXPECT_EQ(*d.max, 5.0);
  d = parse("alt=(0 to 50000 by 5000)");
  ASSERT_EQ(d.values.size(), 11u);
  EXPECT_EQ(d.values[10], cplx(50000.0));
  d = parse("pratio(Press Ratio) = \"pow(1.0 + 0.2*mach*mach, 3.5)\"");
  EXPECT_EQ(d.equation.refs().parameters, std::vector<std::string>{"mach"});
  d = parse("dg = d(growth)/d(vtas)");
  EXPECT_EQ(d.equation.refs().derivatives, std::vector<std::string>{"growth/vtas"});
  d = parse("el = \"AEMHH,MASSID=OEW\" [6,6]");
  EXPECT_TRUE(d.equation.refs().matrices);
}

TEST(Definition, PresentationRoundTrip) {
  // Each printed line parses back to the same definition (standard, 5.8 and 5.2 examples).
  ParameterTable t;
  for (const char* s : {"rfi(My Reduced Freq)=\"(freq/HZPRS)*2/(vtas/KPIPS)\"", "dpress<6894.75 ( N/m^2 )/psi>=(2,3,4.1)",
                        "Ail(Aileron Freq) [0:10]<HZPRS> = 12345", "fuel(Percent Fuel) [0:100]", "gain = 1.3E-2",
                        "s = (3.14 + i6.28)", "n7acc <.259007e-2 g/(in/s**2)> = -.2d-3",
                        "vtas(VelTAS)[0:3e+6]<152.727272 (furlong/fortnight)/(in/sec)>", "x[:5]<0.0254,in,m> = 1"})
    t.define(s);
  const std::string pres = t.presentation();
  std::size_t start = 0;
  int lines = 0;
  while (start < pres.size()) {
    const std::size_t nl = pres.find('\n', start);
    const std::string line = pres.substr(start, nl - start);
    start = nl + 1;
    ++lines;
    const auto d = parse(line);
    const Parameter& p = t.get(d.name);
    EXPECT_EQ(d.description.value_or(""), p.description) << line;
    EXPECT_EQ(d.min, p.min) << line;
    EXPECT_EQ(d.max, p.max) << line;
    EXPECT_EQ(d.conversion, p.conversion) << line;
    EXPECT_EQ(p.presentation(), line);
    if (p.state == ParamState::MultiFixed) {
      EXPECT_EQ(d.values, p.values) << line;
    }
    if (p.state == ParamState::Fixed) {
      EXPECT_EQ(d.values[0], p.external()) << line;
    }
    if (!p.equation.empty()) {
      EXPECT_EQ(d.equation.text(), p.equation.text()) << line;
    }
  }
  EXPECT_EQ(lines, static_cast<int>(t.names().size()));
  // The standard listing of 5.5.
  EXPECT_EQ(t.get("alt").presentation(), "alt(Altitude)[-10000:250000]<ft> = 0");
  EXPECT_EQ(t.get("freq").presentation(), "freq(Frequency)[0.01:50]<HZPRS> = 0");
  EXPECT_EQ(t.get("rho").presentation(), "rho(Std Atm Density)[0:1]<20736 (sl/ft^3)/(lbf-sec^2/in^4)> = 0");
  EXPECT_EQ(t.get("temp").presentation(), "temp(Static Temperature)[0:660]<1 (deg K)/(deg K)> = 0");
  EXPECT_EQ(t.get("s").presentation(), "s(Characteristic Exponent) = (3.14+i6.28)");
  EXPECT_EQ(t.get("dpress").presentation(), "dpress(Dynamic Pressure)[0:13000]<6894.75 (N/m^2)/psi> = (2,3,4.1)");
  EXPECT_EQ(t.get("rfi").presentation(), "rfi(My Reduced Freq)[0:100] = \"(freq/HZPRS)*2/(vtas/KPIPS)\"");
  EXPECT_EQ(t.get("x").presentation(), "x[:5]<0.0254 in/m> = 1");
}

TEST(Definition, ErrorsNameTheColumn) {
  struct Case {
    const char* text;
    int column;
  };
  const Case cases[] = {{"", 1},          {"x(unclosed", 2},     {"x[1:2", 2},   {"x[a:2]", 3},
                        {"x[5:2]", 2},    {"x<144 a/b/c>", 3},   {"x<>", 3},     {"x = ", 5},
                        {"x = 2 +", 8},   {"PI = 3", 1},         {"x<0,a,b>", 3}, {"x @", 3},
                        {"x = (1 to 5 by -1)", 5}};
  for (const auto& c : cases) {
    try {
      parse(c.text);
      ADD_FAILURE() << "no error for '" << c.text << "'";
    } catch (const flaps::Error& e) {
      EXPECT_EQ(e.where().column, c.column) << "'" << c.text << "': " << e.what();
    }
  }
  // With the deck location, columns are those of the deck line.
  flaps::SourceLoc at{"deck.ax", 3, 10, "", ""};
  try {
    parseParameterDefinition("gain = 2*sqrt(", at);
    FAIL();
  } catch (const flaps::Error& e) {
    EXPECT_EQ(e.where().file, "deck.ax");
    EXPECT_EQ(e.where().column, 10 + 14);
  }
}
