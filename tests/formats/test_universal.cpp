// Universal files: a hand-written file with datasets 164, 15, 2411, 2412, 82 and 55 (real
// and complex, 3 and 6 values per node), the matrices of a set, round trips, bad files.
#include "flaps/formats/universal.h"
#include "helpers.h"

using namespace ft;

namespace {

const char* kModel =
    "    -1\n"
    "   164\n"
    "         2mm (milli-newton)          2\n"
    "  1.00000000000000000D+03  1.00000000000000000D+00  1.00000000000000000D+00\n"
    "  2.73149999999999977D+02\n"
    "    -1\n"
    "    -1\n"
    "    15\n"
    "         1         0         0         1  1.00000E+02  0.00000E+00 -2.54000E+01\n"
    "         2         0         0         1  2.00000E+02  5.00000E+01  0.00000E+00\n"
    "    -1\n"
    "    -1\n"
    "  2411\n"
    "         3         1         1        11\n"
    "   3.0000000000000000D+02   0.0000000000000000D+00   2.5400000000000000D+01\n"
    "    -1\n"
    "    -1\n"
    "  2412\n"
    "        10        21         1         1         7         2\n"
    "         0         1         1\n"
    "         1         2\n"
    "        11        94         1         1         7         4\n"
    "         1         2         3         4\n"
    "    -1\n"
    "    -1\n"
    "    82\n"
    "         1         4         2\n"
    "TRACE ONE\n"
    "         1         2         0         3\n"
    "    -1\n"
    "    -1\n"
    "    55\n"
    "MODE 1\nNONE\nNONE\nNONE\nNONE\n"
    "         1         2         2         8         2         3\n"
    "         2         4         1         1\n"
    "  1.25000E+01  1.00000E+00  0.00000E+00  0.00000E+00\n"
    "         1\n"
    "  1.00000E+00  0.00000E+00 -2.00000E+00\n"
    "         2\n"
    "  0.00000E+00  5.00000E-01  0.00000E+00\n"
    "    -1\n"
    "    -1\n"
    "    55\n"
    "MODE 2\nNONE\nNONE\nNONE\nNONE\n"
    "         1         2         2         8         2         3\n"
    "         2         4         1         2\n"
    "  3.00000E+01  1.00000E+00  0.00000E+00  0.00000E+00\n"
    "         3\n"
    "  2.54000E+01  0.00000E+00  0.00000E+00\n"
    "    -1\n"
    "    -1\n"
    "  2414\n"
    "some dataset we do not read\n"
    "    -1\n";

const char* kComplex =
    "    -1\n"
    "    55\n"
    "CMODE\nNONE\nNONE\nNONE\nNONE\n"
    "         1         3         3         8         5         6\n"
    "         2         6         1         1\n"
    " -1.00000E+00  6.28319E+01  0.00000E+00  0.00000E+00  0.00000E+00  0.00000E+00\n"
    "         5\n"
    "  1.00000E+00  2.00000E+00  3.00000E+00  4.00000E+00  5.00000E+00  6.00000E+00\n"
    "  7.00000E+00  8.00000E+00  9.00000E+00  1.00000E+01  1.10000E+01  1.20000E+01\n"
    "    -1\n";

}  // namespace

TEST(Universal, HandWrittenModelWithUnits) {
  NodalSet s = readUniversalText(kModel, "model.unv");
  ASSERT_TRUE(s.units.present);
  EXPECT_EQ(s.units.code, 2);
  EXPECT_EQ(s.units.description, "mm (milli-newton)");
  EXPECT_EQ(s.units.length, 1000.0);
  const double k = 1.0 / 25.4;  // mm to inches
  EXPECT_DOUBLE_EQ(s.lengthScale, k);
  ASSERT_EQ(s.nodes.size(), 3u);
  EXPECT_EQ(s.nodes[0].id, 1);
  EXPECT_DOUBLE_EQ(s.nodes[0].x, 100 * k);
  EXPECT_DOUBLE_EQ(s.nodes[0].z, -1.0);
  EXPECT_DOUBLE_EQ(s.nodes[1].y, 50 * k);
  EXPECT_EQ(s.nodes[2].id, 3);
  EXPECT_EQ(s.nodes[2].defCs, 1);
  EXPECT_DOUBLE_EQ(s.nodes[2].x, 300 * k);
  EXPECT_DOUBLE_EQ(s.nodes[2].z, 1.0);
  // beam 1-2, quad 1-2-3-4 closed, trace line 1 2 | 3
  std::vector<int64_t> conn{1, 2, 0, 1, 2, 3, 4, 1, 0, 1, 2, 0, 3, 0};
  EXPECT_EQ(s.connectivity, conn);
  ASSERT_EQ(s.frequencies.size(), 2u);
  EXPECT_EQ(s.frequencies[0], 12.5);
  EXPECT_EQ(s.frequencies[1], 30.0);
  EXPECT_EQ(s.modeNumbers, (std::vector<int64_t>{1, 2}));
  std::vector<Freedom> f{{1, 1}, {1, 2}, {1, 3}, {2, 1}, {2, 2}, {2, 3}, {3, 1}, {3, 2}, {3, 3}};
  EXPECT_EQ(s.freedoms, f);
  const RealDense& m = std::get<RealDense>(s.modes);
  ASSERT_EQ(m.rows(), 9);
  ASSERT_EQ(m.cols(), 2);
  EXPECT_DOUBLE_EQ(m(0, 0), 1.0 * k);
  EXPECT_DOUBLE_EQ(m(2, 0), -2.0 * k);
  EXPECT_DOUBLE_EQ(m(4, 0), 0.5 * k);
  EXPECT_DOUBLE_EQ(m(6, 1), 1.0);
  EXPECT_EQ(m(6, 0), 0.0);
  EXPECT_EQ(m(0, 1), 0.0);
  // Without applying units the file's values stay.
  UniversalReadOptions raw;
  raw.applyUnits = false;
  NodalSet r = readUniversalText(kModel, "model.unv", raw);
  EXPECT_EQ(r.nodes[0].x, 100.0);
  EXPECT_EQ(std::get<RealDense>(r.modes)(6, 1), 25.4);
  // The matrices of set 3
  auto ms = nodalSetMatrices(s, 3);
  std::vector<std::string> names;
  for (auto& x : ms) names.push_back(x.name);
  EXPECT_EQ(names, (std::vector<std::string>{"nodes,set=3", "freedoms,set=3", "modes,set=3", "freqs,set=3", "connectivity,set=3"}));
  EXPECT_EQ(ms[0].rows(), 3);
  EXPECT_EQ(ms[0].cols(), 5);
  EXPECT_EQ(std::get<RealDense>(ms[1].data)(8, 0), 3.0);
  EXPECT_EQ(std::get<RealDense>(ms[3].data)(1, 0), 30.0);
  EXPECT_EQ(ms[2].rowLabels, f);
}

TEST(Universal, ComplexSixDofModes) {
  NodalSet s = readUniversalText(kComplex, "c.unv");
  ASSERT_EQ(s.modes.index(), 1u);
  const ComplexDense& m = std::get<ComplexDense>(s.modes);
  ASSERT_EQ(m.rows(), 6);
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(s.freedoms[size_t(k)], (Freedom{5, k + 1}));
    EXPECT_EQ(m(k, 0), std::complex<double>(2 * k + 1, 2 * k + 2));
  }
  EXPECT_EQ(s.eigenvalues[0], std::complex<double>(-1.0, 62.8319));
  EXPECT_NEAR(s.frequencies[0], 10.0, 1e-5);
}

TEST(Universal, RoundTrips) {
  for (bool full : {true, false})
    for (bool cplx : {false, true}) {
      NodalSet s;
      for (int k = 0; k < 4; ++k) s.nodes.push_back(Node{10 + k, 1.0 / 3 + k, -2e-7 * k, 12345.678 * k, 0, 0, 1});
      for (int k = 0; k < 4; ++k)
        for (int d = 1; d <= (cplx ? 6 : 3); ++d) s.freedoms.push_back({10 + k, d});
      ComplexDense z = randomEntries(int(s.freedoms.size()), 3, 1.0, 17);
      for (Eigen::Index q = 0; q < z.size(); ++q) z.data()[q] = {std::ldexp(z.data()[q].real(), -100) * 1e30, z.data()[q].imag() * 1e-29};
      if (cplx) s.modes = z;
      else s.modes = RealDense(z.real());
      s.frequencies = {1.5, 2.25, 1e3 / 7};
      if (cplx) s.eigenvalues = {{-0.1, 9.42477796076938}, {-0.2, 14.1}, {-3, 897.6}};
      s.modeNumbers = {1, 2, 7};
      for (int k = 0; k < 300; ++k) s.connectivity.push_back(k % 7 == 6 ? 0 : 10 + k % 4);
      s.connectivity.push_back(0);
      UniversalWriteOptions o;
      o.fullPrecision = full;
      std::string t = writeUniversalText(s, o);
      NodalSet b = readUniversalText(t, "rt.unv");
      SCOPED_TRACE(::testing::Message() << "full " << full << " complex " << cplx);
      ASSERT_EQ(b.nodes.size(), s.nodes.size());
      EXPECT_EQ(b.freedoms, s.freedoms);
      EXPECT_EQ(b.modeNumbers, s.modeNumbers);
      // A stroke split between trace lines repeats its node: compare the drawn segments.
      auto segments = [](const std::vector<int64_t>& c) {
        std::vector<std::pair<int64_t, int64_t>> seg;
        for (size_t k = 1; k < c.size(); ++k) if (c[k] && c[k - 1]) seg.push_back({c[k - 1], c[k]});
        return seg;
      };
      EXPECT_EQ(segments(b.connectivity), segments(s.connectivity));
      const double tol = full ? 0.0 : 5e-6;
      auto close = [&](double x, double y) { return full ? sameBits(x, y) : std::abs(x - y) <= tol * std::abs(y) + 1e-300; };
      for (size_t k = 0; k < s.nodes.size(); ++k) {
        EXPECT_TRUE(close(b.nodes[k].x, s.nodes[k].x)) << b.nodes[k].x;
        EXPECT_TRUE(close(b.nodes[k].y, s.nodes[k].y)) << b.nodes[k].y;
        EXPECT_TRUE(close(b.nodes[k].z, s.nodes[k].z)) << b.nodes[k].z;
        EXPECT_EQ(b.nodes[k].id, s.nodes[k].id);
      }
      NamedMatrix a = namedMatrix("a", b.modes), c = namedMatrix("c", s.modes);
      ComplexDense x = a.toComplexDense(), y = c.toComplexDense();
      ASSERT_EQ(x.rows(), y.rows());
      ASSERT_EQ(x.cols(), y.cols());
      for (Eigen::Index q = 0; q < x.size(); ++q) {
        EXPECT_TRUE(close(x.data()[q].real(), y.data()[q].real())) << q;
        EXPECT_TRUE(close(x.data()[q].imag(), y.data()[q].imag())) << q;
      }
      for (size_t k = 0; k < 3; ++k) {
        if (cplx) {
          EXPECT_TRUE(close(b.eigenvalues[k].imag(), s.eigenvalues[k].imag()));
        } else {
          EXPECT_TRUE(close(b.frequencies[k], s.frequencies[k]));
        }
      }
    }
}

TEST(Universal, MalformedFilesNameTheLine) {
  auto msg = [](const std::string& t) {
    try { readUniversalText(t, "bad.unv"); } catch (const flaps::Error& e) { return std::string(e.what()); }
    return std::string("no error");
  };
  std::string m = msg("    -1\n    15\n         1         0         0         1  1.0E+00\n");
  EXPECT_NE(m.find("no closing"), std::string::npos) << m;
  m = msg("    -1\n    15\n         1         0         0         1  1.0E+00  x.0  3.0\n    -1\n");
  EXPECT_NE(m.find("bad.unv:3"), std::string::npos) << m;
  std::string c = kComplex;
  c.replace(c.find("         6\n"), 11, "         4\n");
  m = msg(c);
  EXPECT_NE(m.find("bad.unv:8"), std::string::npos) << m;
  m = msg("    -1\n    82\n         1 999999999         2\nT\n         1\n    -1\n");
  EXPECT_NE(m.find("node count"), std::string::npos) << m;
  m = msg("garbage\n");
  EXPECT_NE(m.find("bad.unv:1"), std::string::npos) << m;
}

TEST(Universal, MutatedFilesNeverCrash) {
  mutations(kModel, [](const std::string& s) { readUniversalText(s, "m.unv"); });
  mutations(kComplex, [](const std::string& s) { readUniversalText(s, "m.unv"); }, 5);
}
