// ESA plot files: round trip, selections, and errors on malformed files.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include "flaps/formats/esa.h"

using flaps::formats::EsaCurve;
using flaps::formats::EsaSelection;
using flaps::formats::readEsa;
using flaps::formats::writeEsa;

namespace {

EsaCurve makeCurve(int mode, int cut, int n) {
  EsaCurve c;
  c.runid = "mode_" + std::to_string(mode);
  c.mode = mode;
  c.cut = cut;
  c.params = {{"vtas", "true airspeed", "knots"},
              {"freq", "frequency", "Hz"},
              {"growth", "growth rate \"gamma\"", ""}};
  c.values.resize(n, 3);
  for (int i = 0; i < n; ++i) {
    c.values(i, 0) = 100.0 * i / 3.0;            // not exactly representable in decimal
    c.values(i, 1) = std::sqrt(2.0) * (mode + i);
    c.values(i, 2) = -1e-300 * (i + 1) + 0.1 * i;  // extremes of the exponent range
    c.target.push_back(i == n / 2);
  }
  return c;
}

}  // namespace

TEST(Esa, RoundTripIsBitExact) {
  std::vector<EsaCurve> curves = {makeCurve(1, 0, 5), makeCurve(3, 0, 7), makeCurve(3, 1, 4)};
  curves[1].values(2, 1) = std::numeric_limits<double>::quiet_NaN();
  curves[1].values(3, 1) = -std::numeric_limits<double>::infinity();
  curves[2].values(0, 0) = std::numeric_limits<double>::denorm_min();
  std::stringstream s;
  writeEsa(s, curves);
  auto back = readEsa(s);
  ASSERT_EQ(back.size(), 3u);
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(back[k].runid, curves[k].runid);
    EXPECT_EQ(back[k].mode, curves[k].mode);
    EXPECT_EQ(back[k].cut, curves[k].cut);
    ASSERT_EQ(back[k].params.size(), 3u);
    for (size_t j = 0; j < 3; ++j) {
      EXPECT_EQ(back[k].params[j].name, curves[k].params[j].name);
      EXPECT_EQ(back[k].params[j].description, curves[k].params[j].description);
      EXPECT_EQ(back[k].params[j].units, curves[k].params[j].units);
    }
    ASSERT_EQ(back[k].values.rows(), curves[k].values.rows());
    for (int i = 0; i < curves[k].values.rows(); ++i)
      for (int j = 0; j < 3; ++j) {
        const double a = curves[k].values(i, j), b = back[k].values(i, j);
        if (std::isnan(a)) EXPECT_TRUE(std::isnan(b));
        else EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0) << k << " " << i << " " << j;
      }
    EXPECT_EQ(back[k].target, curves[k].target);
  }
  EXPECT_EQ(back[0].label(), "mode 1");
  EXPECT_EQ(back[2].label(), "mode 3 cut 1");
}

TEST(Esa, LayoutIsReadableText) {
  std::stringstream s;
  writeEsa(s, {makeCurve(2, 0, 3)});
  const std::string t = s.str();
  EXPECT_EQ(t.rfind("esa 1\ncurve mode_2 mode=2\n", 0), 0u) << t;
  EXPECT_NE(t.find("param vtas \"true airspeed\" \"knots\"\n"), std::string::npos);
  EXPECT_NE(t.find("param growth \"growth rate \\\"gamma\\\"\" \"\"\n"), std::string::npos);
  EXPECT_NE(t.find("\npoint 0 "), std::string::npos);
  EXPECT_NE(t.find("\ntarget 33.33333333333333"), std::string::npos);
  EXPECT_NE(t.find("\nend\n"), std::string::npos);
}

TEST(Esa, RunidSelectionByRegex) {
  std::vector<EsaCurve> curves;
  for (int m = 1; m <= 12; ++m) curves.push_back(makeCurve(m, 0, 2));
  std::stringstream s;
  writeEsa(s, curves);
  const std::string text = s.str();
  auto sel = [&](EsaSelection e) {
    std::istringstream in(text);
    std::vector<std::string> ids;
    for (auto& c : readEsa(in, e)) ids.push_back(c.runid);
    return ids;
  };
  // Whole-name match: mode_1 does not select mode_10..mode_12.
  EXPECT_EQ(sel({{"mode_1"}, {}}), (std::vector<std::string>{"mode_1"}));
  EXPECT_EQ(sel({{"mode_1[0-9]"}, {}}), (std::vector<std::string>{"mode_10", "mode_11", "mode_12"}));
  EXPECT_EQ(sel({{"mode_[3-5]", "mode_12"}, {}}),
            (std::vector<std::string>{"mode_3", "mode_4", "mode_5", "mode_12"}));
  EXPECT_EQ(sel({{"flutter"}, {}}).size(), 0u);
  EXPECT_EQ(sel({}).size(), 12u);
}

TEST(Esa, ParamSelectionKeepsColumns) {
  auto c = makeCurve(4, 0, 6);
  std::stringstream s;
  writeEsa(s, {c});
  EsaSelection e;
  e.param = {"growth", "v.*"};
  auto back = readEsa(s, e);
  ASSERT_EQ(back.size(), 1u);
  ASSERT_EQ(back[0].params.size(), 2u);
  EXPECT_EQ(back[0].params[0].name, "vtas");
  EXPECT_EQ(back[0].params[1].name, "growth");
  EXPECT_EQ(back[0].column("freq"), -1);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(back[0].values(i, 0), c.values(i, 0));
    EXPECT_EQ(back[0].values(i, 1), c.values(i, 2));
  }
  // A selection matching no parameter drops the curve.
  std::stringstream s2;
  writeEsa(s2, {c});
  EXPECT_TRUE(readEsa(s2, {{}, {"mach"}}).empty());
}

TEST(Esa, FileRoundTripAndDetection) {
  const std::string path = ::testing::TempDir() + "/esa_rt.esa";
  writeEsa(path, {makeCurve(7, 2, 3)});
  auto back = readEsa(path);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].cut, 2);
  EXPECT_TRUE(flaps::formats::looksLikeEsa("# comment\n\nesa 1\ncurve x\n"));
  EXPECT_FALSE(flaps::formats::looksLikeEsa("%%MatrixMarket matrix array real general\n"));
}

TEST(Esa, MalformedFilesGiveLocatedErrors) {
  struct Case {
    const char* text;
    int line;
    const char* fragment;
  } cases[] = {
      {"curve a\n", 1, "not an ESA file"},
      {"esa 2\n", 1, "unsupported"},
      {"esa 1\ncurve a\nparam x \"d\" \"u\"\npoint 1 2\nend\n", 4, "has 1 parameters"},
      {"esa 1\ncurve a\nparam x \"d\" \"u\"\npoint abc\nend\n", 4, "not a number"},
      {"esa 1\ncurve a\nparam x \"d\n", 3, "unterminated"},
      {"esa 1\ncurve a\nparam x \"d\" \"u\"\npoint 1\n", 4, "missing \"end\""},
      {"esa 1\npoint 1\n", 2, "outside a curve"},
      {"esa 1\ncurve a cut=x\n", 2, "bad curve attribute"},
      {"esa 1\ncurve a\nparam x \"\" \"\"\nparam x \"\" \"\"\n", 4, "twice"},
      {"esa 1\ncurve a\nbogus\n", 3, "unknown record"},
      {"esa 1\ncurve a\nparam x \"\" \"\"\npoint 1\nparam y \"\" \"\"\n", 5, "after the first point"},
  };
  for (const auto& c : cases) {
    std::istringstream in(c.text);
    try {
      readEsa(in, {}, "bad.esa");
      ADD_FAILURE() << "no error for: " << c.text;
    } catch (const flaps::Error& e) {
      EXPECT_NE(std::string(e.what()).find(c.fragment), std::string::npos) << e.what();
      EXPECT_EQ(e.where().file, "bad.esa");
      EXPECT_EQ(e.where().line, c.line) << c.text;
    }
  }
  std::istringstream empty("");
  EXPECT_THROW(readEsa(empty), flaps::Error);
  std::istringstream ok("esa 1\n");
  EXPECT_THROW(readEsa(ok, {{"("}, {}}), flaps::Error);  // bad regular expression
  EXPECT_THROW(readEsa("/nonexistent/x.esa"), flaps::Error);
}

TEST(Esa, WriterRejectsInconsistentCurves) {
  EsaCurve c = makeCurve(1, 0, 2);
  c.runid = "mode 1";
  std::ostringstream o;
  EXPECT_THROW(writeEsa(o, {c}), flaps::Error);
  c = makeCurve(1, 0, 2);
  c.values.resize(2, 2);
  EXPECT_THROW(writeEsa(o, {c}), flaps::Error);
  c = makeCurve(1, 0, 2);
  c.target.push_back(true);
  EXPECT_THROW(writeEsa(o, {c}), flaps::Error);
}
