// Matrix images: cell colours, colour bar, block reduction, complex magnitude.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "flaps/visualization/image.h"
#include "flaps/visualization/matview.h"

using namespace flaps::visualization;

namespace {

double colourDistance(const uint8_t* p, const Rgb& c) {
  const double dr = p[0] - 255 * c.r, dg = p[1] - 255 * c.g, db = p[2] - 255 * c.b;
  return std::sqrt(dr * dr + dg * dg + db * db);
}

const uint8_t* cellPixel(const Image& img, const MatviewLayout& l, int i, int j) {
  return img.at(static_cast<int>(l.left + (j + 0.5) * l.cell), static_cast<int>(l.top + (i + 0.5) * l.cell));
}

}  // namespace

TEST(Matview, SignedMatrixCellsAndColourBar) {
  Eigen::MatrixXd a(3, 4);
  a << 1, 0, -2, 0.5, 0, 4, 0, -4, -2, 0, 3, 1e-3;
  const std::string path = ::testing::TempDir() + "/mv_signed.png";
  MatviewOptions o;
  o.title = "signed";
  const MatviewLayout l = renderMatview(a, path, o);
  EXPECT_TRUE(l.diverging);
  EXPECT_EQ(l.lo, -4);
  EXPECT_EQ(l.hi, 4);
  EXPECT_EQ(l.rows, 3);
  EXPECT_EQ(l.cols, 4);
  const Image img = readPng(path);
  EXPECT_EQ(img.width, l.width);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j) {
      const uint8_t* p = cellPixel(img, l, i, j);
      EXPECT_LT(colourDistance(p, matviewColor(a(i, j), l)), 3) << i << "," << j;
      if (a(i, j) == 0) {
        EXPECT_TRUE(p[0] == 255 && p[1] == 255 && p[2] == 255);
      }
    }
  // Colour map: blue for negative, red for positive, darkest at the extremes.
  const Rgb neg = matviewColor(-4, l), pos = matviewColor(4, l), small = matviewColor(1e-3, l);
  EXPECT_GT(neg.b, neg.r);
  EXPECT_GT(pos.r, pos.b);
  EXPECT_GT(small.r + small.g + small.b, pos.r + pos.g + pos.b);
  EXPECT_LT(small.r + small.g + small.b, 3.0);  // a tiny nonzero is not white
  // The bar runs from +4 at the top to -4 at the bottom.
  const int bx = static_cast<int>(l.barLeft + l.barWidth / 2);
  EXPECT_LT(colourDistance(img.at(bx, static_cast<int>(l.barTop + 1)), pos), 12);
  EXPECT_LT(colourDistance(img.at(bx, static_cast<int>(l.barTop + l.barHeight - 2)), neg), 12);
}

TEST(Matview, AbsoluteGammaAndComplex) {
  Eigen::MatrixXcd c(2, 2);
  c << std::complex<double>(3, 4), 0, std::complex<double>(0, -1), std::complex<double>(-0.6, 0.8);
  const std::string path = ::testing::TempDir() + "/mv_complex.png";
  const MatviewLayout l = renderMatview(c, path);
  EXPECT_FALSE(l.diverging);  // magnitudes are never negative
  EXPECT_EQ(l.lo, 0);
  EXPECT_EQ(l.hi, 5);
  const Image img = readPng(path);
  EXPECT_LT(colourDistance(cellPixel(img, l, 0, 0), matviewColor(5, l)), 3);
  EXPECT_LT(colourDistance(cellPixel(img, l, 1, 1), matviewColor(1, l)), 3);
  EXPECT_LT(colourDistance(cellPixel(img, l, 1, 0), matviewColor(1, l)), 3);
  // gamma < 1 moves small values towards the dark end.
  const Rgb g1 = matviewColor(1, l, 1.0), g05 = matviewColor(1, l, 0.5);
  EXPECT_LT(g05.g, g1.g);
  // absolute: sequential map of |a|.
  Eigen::MatrixXd a(1, 2);
  a << -2, 1;
  MatviewOptions o;
  o.absolute = true;
  const MatviewLayout la = renderMatview(a, ::testing::TempDir() + "/mv_abs.png", o);
  EXPECT_FALSE(la.diverging);
  EXPECT_EQ(la.hi, 2);
  EXPECT_THROW(renderMatview(Eigen::MatrixXd(0, 0), ::testing::TempDir() + "/e.png"), flaps::Error);
  o.gamma = 0;
  EXPECT_THROW(renderMatview(a, ::testing::TempDir() + "/e.png", o), flaps::Error);
}

TEST(Matview, LargeMatrixKeepsEveryNonzero) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(2000, 30);
  a(1234, 17) = -1e-6;  // one tiny element among zeros
  a(0, 0) = 1;
  const std::string path = ::testing::TempDir() + "/mv_big.png";
  const MatviewLayout l = renderMatview(a, path);
  EXPECT_EQ(l.blockRows, 3);
  EXPECT_EQ(l.rows, 667);
  EXPECT_EQ(l.cols, 10);
  const Image img = readPng(path);
  const uint8_t* p = cellPixel(img, l, 1234 / 3, 17 / 3);
  EXPECT_FALSE(p[0] == 255 && p[1] == 255 && p[2] == 255);
  EXPECT_LT(colourDistance(p, matviewColor(-1e-6, l)), 3);
}

TEST(Matview, HtmlEmbedsImageAndValues) {
  Eigen::MatrixXd a(2, 3);
  a << 1, 2, 3, 4, 5, 6.5;
  const std::string path = ::testing::TempDir() + "/mv.html";
  renderMatview(a, path);
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  const std::string h = s.str();
  EXPECT_NE(h.find("src=\"data:image/png;base64,iVBORw0KGgo"), std::string::npos);  // PNG signature
  EXPECT_NE(h.find("\"values\":[[1,2,3],[4,5,6.5]]"), std::string::npos);
}
