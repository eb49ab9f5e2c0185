// Shared helpers for the flaps::formats tests.
#pragma once

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "flaps/core/error.h"
#include "flaps/formats/matrix.h"

namespace ft {

using namespace flaps::formats;

inline std::string tempPath(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / ("flaps_formats_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

inline void writeText(const std::string& path, const std::string& s) {
  std::ofstream o(path, std::ios::binary);
  o << s;
}

inline std::string slurp(const std::string& path) {
  std::ifstream i(path, std::ios::binary);
  std::stringstream ss;
  ss << i.rdbuf();
  return ss.str();
}

// Bitwise equality of every entry (so -0.0 and NaN payloads also count).
inline bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

inline ::testing::AssertionResult bitEqual(const NamedMatrix& a, const NamedMatrix& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    return ::testing::AssertionFailure() << "sizes " << a.rows() << "x" << a.cols() << " vs " << b.rows() << "x" << b.cols();
  if (a.isComplex() != b.isComplex()) return ::testing::AssertionFailure() << "complexity differs";
  ComplexDense x = a.toComplexDense(), y = b.toComplexDense();
  for (Eigen::Index j = 0; j < x.cols(); ++j)
    for (Eigen::Index i = 0; i < x.rows(); ++i)
      if (!sameBits(x(i, j).real(), y(i, j).real()) || !sameBits(x(i, j).imag(), y(i, j).imag()))
        return ::testing::AssertionFailure() << "entry (" << i << "," << j << ") " << x(i, j) << " vs " << y(i, j);
  return ::testing::AssertionSuccess();
}

// A random matrix with about `density` of its entries nonzero, of wide dynamic range.
inline ComplexDense randomEntries(int r, int c, double density, unsigned seed) {
  std::mt19937 g(seed);
  std::uniform_real_distribution<double> u(-1, 1), e(-30, 30), p(0, 1);
  ComplexDense m = ComplexDense::Zero(r, c);
  for (int j = 0; j < c; ++j)
    for (int i = 0; i < r; ++i)
      if (p(g) < density) m(i, j) = {u(g) * std::pow(10.0, e(g)), u(g) * std::pow(10.0, e(g))};
  return m;
}

// Nearest float; volatile because GCC 12 -O2 drops the conversion in vectorised complex loops.
inline double toFloat(double x) {
  volatile float f = static_cast<float>(x);
  return f;
}

inline NamedMatrix make(const std::string& name, const ComplexDense& z, bool cplx, bool sparse,
                        Precision prec = Precision::Double) {
  NamedMatrix m;
  m.name = name;
  m.precision = prec;
  ComplexDense v = z;
  if (prec == Precision::Single)
    for (Eigen::Index k = 0; k < v.size(); ++k) v.data()[k] = std::complex<double>(toFloat(v.data()[k].real()), toFloat(v.data()[k].imag()));
  if (cplx) {
    if (sparse) m.data = ComplexSparse(v.sparseView());
    else m.data = v;
  } else {
    RealDense r = v.real();
    if (sparse) m.data = RealSparse(r.sparseView());
    else m.data = r;
  }
  return m;
}

// Every prefix and many single-byte corruptions of a valid file must read or throw
// flaps::Error; anything else (a crash, another exception type) fails the test.
template <class Read>
void mutations(const std::string& good, Read read, unsigned seed = 1) {
  for (size_t n = 0; n < good.size(); n += std::max<size_t>(1, good.size() / 300)) {
    try { read(good.substr(0, n)); } catch (const flaps::Error&) {}
  }
  std::mt19937 g(seed);
  const char junk[] = {'\0', '\xff', '9', '-', ' ', '\n', 'E', '.', '*', ',', '\x7f', '0'};
  for (int k = 0; k < 1500 && !good.empty(); ++k) {
    std::string s = good;
    size_t at = g() % s.size();
    s[at] = junk[g() % sizeof junk];
    if (k % 3 == 0) s[g() % s.size()] = char(g());
    try { read(s); } catch (const flaps::Error&) {}
  }
}

}  // namespace ft
