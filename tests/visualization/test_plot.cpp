// 2D plots: ticks, pixels at known data positions, SVG/PDF content, HTML data.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <variant>

#include "flaps/visualization/image.h"
#include "flaps/visualization/plot.h"

using namespace flaps::visualization;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Distance (0..441) of the pixel nearest in colour to c within a square of half-width r.
double nearestColour(const Image& img, double x, double y, const Rgb& c, int r = 2) {
  double best = 1e9;
  const int cx = static_cast<int>(std::floor(x)), cy = static_cast<int>(std::floor(y));
  for (int j = cy - r; j <= cy + r; ++j)
    for (int i = cx - r; i <= cx + r; ++i) {
      if (i < 0 || j < 0 || i >= img.width || j >= img.height) continue;
      const uint8_t* p = img.at(i, j);
      const double dr = p[0] - 255 * c.r, dg = p[1] - 255 * c.g, db = p[2] - 255 * c.b;
      best = std::min(best, std::sqrt(dr * dr + dg * dg + db * db));
    }
  return best;
}

Plot twoLines() {
  Plot p;
  p.title = "two lines";
  p.x.label = "true airspeed (knots)";
  p.y.label = "growth rate";
  p.markers = false;
  Series a, b;
  a.label = "mode 1";
  b.label = "mode 2 cut 1";
  for (int i = 0; i <= 10; ++i) {
    a.x.push_back(i);
    a.y.push_back(i);
    b.x.push_back(i);
    b.y.push_back(10 - i);
  }
  p.series = {a, b};
  return p;
}

}  // namespace

TEST(Ticks, LinearStepsAreOneTwoFive) {
  Ticks t = linearTicks(0, 97, true);
  EXPECT_EQ(t.lo, 0);
  EXPECT_EQ(t.hi, 100);
  EXPECT_EQ(t.labels, (std::vector<std::string>{"0", "20", "40", "60", "80", "100"}));
  t = linearTicks(-0.013, 0.0271, true);  // raw step 0.0067 -> 0.01
  EXPECT_NEAR(t.lo, -0.02, 1e-15);
  EXPECT_NEAR(t.hi, 0.03, 1e-15);
  EXPECT_EQ(t.labels, (std::vector<std::string>{"-0.02", "-0.01", "0.00", "0.01", "0.02", "0.03"}));
  t = linearTicks(0.1, 0.7, false);  // raw 0.1: ticks 0.1..0.7 without widening
  EXPECT_EQ(t.lo, 0.1);
  EXPECT_EQ(t.labels.front(), "0.1");
  EXPECT_EQ(t.labels.back(), "0.7");
  EXPECT_EQ(t.at.size(), 7u);
  t = linearTicks(5, 5, true);  // a constant gets a range around it
  EXPECT_LT(t.lo, 5);
  EXPECT_GT(t.hi, 5);
}

TEST(Ticks, LabelsAndLogTicks) {
  EXPECT_EQ(tickLabel(0.30000000000000004, 0.1), "0.3");
  EXPECT_EQ(tickLabel(-1e-17, 0.2), "0.0");
  EXPECT_EQ(tickLabel(1.5e6, 5e5), "1.5e6");
  EXPECT_EQ(tickLabel(2e-5, 1e-5), "2e-5");
  EXPECT_EQ(tickLabel(1250, 250), "1250");
  Ticks t = logTicks(3, 4000, true);
  EXPECT_EQ(t.lo, 1);
  EXPECT_EQ(t.hi, 10000);
  EXPECT_EQ(t.labels, (std::vector<std::string>{"1", "10", "100", "1000", "10000"}));
  t = logTicks(0.02, 0.9, true);  // under two decades: 1-2-5 subticks
  EXPECT_EQ(t.labels, (std::vector<std::string>{"0.01", "0.02", "0.05", "0.1", "0.2", "0.5", "1"}));
}

TEST(Plot, PngHasCurvesAtTheirDataPositions) {
  Plot p = twoLines();
  p.x.min = 0;
  p.x.max = 10;
  p.y.min = 0;
  p.y.max = 10;
  const std::string path = ::testing::TempDir() + "/two_lines.png";
  renderPlot(p, path);
  Image img = readPng(path);
  ASSERT_EQ(img.width, p.width);
  ASSERT_EQ(img.height, p.height);
  const Frame f = layout(p);
  // The test maps data to pixels itself, from the plot area alone.
  auto X = [&](double x) { return f.left + x / 10.0 * f.width; };
  auto Y = [&](double y) { return f.top + f.height - y / 10.0 * f.height; };
  const Rgb ca = curveColor(0), cb = curveColor(1);
  for (double x : {0.7, 2.5, 4.2, 6.1, 8.8}) {
    EXPECT_LT(nearestColour(img, X(x), Y(x), ca), 40) << "curve 1 at x=" << x;
    EXPECT_LT(nearestColour(img, X(x), Y(10 - x), cb), 40) << "curve 2 at x=" << x;
    // Away from both lines: background.
    const double yOff = x < 5 ? x + 2.2 : x - 2.2;
    if (std::fabs(yOff - (10 - x)) > 1) {
      EXPECT_GT(nearestColour(img, X(x), Y(yOff), ca, 1), 150);
      EXPECT_GT(nearestColour(img, X(x), Y(yOff), cb, 1), 150);
    }
  }
  // Each colour also appears in the legend, to the right of the plot area.
  bool legendA = false, legendB = false;
  for (int y = static_cast<int>(f.top); y < f.top + 60; ++y)
    for (int x = static_cast<int>(f.left + f.width + 5); x < img.width; ++x) {
      legendA |= nearestColour(img, x, y, ca, 0) < 30;
      legendB |= nearestColour(img, x, y, cb, 0) < 30;
    }
  EXPECT_TRUE(legendA);
  EXPECT_TRUE(legendB);
  // Axis labels and tick labels draw dark text below the plot area.
  int dark = 0;
  for (int y = static_cast<int>(f.top + f.height + 4); y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const uint8_t* q = img.at(x, y);
      dark += q[0] < 80 && q[1] < 80 && q[2] < 80;
    }
  EXPECT_GT(dark, 100);
}

TEST(Plot, LogAxisAndTargetMarker) {
  Plot p;
  p.markers = false;
  Series s;
  s.label = "exp";
  for (int i = 0; i <= 30; ++i) {
    s.x.push_back(i / 10.0);
    s.y.push_back(std::pow(10.0, i / 10.0));  // 1 .. 1000, a straight line on log y
    s.target.push_back(i == 15);
  }
  s.y[5] = -1;  // not drawable on a log axis: pen lifts, no error
  p.series = {s};
  p.y.log = true;
  const std::string path = ::testing::TempDir() + "/logy.png";
  renderPlot(p, path);
  Image img = readPng(path);
  const Frame f = layout(p);
  ASSERT_DOUBLE_EQ(f.yt.lo, 1);
  ASSERT_DOUBLE_EQ(f.yt.hi, 1000);
  ASSERT_DOUBLE_EQ(f.xt.lo, 0);
  ASSERT_DOUBLE_EQ(f.xt.hi, 3);
  auto X = [&](double x) { return f.left + x / 3 * f.width; };
  auto Y = [&](double y) { return f.top + f.height - std::log10(y) / 3 * f.height; };
  const Rgb c = curveColor(0);
  for (double x : {0.25, 1.1, 2.05, 2.8}) EXPECT_LT(nearestColour(img, X(x), Y(std::pow(10, x)), c), 40) << x;
  // The segments next to the bad point are missing: x = 0.45 is between points 4 and 5.
  EXPECT_GT(nearestColour(img, X(0.45), Y(std::pow(10, 0.45)), c, 1), 150);
  // Target at x = 1.5: black outline of the diamond about 6 px above and below.
  const double tx = X(1.5), ty = Y(std::pow(10, 1.5));
  EXPECT_LT(nearestColour(img, tx, ty - 6, {0, 0, 0}, 1), 120);
  EXPECT_LT(nearestColour(img, tx, ty + 6, {0, 0, 0}, 1), 120);
  EXPECT_LT(nearestColour(img, tx + 3, ty, c, 0), 40);  // filled in the curve colour
}

TEST(Plot, VectorFormatsByExtension) {
  Plot p = twoLines();
  const std::string svg = ::testing::TempDir() + "/two_lines.svg";
  const std::string pdf = ::testing::TempDir() + "/two_lines.pdf";
  renderPlot(p, svg);
  renderPlot(p, pdf);
  const std::string s = slurp(svg), d = slurp(pdf);
  EXPECT_NE(s.find("<svg"), std::string::npos);
  // One stroked path per curve with the curve line width.
  size_t n = 0;
  for (size_t k = s.find("stroke-width:1.6"); k != std::string::npos; k = s.find("stroke-width:1.6", k + 1)) ++n;
  EXPECT_EQ(n, 2u);
  // The curve colour of series 1 (0, 0.35, 0.75) as cairo writes it.
  EXPECT_NE(s.find("rgb(0%,35%,75%)"), std::string::npos);
  EXPECT_EQ(d.rfind("%PDF", 0), 0u);
  EXPECT_THROW(renderPlot(p, ::testing::TempDir() + "/x.jpg"), flaps::Error);
  Plot bad = twoLines();
  bad.x.min = 1;  // xmin without xmax
  EXPECT_THROW(renderPlot(bad, ::testing::TempDir() + "/bad.png"), flaps::Error);
  bad.x.max = 0;
  EXPECT_THROW(renderPlot(bad, ::testing::TempDir() + "/bad.png"), flaps::Error);
  bad = twoLines();
  bad.x.log = true;
  bad.x.min = -1;
  bad.x.max = 10;
  EXPECT_THROW(renderPlot(bad, ::testing::TempDir() + "/bad.png"), flaps::Error);
}

// ---------------------------------------------------------------- a small JSON reader
namespace {
struct Json;
using JsonPtr = std::shared_ptr<Json>;
struct Json {
  std::variant<std::nullptr_t, bool, double, std::string, std::vector<JsonPtr>, std::map<std::string, JsonPtr>> v;
  const Json& operator[](const std::string& k) const { return *std::get<5>(v).at(k); }
  const Json& operator[](size_t i) const { return *std::get<4>(v).at(i); }
  size_t size() const { return std::get<4>(v).size(); }
  double num() const { return std::get<2>(v); }
  const std::string& str() const { return std::get<3>(v); }
};
struct JsonParser {
  const std::string& s;
  size_t i = 0;
  void ws() { while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i; }
  void expect(char c) {
    ws();
    if (i >= s.size() || s[i] != c) throw std::runtime_error(std::string("expected ") + c + " at " + std::to_string(i));
    ++i;
  }
  std::string string() {
    expect('"');
    std::string o;
    while (i < s.size() && s[i] != '"') {
      if (s[i] == '\\') {
        ++i;
        if (s[i] == 'u') { o += static_cast<char>(std::stoi(s.substr(i + 1, 4), nullptr, 16)); i += 5; continue; }
        o += s[i] == 'n' ? '\n' : s[i];
        ++i;
        continue;
      }
      o += s[i++];
    }
    expect('"');
    return o;
  }
  JsonPtr value() {
    ws();
    auto j = std::make_shared<Json>();
    if (s[i] == '{') {
      ++i;
      std::map<std::string, JsonPtr> m;
      ws();
      if (s[i] == '}') { ++i; j->v = m; return j; }
      for (;;) {
        std::string k = string();
        expect(':');
        m[k] = value();
        ws();
        if (s[i] == ',') { ++i; continue; }
        expect('}');
        break;
      }
      j->v = m;
    } else if (s[i] == '[') {
      ++i;
      std::vector<JsonPtr> a;
      ws();
      if (s[i] == ']') { ++i; j->v = a; return j; }
      for (;;) {
        a.push_back(value());
        ws();
        if (s[i] == ',') { ++i; continue; }
        expect(']');
        break;
      }
      j->v = a;
    } else if (s[i] == '"') {
      j->v = string();
    } else if (s.compare(i, 4, "null") == 0) {
      i += 4;
      j->v = nullptr;
    } else if (s.compare(i, 4, "true") == 0) {
      i += 4;
      j->v = true;
    } else if (s.compare(i, 5, "false") == 0) {
      i += 5;
      j->v = false;
    } else {
      size_t used = 0;
      j->v = std::stod(s.substr(i, 40), &used);
      i += used;
    }
    return j;
  }
};
}  // namespace

TEST(Plot, HtmlPageCarriesTheData) {
  Plot p = twoLines();
  p.series[0].label = "mode 1 <b>&";  // must not break the page
  p.series[0].columns = {"vtas (knots)", "growth", "freq (Hz)"};
  p.series[0].values.resize(11, 3);
  for (int i = 0; i <= 10; ++i) p.series[0].values.row(i) << i, i, 0.1 * i + 1.0 / 3;
  p.series[1].y[4] = std::nan("");
  p.series[1].target.assign(11, false);
  p.series[1].target[7] = true;
  const std::string path = ::testing::TempDir() + "/two_lines.html";
  renderPlot(p, path);
  const std::string h = slurp(path);
  // Structure: one data element, one script, the canvas, balanced tags.
  const std::string open = "<script type=\"application/json\" id=\"flaps-data\">";
  const size_t a = h.find(open);
  ASSERT_NE(a, std::string::npos);
  const size_t b = h.find("</script>", a);
  ASSERT_NE(b, std::string::npos);
  EXPECT_NE(h.find("<canvas id=\"plot\""), std::string::npos);
  for (const char* tag : {"html", "head", "body", "script", "title", "style", "canvas", "div"}) {
    size_t o = 0, c = 0;
    const std::string ot = std::string("<") + tag, ct = std::string("</") + tag + ">";
    for (size_t k = h.find(ot); k != std::string::npos; k = h.find(ot, k + 1))
      if (h[k + ot.size()] == '>' || h[k + ot.size()] == ' ') ++o;
    for (size_t k = h.find(ct); k != std::string::npos; k = h.find(ct, k + 1)) ++c;
    EXPECT_EQ(o, c) << tag;
  }
  const std::string json = h.substr(a + open.size(), b - a - open.size());
  EXPECT_EQ(json.find('<'), std::string::npos);
  JsonParser jp{json};
  JsonPtr d = jp.value();
  const Json& S = (*d)["series"];
  ASSERT_EQ(S.size(), 2u);
  EXPECT_EQ(S[0]["label"].str(), "mode 1 <b>&");
  for (size_t i = 0; i <= 10; ++i) {
    EXPECT_EQ(S[0]["x"][i].num(), p.series[0].x[i]);
    EXPECT_EQ(S[0]["values"][i][2].num(), p.series[0].values(static_cast<int>(i), 2));  // exact
  }
  EXPECT_TRUE(std::holds_alternative<std::nullptr_t>(S[1]["y"][4].v));
  ASSERT_EQ(S[1]["target"].size(), 1u);
  EXPECT_EQ(S[1]["target"][0].num(), 7);
  EXPECT_EQ(S[0]["columns"][2].str(), "freq (Hz)");
  EXPECT_EQ((*d)["x"]["label"].str(), "true airspeed (knots)");
  EXPECT_EQ((*d)["y"]["hi"].num(), 10);
}
