// Internal helpers shared by the text and binary readers of flaps::formats.
#pragma once

#include <complex>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "flaps/core/error.h"
#include "flaps/formats/matrix.h"

namespace flaps::formats::detail {

// The whole file as bytes; a missing or unreadable file is a flaps::Error naming it.
std::string readWholeFile(const std::string& path);
// Writes through a temporary name and renames, so a failed export never leaves half a file.
void writeWholeFile(const std::string& path, const std::string& bytes);

// A text file cut into lines (CR LF or LF), remembering 1-based line numbers for messages.
class Lines {
 public:
  Lines(std::string_view text, std::string file);
  bool atEnd() const { return next_ >= lines_.size(); }
  std::string_view peek() const { return lines_[next_]; }
  std::string_view get() { return lines_[next_++]; }
  void unget() { --next_; }
  int lineNo() const { return static_cast<int>(next_); }  // number of the line last got
  size_t count() const { return lines_.size(); }
  const std::string& file() const { return file_; }
  [[noreturn]] void fail(const std::string& what) const;  // at the line last got
  [[noreturn]] void failAtLine(int line, const std::string& what) const;

 private:
  std::vector<std::string_view> lines_;
  size_t next_ = 0;
  std::string file_;
};

// Rounds to the nearest float. The volatile store keeps GCC 12 -O2 from dropping the
// conversion pair when it vectorises a loop over complex values (seen in this project).
inline double roundToFloat(double x) {
  volatile float f = static_cast<float>(x);
  return f;
}

std::string_view trim(std::string_view s);
std::string upper(std::string_view s);
// Fortran real: optional sign, digits with optional point, exponent with E, D or a bare sign
// ("1.5-3" is 1.5e-3, as Fortran writes three-digit exponents and NASTRAN accepts).
bool parseReal(std::string_view s, double& v);
bool parseInt(std::string_view s, int64_t& v);
// Splits a line of numbers that may touch ("1.0E+00-2.0E+00", "1.5-100-2.5+001").
std::vector<std::string_view> splitNumbers(std::string_view s);

// Collects entries by (row, column) and builds the smallest faithful representation: dense when
// rows*cols fits the limit, sparse otherwise. Later entries for the same place replace earlier
// ones unless `sum` is set.
class Assembler {
 public:
  Assembler(int64_t rows, int64_t cols, bool complex, const ReadLimits& limits,
            const std::string& what, bool sum = false);
  void add(int64_t row, int64_t col, std::complex<double> v);  // 0-based, checked
  size_t size() const { return entries_.size(); }
  MatrixData build(bool preferSparse) const;

 private:
  struct E { int64_t r, c; std::complex<double> v; };
  int64_t rows_, cols_;
  bool complex_;
  bool sum_;
  ReadLimits limits_;
  std::string what_;
  std::vector<E> entries_;
};

// Column-major visit of the stored nonzeros (dense zeros skipped) of any matrix kind.
template <class F>
void forEachNonzero(const MatrixData& d, F&& f);

}  // namespace flaps::formats::detail

#include "util_inl.h"
