// Matrix Market reader and writer; see matrix_market.h.
#include "flaps/formats/matrix_market.h"

#include <cmath>
#include <cstdio>

#include "util.h"

namespace flaps::formats {
namespace {

using detail::trim;

std::string baseName(const std::string& path) {
  size_t s = path.find_last_of("/\\");
  std::string b = s == std::string::npos ? path : path.substr(s + 1);
  size_t d = b.rfind('.');
  if (d != std::string::npos && d > 0) b.resize(d);
  return b;
}

// Whitespace-separated tokens over lines, remembering the line of the last token.
class Tokens {
 public:
  explicit Tokens(detail::Lines& l) : lines_(l) {}
  bool next(std::string_view& t) {
    while (true) {
      while (pos_ < cur_.size() && (cur_[pos_] == ' ' || cur_[pos_] == '\t')) ++pos_;
      if (pos_ < cur_.size()) {
        size_t b = pos_;
        while (pos_ < cur_.size() && cur_[pos_] != ' ' && cur_[pos_] != '\t') ++pos_;
        t = cur_.substr(b, pos_ - b);
        return true;
      }
      if (lines_.atEnd()) return false;
      cur_ = lines_.get();
      pos_ = 0;
      if (!cur_.empty() && cur_[0] == '%') cur_ = {};
    }
  }
  std::string_view need(const char* what) {
    std::string_view t;
    if (!next(t)) lines_.fail(std::string("the file ends where ") + what + " was expected");
    return t;
  }
  int64_t integer(const char* what) {
    std::string_view t = need(what);
    int64_t v;
    if (!detail::parseInt(t, v)) lines_.fail(std::string(what) + " '" + std::string(t) + "' is not an integer");
    return v;
  }
  double real(const char* what) {
    std::string_view t = need(what);
    double v;
    if (!detail::parseReal(t, v)) lines_.fail(std::string(what) + " '" + std::string(t) + "' is not a number");
    return v;
  }

 private:
  detail::Lines& lines_;
  std::string_view cur_;
  size_t pos_ = 0;
};

}  // namespace

bool looksLikeMatrixMarket(std::string_view text) {
  return detail::upper(text.substr(0, 14)) == "%%MATRIXMARKET";
}

NamedMatrix readMatrixMarketText(std::string_view text, const std::string& file,
                                 const ReadLimits& limits) {
  detail::Lines lines(text, file);
  if (lines.atEnd()) throw Error(file + ": empty file, not Matrix Market", SourceLoc{file, 1, 0, {}, {}});
  std::string banner = detail::upper(lines.get());
  std::vector<std::string> w;
  for (auto t : detail::splitNumbers(banner)) w.emplace_back(t);  // splits on blanks too
  if (w.size() < 5 || w[0] != "%%MATRIXMARKET" || w[1] != "MATRIX")
    lines.fail("expected the banner '%%MatrixMarket matrix <layout> <field> <symmetry>'");
  const std::string layout = w[2], field = w[3], sym = w[4];
  if (layout != "COORDINATE" && layout != "ARRAY") lines.fail("layout '" + layout + "' is neither coordinate nor array");
  if (field != "REAL" && field != "COMPLEX" && field != "INTEGER" && field != "PATTERN" && field != "DOUBLE")
    lines.fail("field '" + field + "' is not real, complex, integer or pattern");
  if (sym != "GENERAL" && sym != "SYMMETRIC" && sym != "HERMITIAN" && sym != "SKEW-SYMMETRIC")
    lines.fail("symmetry '" + sym + "' is not general, symmetric, hermitian or skew-symmetric");
  const bool coord = layout == "COORDINATE";
  const bool cplx = field == "COMPLEX", pattern = field == "PATTERN", integer = field == "INTEGER";
  if (pattern && !coord) lines.fail("a pattern matrix must use the coordinate layout");
  std::string name;
  while (!lines.atEnd() && (lines.peek().empty() || lines.peek()[0] == '%')) {
    std::string_view c = lines.get();
    if (name.empty() && c.size() > 1) {
      std::string_view rest = trim(c.substr(1));
      if (rest.size() >= 4 && detail::upper(rest.substr(0, 4)) == "MID:") name = std::string(trim(rest.substr(4)));
    }
  }
  if (name.empty()) name = baseName(file);
  Tokens tk(lines);
  const int64_t m = tk.integer("the row count"), n = tk.integer("the column count");
  const int sizeLine = lines.lineNo();
  if (m < 0 || n < 0 || m > limits.maxDimension || n > limits.maxDimension)
    lines.fail("matrix size " + std::to_string(m) + " x " + std::to_string(n) + " is out of range");
  if (sym != "GENERAL" && m != n) lines.fail("a " + sym + " matrix must be square");
  const size_t left = text.size();
  int64_t count;
  if (coord) {
    count = tk.integer("the entry count");
    if (count < 0 || uint64_t(count) > left / 4) lines.fail("entry count " + std::to_string(count) + " is more than the file can hold");
  } else {
    if (sym == "GENERAL") count = m * n;
    else if (sym == "SKEW-SYMMETRIC") count = n * (n - 1) / 2;
    else count = n * (n + 1) / 2;
    if (uint64_t(count) > left / 2) lines.fail("a " + std::to_string(m) + " x " + std::to_string(n) + " array needs more values than the file can hold");
  }
  (void)sizeLine;
  detail::Assembler a(m, n, cplx, limits, file, /*sum=*/coord);
  auto value = [&]() -> std::complex<double> {
    if (pattern) return 1.0;
    if (integer) return double(tk.integer("an integer value"));
    double re = tk.real("a value");
    if (!cplx) return re;
    return {re, tk.real("an imaginary part")};
  };
  auto put = [&](int64_t i, int64_t j, std::complex<double> v) {
    if (sym == "SKEW-SYMMETRIC" && i == j && v != 0.0) lines.fail("a skew-symmetric matrix has a nonzero diagonal entry");
    a.add(i, j, v);
    if (i == j || sym == "GENERAL") return;
    if (sym == "SYMMETRIC") a.add(j, i, v);
    else if (sym == "HERMITIAN") a.add(j, i, std::conj(v));
    else a.add(j, i, -v);
  };
  if (coord) {
    for (int64_t k = 0; k < count; ++k) {
      const int64_t i = tk.integer("a row index"), j = tk.integer("a column index");
      if (i < 1 || i > m || j < 1 || j > n)
        lines.fail("entry (" + std::to_string(i) + ", " + std::to_string(j) + ") lies outside the " + std::to_string(m) + " x " + std::to_string(n) + " matrix");
      put(i - 1, j - 1, value());
    }
  } else {
    for (int64_t j = 0; j < n; ++j) {
      const int64_t i0 = sym == "GENERAL" ? 0 : sym == "SKEW-SYMMETRIC" ? j + 1 : j;
      for (int64_t i = i0; i < m; ++i) put(i, j, value());
    }
  }
  std::string_view extra;
  if (tk.next(extra)) lines.fail("unexpected data after the last entry: '" + std::string(extra) + "'");
  NamedMatrix r;
  r.name = name;
  r.data = a.build(coord);
  r.form = sym == "SYMMETRIC" ? kSymmetric : kFormUnknown;
  return r;
}

NamedMatrix readMatrixMarket(const std::string& path, const ReadLimits& limits) {
  std::string t = detail::readWholeFile(path);
  return readMatrixMarketText(t, path, limits);
}

namespace {

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

std::string writeMatrixMarketText(const NamedMatrix& m, const MatrixMarketWriteOptions& opt) {
  using L = MatrixMarketWriteOptions::Layout;
  const bool coord = opt.pattern || opt.layout == L::Coordinate || (opt.layout == L::Auto && m.isSparse());
  const bool cplx = m.isComplex();
  if (opt.integer && cplx) throw Error("Matrix Market: a complex matrix cannot be written as integer");
  std::string sym = "general";
  if (opt.symmetry == MatrixMarketWriteOptions::Symmetry::Auto && m.rows() == m.cols() && m.rows() > 0) {
    ComplexSparse s = m.toComplexSparse();
    ComplexSparse t = s.transpose();
    if (ComplexSparse(s - t).norm() == 0.0) sym = "symmetric";
    else if (cplx && ComplexSparse(s - ComplexSparse(t.conjugate())).norm() == 0.0) sym = "hermitian";
    else if (ComplexSparse(s + t).norm() == 0.0) sym = "skew-symmetric";
  }
  const bool general = sym == "general";
  const std::string field = opt.pattern ? "pattern" : opt.integer ? "integer" : cplx ? "complex" : "real";
  std::string out = "%%MatrixMarket matrix " + std::string(coord ? "coordinate" : "array") + " " + field + " " + sym + "\n";
  if (!m.name.empty()) out += "% mid: " + m.name + "\n";
  auto val = [&](std::complex<double> v) {
    if (opt.pattern) return std::string();
    if (opt.integer) {
      if (v.real() != std::floor(v.real()) || std::fabs(v.real()) > 9.0e15)
        throw Error("Matrix Market: " + num(v.real()) + " in " + m.name + " is not an integer");
      return " " + std::to_string(static_cast<long long>(v.real()));
    }
    return cplx ? " " + num(v.real()) + " " + num(v.imag()) : " " + num(v.real());
  };
  char buf[64];
  if (coord) {
    std::vector<std::tuple<int64_t, int64_t, std::complex<double>>> es;
    detail::forEachNonzero(m.data, [&](Eigen::Index i, Eigen::Index j, std::complex<double> v) {
      if (general || i >= j) es.emplace_back(i, j, v);
    });
    std::snprintf(buf, sizeof buf, "%lld %lld %zu\n", (long long)m.rows(), (long long)m.cols(), es.size());
    out += buf;
    for (auto& [i, j, v] : es) {
      std::snprintf(buf, sizeof buf, "%lld %lld", (long long)i + 1, (long long)j + 1);
      out += buf + val(v) + "\n";
    }
    return out;
  }
  ComplexDense d = m.toComplexDense();
  std::snprintf(buf, sizeof buf, "%lld %lld\n", (long long)m.rows(), (long long)m.cols());
  out += buf;
  for (Eigen::Index j = 0; j < d.cols(); ++j) {
    const Eigen::Index i0 = general ? 0 : sym == "skew-symmetric" ? j + 1 : j;
    for (Eigen::Index i = i0; i < d.rows(); ++i) out += val(d(i, j)).substr(1) + "\n";
  }
  return out;
}

void writeMatrixMarket(const std::string& path, const NamedMatrix& m,
                       const MatrixMarketWriteOptions& opt) {
  detail::writeWholeFile(path, writeMatrixMarketText(m, opt));
}

}  // namespace flaps::formats
