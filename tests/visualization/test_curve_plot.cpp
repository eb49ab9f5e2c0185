// Solution curves as plots: cut legends, fixed-value titles, legend visibility,
// and the V-g/V-f figure of two panels over one x axis.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "flaps/visualization/curve_plot.h"
#include "flaps/visualization/image.h"

using namespace flaps::visualization;
using flaps::formats::EsaCurve;
using flaps::formats::EsaParameter;

namespace {

// A stab-like curve: vtas rising, growth and freq varying, alt and rho fixed per cut.
EsaCurve curve(int mode, int cut, double alt, double sdamp = 0.03) {
  EsaCurve c;
  c.runid = "mode_" + std::to_string(mode);
  c.mode = mode;
  c.cut = cut;
  c.params = {{"alt", "Altitude", "ft"},     {"rho", "Std Atm Density", "sl/ft^3"},
              {"vtas", "Velocity (TAS)", "knots"}, {"growth", "Growth Rate", ""},
              {"freq", "Frequency", "Hz"},    {"sdamp", "Structural Damping", ""},
              {"spin", "Rotation Rate", "rad/sec"}, {"rfi", "Reduced Frequency", ""}};
  const int n = 11;
  c.values.resize(n, 8);
  for (int i = 0; i < n; ++i) {
    const double v = 50.0 * i;
    c.values.row(i) << alt, 0.0023769 * std::exp(-alt / 30000), v, -0.1 + 0.001 * mode * v, 2.0 * mode + 0.001 * v,
        sdamp, 0.0, 0.1 / (1 + i);
  }
  c.target.assign(n, false);
  return c;
}

std::vector<EsaCurve> twoAltitudes() {
  return {curve(1, 1, 0), curve(2, 1, 0), curve(1, 2, 10000), curve(2, 2, 10000)};
}

}  // namespace

TEST(CurvePlot, CutParametersAreThoseConstantAlongCurvesAndDifferentBetweenThem) {
  // rho differs between the cuts too, but follows from alt: alt alone names the cut.
  EXPECT_EQ(cutParameters(twoAltitudes()), std::vector<std::string>{"alt"});
  // One cut: nothing tells curves apart but the mode.
  EXPECT_TRUE(cutParameters({curve(1, 0, 0), curve(2, 0, 0)}).empty());
  // Without alt, a differing rho is the cut.
  auto a = curve(1, 1, 0), b = curve(1, 2, 10000);
  for (auto* c : {&a, &b}) {
    c->params.erase(c->params.begin());
    Eigen::MatrixXd v = c->values.rightCols(7);
    c->values = v;
  }
  EXPECT_EQ(cutParameters({a, b}), std::vector<std::string>{"rho"});
}

TEST(CurvePlot, LegendNamesTheCutByItsValues) {
  const auto curves = twoAltitudes();
  const auto cuts = cutParameters(curves);
  EXPECT_EQ(curveLabel(curves[3], cuts), "mode 2, alt 10000 ft");
  EXPECT_EQ(curveLabel(curves[0], cuts), "mode 1, alt 0 ft");
  // No cut parameters known: the cut number, as before.
  EXPECT_EQ(curveLabel(curves[3], {}), "mode 2 cut 2");
}

TEST(CurvePlot, TitleListsTheValuesHeldFixed) {
  // alt and sdamp are fixed; rho follows from alt; spin = 0 and rfi varies.
  EXPECT_EQ(fixedValues({curve(1, 0, 0), curve(2, 0, 0)}), "alt 0 ft, sdamp 0.03");
  // alt differs between the cuts: only sdamp is fixed over the solution.
  EXPECT_EQ(fixedValues(twoAltitudes()), "sdamp 0.03");
  EXPECT_EQ(fixedValues({curve(1, 0, 0, 0.0)}), "alt 0 ft");
}

TEST(CurvePlot, DampingAxesSayWhichDampingAndItsUnit) {
  EXPECT_EQ(axisLabel({"growth", "Growth Rate", ""}), "Growth Rate, 2 sigma/omega (nondimensional)");
  EXPECT_EQ(axisLabel({"sdamp", "Structural Damping", ""}), "Structural Damping, g (nondimensional)");
  EXPECT_EQ(axisLabel({"vtas", "Velocity (TAS)", "knots"}), "Velocity (TAS) (knots)");
}

TEST(CurvePlot, LegendDropsCurvesOutsideTheRange) {
  Plot p;
  p.y.min = -1;
  p.y.max = 1;
  p.x.min = 0;
  p.x.max = 10;
  Series in, out, crossing;
  in.label = "in";
  out.label = "out";
  crossing.label = "crossing";
  for (int i = 0; i <= 10; ++i) {
    in.x.push_back(i);
    in.y.push_back(0.5);
    out.x.push_back(i);
    out.y.push_back(5 + i);
  }
  // Both points outside the box, the segment between them through it.
  crossing.x = {5, 5.5};
  crossing.y = {-10, 10};
  p.series = {in, out, crossing};
  const Frame f = layout(p);
  EXPECT_TRUE(visibleIn(p.series[0], f));
  EXPECT_FALSE(visibleIn(p.series[1], f));
  EXPECT_TRUE(visibleIn(p.series[2], f));
}

TEST(CurvePlot, DefaultFigureIsTheVgVfPairWithStylesPerCut) {
  const Figure fig = curveFigure({{"pk", twoAltitudes()}}, CurvePlotRequest{});
  ASSERT_EQ(fig.panels.size(), 2u);
  EXPECT_EQ(fig.panels[0].y.label, "Growth Rate, 2 sigma/omega (nondimensional)");
  EXPECT_EQ(fig.panels[1].y.label, "Frequency (Hz)");
  EXPECT_EQ(fig.x.label, "Velocity (TAS) (knots)");
  EXPECT_EQ(fig.title, "pk: sdamp 0.03");
  const auto& s = fig.panels[0].series;
  ASSERT_EQ(s.size(), 4u);
  EXPECT_EQ(s[3].label, "mode 2, alt 10000 ft");
  // Colour by mode, line style and marker by cut.
  ASSERT_TRUE(s[0].color && s[2].color && s[1].color);
  EXPECT_EQ(s[0].color->r, s[2].color->r);
  EXPECT_NE(s[0].color->r + s[0].color->g, s[1].color->r + s[1].color->g);
  EXPECT_EQ(s[0].dash, s[1].dash);
  EXPECT_NE(s[0].dash, s[2].dash);
  EXPECT_NE(s[0].marker, s[2].marker);
}

TEST(CurvePlot, NamedParametersAndMissingOnesNameTheSet) {
  CurvePlotRequest r;
  r.x = "vtas";
  r.y = {"freq"};
  const Figure one = curveFigure({{"pk", twoAltitudes()}}, r);
  EXPECT_EQ(one.panels.size(), 1u);
  r.y = {"flutter"};
  try {
    curveFigure({{"pk", twoAltitudes()}}, r);
    FAIL() << "no error";
  } catch (const flaps::Error& e) {
    EXPECT_NE(std::string(e.what()).find("pk has no parameter 'flutter'"), std::string::npos) << e.what();
  }
}

TEST(CurvePlot, PanelsShareTheXAxisAndAlign) {
  const Figure fig = curveFigure({{"pk", twoAltitudes()}}, CurvePlotRequest{});
  const auto frames = layoutFigure(fig);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].left, frames[1].left);
  EXPECT_EQ(frames[0].width, frames[1].width);
  EXPECT_EQ(frames[0].xt.lo, frames[1].xt.lo);
  EXPECT_EQ(frames[0].xt.hi, frames[1].xt.hi);
  EXPECT_GT(frames[1].top, frames[0].top + frames[0].height);
  // Drawn: each band holds the colour of mode 2's curves.
  const std::string png = ::testing::TempDir() + "vgvf.png";
  writeFigure(fig, png);
  const Image img = readPng(png);
  EXPECT_EQ(img.width, fig.width);
  EXPECT_EQ(img.height, fig.height);
  const Rgb c = *fig.panels[0].series[1].color;
  auto count = [&](int y0, int y1) {
    int n = 0;
    for (int y = y0; y < y1; ++y)
      for (int x = 0; x < img.width; ++x) {
        const uint8_t* p = img.at(x, y);
        n += std::abs(p[0] - 255 * c.r) < 20 && std::abs(p[1] - 255 * c.g) < 20 && std::abs(p[2] - 255 * c.b) < 20;
      }
    return n;
  };
  EXPECT_GT(count(0, img.height / 2), 50);
  EXPECT_GT(count(img.height / 2, img.height), 50);
  std::remove(png.c_str());
  EXPECT_THROW(writeFigure(fig, ::testing::TempDir() + "vgvf.html"), flaps::Error);
}
