// OUTPUT4 readers (text and binary); see op4.h for the layout.
#include <algorithm>
#include <cctype>
#include <cstring>

#include "flaps/formats/op4.h"
#include "util.h"

namespace flaps::formats {
namespace {

using detail::Lines;

struct Header {
  int64_t ncol = 0, nrow = 0, form = 0, type = 0;
  bool bigmat = false;
  std::string name;
};

struct Entry { int64_t r, c; std::complex<double> v; };

// Builds the matrix once its columns are read, applying the form rules of op4.h.
NamedMatrix finish(const Header& h, std::vector<Entry>& es, bool sawSparse,
                   const ReadLimits& limits, const std::string& where) {
  NamedMatrix m;
  m.name = h.name;
  m.form = static_cast<int>(h.form);
  m.precision = (h.type == 1 || h.type == 3) ? Precision::Single : Precision::Double;
  const bool cplx = h.type >= 3;
  if (m.precision == Precision::Single)  // the file's decimal text stands for a float
    for (Entry& e : es) e.v = std::complex<double>(detail::roundToFloat(e.v.real()), detail::roundToFloat(e.v.imag()));
  int64_t rows = h.nrow, cols = h.ncol;
  if ((h.form == kIdentity || h.form == kPseudoIdentity) && es.empty()) {
    for (int64_t k = 0; k < std::min(rows, cols); ++k) es.push_back({k, k, 1.0});
  } else if (h.form == kDiagonal && cols == 1 && rows > 1) {
    cols = rows;
    for (Entry& e : es) e.c = e.r;
  } else if (h.form == kSymmetric && rows == cols) {
    bool below = false, above = false;
    for (const Entry& e : es) { below |= e.r > e.c; above |= e.r < e.c; }
    if (below != above) {
      const size_t n = es.size();
      for (size_t k = 0; k < n; ++k)
        if (es[k].r != es[k].c) es.push_back({es[k].c, es[k].r, es[k].v});
    }
  }
  detail::Assembler a(rows, cols, cplx, limits, where + " (matrix " + h.name + ")");
  for (const Entry& e : es) a.add(e.r, e.c, e.v);
  m.data = a.build(sawSparse || (h.form == kIdentity || h.form == kPseudoIdentity));
  return m;
}

void checkHeader(Header& h, const std::string& what, const ReadLimits& limits) {
  // Range first: negating a row count of INT64_MIN (a 64-bit binary header) overflows.
  if (h.ncol < 0 || h.ncol > limits.maxDimension || h.nrow > limits.maxDimension ||
      h.nrow < -limits.maxDimension)
    throw Error(what + ": matrix dimensions " + std::to_string(h.nrow) + " x " +
                std::to_string(h.ncol) + " are out of range");
  if (h.nrow < 0) { h.bigmat = true; h.nrow = -h.nrow; }
  if (h.type < 1 || h.type > 4)
    throw Error(what + ": type " + std::to_string(h.type) + " is not 1-4");
  if (h.form == 7) h.form = kRectangular;  // row-vector form of some writers
  if (h.form < 0 || h.form > 9)
    throw Error(what + ": form " + std::to_string(h.form) + " is not an OUTPUT4 form");
}

// ---------------------------------------------------------------- text

// Integers of a line: blank-separated, or in 8-column fields when they touch.
bool lineInts(std::string_view l, size_t want, std::vector<int64_t>& out) {
  out.clear();
  auto toks = detail::splitNumbers(l);
  bool ok = toks.size() >= want;
  for (size_t k = 0; ok && k < toks.size(); ++k) {
    int64_t v;
    if (!detail::parseInt(toks[k], v)) ok = false;
    else out.push_back(v);
  }
  if (ok && out.size() == want) return true;
  out.clear();
  if (detail::trim(l).size() > want * 8 + 8) return false;
  for (size_t k = 0; k < want; ++k) {
    if (k * 8 >= l.size()) return false;
    int64_t v;
    if (!detail::parseInt(l.substr(k * 8, 8), v)) return false;
    out.push_back(v);
  }
  return detail::trim(l.substr(std::min(l.size(), want * 8))).empty();
}

bool parseTextHeader(std::string_view l, Header& h, size_t& width) {
  if (l.size() < 33) return false;
  int64_t v[4];
  for (int k = 0; k < 4; ++k)
    if (!detail::parseInt(l.substr(k * 8, 8), v[k])) return false;
  h.ncol = v[0]; h.nrow = v[1]; h.form = v[2]; h.type = v[3];
  h.name = std::string(detail::trim(l.substr(32, 8)));
  if (h.name.empty()) return false;
  width = 0;
  std::string fmt = detail::upper(l.size() > 40 ? l.substr(40) : std::string_view());
  // The value format is "[1P,]rEw.d": w is the field width.
  for (size_t p = 0; p < fmt.size(); ++p) {
    char c = fmt[p];
    if ((c == 'E' || c == 'D' || c == 'G') && p > 0 && std::isdigit(static_cast<unsigned char>(fmt[p - 1]))) {
      size_t q = p + 1, w = 0;
      while (q < fmt.size() && std::isdigit(static_cast<unsigned char>(fmt[q]))) w = w * 10 + size_t(fmt[q++] - '0');
      if (q < fmt.size() && fmt[q] == '.' && w >= 6 && w <= 60) { width = w; break; }
    }
  }
  return true;
}

// NASTRAN-95's formatted OUTPUT4 (mis/outpt4.f of the public release): header `1X,4I13,5X,2A4`
// with the form negated, column records `1X,3I13` (single) or `1X,3I16` (double) each followed
// by its values (`1X,10E13.6` or `1X,8D16.9`). The header's blank-separated fields are four
// integers and the name.
bool parseHeader95(std::string_view l, Header& h) {
  auto toks = detail::splitNumbers(l);
  if (toks.size() < 5 || toks.size() > 6) return false;
  int64_t v[4];
  for (int k = 0; k < 4; ++k)
    if (!detail::parseInt(toks[k], v[k])) return false;
  const std::string_view rest = detail::trim(l.substr(size_t(toks[4].data() - l.data())));
  if (rest.empty() || !std::isalpha(static_cast<unsigned char>(rest[0])) || rest.size() > 8) return false;
  h.ncol = v[0]; h.nrow = v[1]; h.form = v[2] < 0 ? -v[2] : v[2]; h.type = v[3];
  h.name.clear();
  for (char c : rest) if (c != ' ') h.name += c;
  return true;
}

bool isHeaderLine(std::string_view l) {
  Header h;
  size_t w;
  return parseTextHeader(l, h, w) || parseHeader95(l, h);
}

class TextValues {
 public:
  TextValues(Lines& lines, size_t width) : lines_(lines), width_(width) {}
  // Reads n numbers from whole lines (a column's values start on a fresh line).
  void read(int64_t n, std::vector<double>& out) {
    out.clear();
    while (static_cast<int64_t>(out.size()) < n) {
      if (lines_.atEnd()) lines_.fail("the file ends inside a column (" + std::to_string(n - int64_t(out.size())) + " values missing)");
      std::string_view l = lines_.get();
      const size_t before = out.size();
      // Blank- or sign-separated numbers first (Fortran E output always leaves a blank or a
      // sign between values); the header's fixed field width when that does not parse.
      bool ok = true;
      for (auto t : detail::splitNumbers(l)) {
        double v;
        if (!detail::parseReal(t, v)) { ok = false; break; }
        out.push_back(v);
      }
      if (!ok) {
        out.resize(before);
        if (width_ == 0 || !fixedOk(l, out)) {
          out.resize(before);
          for (auto t : detail::splitNumbers(l)) {
            double v;
            if (!detail::parseReal(t, v)) lines_.fail("'" + std::string(t) + "' is not a number");
          }
        }
      }
      if (out.size() == before) lines_.fail("expected matrix values, found an empty line");
      if (static_cast<int64_t>(out.size()) > n)
        lines_.fail("more values on the line than the column header announced");
    }
  }

 private:
  bool fixedOk(std::string_view l, std::vector<double>& out) {
    while (!l.empty() && (l.back() == ' ' || l.back() == '\t')) l.remove_suffix(1);
    if (l.empty()) return false;
    for (size_t p = 0; p < l.size(); p += width_) {
      double v;
      if (!detail::parseReal(l.substr(p, width_), v)) return false;
      out.push_back(v);
    }
    return true;
  }
  Lines& lines_;
  size_t width_;
};

// One NASTRAN-95 matrix after its header line. NW counts single-precision words, so a double
// column announces twice the numbers it prints; IROW = 0 is a null column (outpt4 then prints
// leftover values, skipped here); IROW < 0 is a string of a sparse column starting at row
// -IROW with NW numbers as printed.
NamedMatrix readMatrix95(Lines& lines, const Header& h, const ReadLimits& limits, const std::string& file) {
  const int headerLine = lines.lineNo();
  const bool cplx = h.type >= 3;
  const int64_t per = cplx ? 2 : 1, wordsPerReal = h.type % 2 == 0 ? 2 : 1;
  std::vector<int64_t> ints;
  std::vector<double> vals;
  std::vector<Entry> es;
  bool sawSparse = false, ended = false;
  while (!lines.atEnd()) {
    std::string_view l = lines.get();
    if (detail::trim(l).empty()) continue;
    if (!lineInts(l, 3, ints)) {
      if (!es.empty() && isHeaderLine(l)) { lines.unget(); ended = true; break; }
      lines.fail("expected a NASTRAN-95 column record ICOL IROW NW (1X,3I13 or 1X,3I16)");
    }
    const int recordLine = lines.lineNo();
    const int64_t icol = ints[0], irow = ints[1], nw = ints[2];
    vals.clear();
    // Values run to the next record: integer records never hold a decimal point.
    while (!lines.atEnd() && lines.peek().find('.') != std::string_view::npos) {
      l = lines.get();
      for (auto t : detail::splitNumbers(l)) {
        double v;
        if (!detail::parseReal(t, v)) lines.fail("'" + std::string(t) + "' is not a number");
        vals.push_back(v);
      }
    }
    if (icol > h.ncol) { ended = true; break; }
    if (icol < 1) lines.failAtLine(recordLine, "column number " + std::to_string(icol) + " is out of range");
    if (irow == 0) continue;
    int64_t row = irow;
    if (irow > 0) {
      if (nw < 0 || nw % (per * wordsPerReal))
        lines.failAtLine(recordLine, "NW = " + std::to_string(nw) + " words do not make whole values (a " +
                                         (wordsPerReal == 2 ? "double" : "single") + (cplx ? " complex" : "") +
                                         " value takes " + std::to_string(per * wordsPerReal) + ")");
      if (int64_t(vals.size()) != nw / wordsPerReal)
        lines.failAtLine(recordLine, "the column record announces " + std::to_string(nw) + " words (" +
                                         std::to_string(nw / wordsPerReal) + " numbers) but " +
                                         std::to_string(vals.size()) + " numbers follow");
    } else {
      sawSparse = true;
      row = -irow;
      if (int64_t(vals.size()) != nw || nw % per)
        lines.failAtLine(recordLine, "the string record announces " + std::to_string(nw) + " numbers but " +
                                         std::to_string(vals.size()) + " follow");
    }
    const int64_t n = int64_t(vals.size()) / per;
    if (row > h.nrow || row - 1 + n > h.nrow)
      lines.failAtLine(recordLine, "column " + std::to_string(icol) + " runs past row " + std::to_string(h.nrow));
    for (int64_t k = 0; k < n; ++k)
      es.push_back({row - 1 + k, icol - 1, cplx ? std::complex<double>(vals[size_t(2 * k)], vals[size_t(2 * k + 1)])
                                                 : std::complex<double>(vals[size_t(k)])});
  }
  if (!ended) lines.failAtLine(headerLine, "matrix " + h.name + " has no end record (ICOL = NCOL + 1)");
  try {
    return finish(h, es, sawSparse, limits, file + ":" + std::to_string(headerLine));
  } catch (Error& e) {
    lines.failAtLine(headerLine, e.what());
  }
}

std::vector<NamedMatrix> readText(std::string_view bytes, const std::string& file,
                                  const ReadLimits& limits) {
  Lines lines(bytes, file);
  std::vector<NamedMatrix> out;
  std::vector<int64_t> ints;
  std::vector<double> vals;
  while (!lines.atEnd()) {
    std::string_view l = lines.get();
    if (detail::trim(l).empty()) continue;
    Header h;
    size_t width = 0;
    if (!parseTextHeader(l, h, width)) {
      if (!parseHeader95(l, h))
        lines.fail("expected an OUTPUT4 header (4I8 NCOL NROW NFORM NTYPE then the name, or "
                   "NASTRAN-95's 1X,4I13,5X,2A4)");
      try {
        checkHeader(h, "OUTPUT4 header", limits);
      } catch (Error& e) {
        lines.fail(e.what());
      }
      out.push_back(readMatrix95(lines, h, limits, file));
      continue;
    }
    const int headerLine = lines.lineNo();
    const std::string where = file + ":" + std::to_string(headerLine);
    try {
      checkHeader(h, "OUTPUT4 header", limits);
    } catch (Error& e) {
      lines.fail(e.what());
    }
    const bool cplx = h.type >= 3;
    const int per = cplx ? 2 : 1;
    TextValues tv(lines, width);
    std::vector<Entry> es;
    bool sawSparse = false, ended = false;
    while (!lines.atEnd()) {
      l = lines.get();
      if (detail::trim(l).empty()) continue;
      if (!lineInts(l, 3, ints)) {
        // Some writers omit the end record: the next matrix's header ends this one.
        Header next;
        size_t w2;
        if (!es.empty() && (parseTextHeader(l, next, w2) || parseHeader95(l, next))) { lines.unget(); ended = true; break; }
        lines.fail("expected a column header ICOL IROW NW");
      }
      const int64_t icol = ints[0], irow = ints[1], nw = ints[2];
      if (nw < 0 || nw > static_cast<int64_t>(bytes.size()))
        lines.fail("column word count " + std::to_string(nw) + " is impossible");
      if (icol > h.ncol) {
        // End record: its dummy value lines (possibly missing) run up to the next header.
        while (!lines.atEnd()) {
          if (isHeaderLine(lines.peek())) break;
          lines.get();
        }
        ended = true;
        break;
      }
      if (icol < 1) lines.fail("column number " + std::to_string(icol) + " is out of range");
      if (irow > 0) {
        if (nw % per) lines.fail("a complex column needs an even number of words");
        const int64_t n = nw / per;
        if (irow > h.nrow || irow - 1 + n > h.nrow) lines.fail("column " + std::to_string(icol) + " runs past row " + std::to_string(h.nrow));
        tv.read(nw, vals);
        for (int64_t k = 0; k < n; ++k) {
          std::complex<double> v = cplx ? std::complex<double>(vals[2 * k], vals[2 * k + 1]) : vals[k];
          es.push_back({irow - 1 + k, icol - 1, v});
        }
      } else if (irow == 0) {
        // Sparse text columns count words as binary files do: a double (types 2 and 4) is
        // two words, so NW and each string's L are twice the numbers printed.
        sawSparse = true;
        const int64_t wordsPerReal = h.type % 2 == 0 ? 2 : 1;
        int64_t left = nw;
        while (left > 0) {
          if (lines.atEnd()) lines.fail("the file ends inside a sparse column");
          l = lines.get();
          int64_t row, L;
          if (h.bigmat) {
            if (!lineInts(l, 2, ints)) lines.fail("expected a BIGMAT string header (L+1, IROW) on a line of its own");
            L = ints[0] - 1; row = ints[1];
            left -= 2;
          } else {
            if (!lineInts(l, 1, ints)) lines.fail("expected a string header IS = IROW + 65536 (L+1) on a line of its own");
            L = ints[0] / 65536 - 1; row = ints[0] % 65536;
            left -= 1;
          }
          if (L < 0 || L > left || L % (per * wordsPerReal) || row < 1 || row > h.nrow)
            lines.fail("string header announces " + std::to_string(L) + " words at row " + std::to_string(row) + " (" + std::to_string(left) + " words left in the column; a " + (wordsPerReal == 2 ? "double" : "single") + (cplx ? " complex value takes " : " value takes ") + std::to_string(per * wordsPerReal) + ")");
          const int64_t n = L / (per * wordsPerReal);
          if (row - 1 + n > h.nrow) lines.fail("string runs past row " + std::to_string(h.nrow));
          tv.read(L / wordsPerReal, vals);
          left -= L;
          for (int64_t k = 0; k < n; ++k) {
            std::complex<double> v = cplx ? std::complex<double>(vals[2 * k], vals[2 * k + 1]) : vals[k];
            es.push_back({row - 1 + k, icol - 1, v});
          }
        }
      } else {
        lines.fail("negative first row");
      }
    }
    if (!ended) lines.failAtLine(headerLine, "matrix " + h.name + " has no end record (ICOL = NCOL + 1)");
    try {
      out.push_back(finish(h, es, sawSparse, limits, where));
    } catch (Error& e) {
      lines.failAtLine(headerLine, e.what());
    }
  }
  return out;
}

// ---------------------------------------------------------------- binary

struct Layout {
  bool big = false;  // byte order
  int marker = 4;    // record-marker bytes
  int word = 4;      // integer/word bytes
};

uint64_t loadU(const unsigned char* p, int n, bool big) {
  uint64_t v = 0;
  if (big) for (int k = 0; k < n; ++k) v = (v << 8) | p[k];
  else for (int k = n - 1; k >= 0; --k) v = (v << 8) | p[k];
  return v;
}
int64_t loadI(const unsigned char* p, int n, bool big) {
  uint64_t v = loadU(p, n, big);
  if (n == 4) return static_cast<int32_t>(static_cast<uint32_t>(v));
  return static_cast<int64_t>(v);
}
double loadReal(const unsigned char* p, int n, bool big) {
  uint64_t v = loadU(p, n, big);
  if (n == 4) { uint32_t u = static_cast<uint32_t>(v); float f; std::memcpy(&f, &u, 4); return f; }
  double d; std::memcpy(&d, &v, 8); return d;
}

bool detectLayout(std::string_view b, Layout& lay) {
  const auto* p = reinterpret_cast<const unsigned char*>(b.data());
  for (int marker : {4, 8})
    for (bool big : {false, true}) {
      if (b.size() < size_t(2 * marker)) continue;
      uint64_t len = loadU(p, marker, big);
      if (len != 24 && len != 40 && len != 48) continue;
      if (b.size() < 2 * marker + len) continue;
      if (loadU(p + marker + len, marker, big) != len) continue;
      lay.big = big; lay.marker = marker; lay.word = len == 24 ? 4 : 8;
      return true;
    }
  return false;
}

class Records {
 public:
  Records(std::string_view b, Layout lay, std::string file) : b_(b), lay_(lay), file_(std::move(file)) {}
  bool atEnd() const { return pos_ >= b_.size(); }
  std::string_view next() {
    const auto* p = reinterpret_cast<const unsigned char*>(b_.data());
    ++rec_;
    start_ = pos_;
    if (b_.size() - pos_ < size_t(lay_.marker)) fail("truncated record marker");
    uint64_t len = loadU(p + pos_, lay_.marker, lay_.big);
    if (len > b_.size() - pos_ - lay_.marker || b_.size() - pos_ - lay_.marker - len < size_t(lay_.marker))
      fail("record length " + std::to_string(len) + " runs past the end of the file");
    size_t body = pos_ + lay_.marker;
    if (loadU(p + body + len, lay_.marker, lay_.big) != len) fail("record markers disagree");
    pos_ = body + len + lay_.marker;
    return b_.substr(body, len);
  }
  [[noreturn]] void fail(const std::string& what) const {
    SourceLoc loc;
    loc.file = file_;
    loc.record = "record " + std::to_string(rec_) + " (byte " + std::to_string(start_) + ")";
    throw Error(file_ + ": " + loc.record + ": " + what, loc);
  }
  const Layout& layout() const { return lay_; }
  int64_t word(std::string_view r, size_t k) const {
    return loadI(reinterpret_cast<const unsigned char*>(r.data()) + k * lay_.word, lay_.word, lay_.big);
  }

 private:
  std::string_view b_;
  Layout lay_;
  std::string file_;
  size_t pos_ = 0, start_ = 0;
  int rec_ = 0;
};

std::vector<NamedMatrix> readBinary(std::string_view bytes, const std::string& file,
                                    const ReadLimits& limits) {
  Layout lay;
  if (!detectLayout(bytes, lay))
    throw Error(file + ": not a binary OUTPUT4 file (no 24-, 40- or 48-byte header record)", SourceLoc{file, 0, 0, {}, "record 1"});
  Records rs(bytes, lay, file);
  std::vector<NamedMatrix> out;
  const size_t W = size_t(lay.word);
  while (!rs.atEnd()) {
    std::string_view r = rs.next();
    if (r.size() < 4 * W + 8 || r.size() > 4 * W + 16) rs.fail("expected a matrix header record");
    Header h;
    h.ncol = rs.word(r, 0); h.nrow = rs.word(r, 1); h.form = rs.word(r, 2); h.type = rs.word(r, 3);
    for (char c : r.substr(4 * W)) if (c > ' ' && c < 127) h.name += c;
    if (h.name.empty()) rs.fail("the header has no matrix name");
    try { checkHeader(h, "OUTPUT4 header", limits); } catch (Error& e) { rs.fail(e.what()); }
    const bool cplx = h.type >= 3;
    const bool single = h.type == 1 || h.type == 3;
    const size_t realBytes = (W == 4 && single) ? 4 : 8;
    const int per = cplx ? 2 : 1;
    std::vector<Entry> es;
    bool sawSparse = false, ended = false;
    while (!rs.atEnd()) {
      r = rs.next();
      if (r.size() < 3 * W) rs.fail("column record shorter than its header");
      const int64_t icol = rs.word(r, 0), irow = rs.word(r, 1), nw = rs.word(r, 2);
      if (nw < 0 || uint64_t(nw) > (r.size() - 3 * W) / W)
        rs.fail("word count " + std::to_string(nw) + " exceeds the record length");
      if (icol > h.ncol) { ended = true; break; }
      if (icol < 1) rs.fail("column number " + std::to_string(icol) + " is out of range");
      const auto* d = reinterpret_cast<const unsigned char*>(r.data()) + 3 * W;
      auto value = [&](const unsigned char* q) {
        return cplx ? std::complex<double>(loadReal(q, int(realBytes), lay.big), loadReal(q + realBytes, int(realBytes), lay.big))
                    : std::complex<double>(loadReal(q, int(realBytes), lay.big));
      };
      const size_t valBytes = realBytes * per;
      if (irow > 0) {
        size_t bytesData = size_t(nw) * W;
        // A writer that counted values instead of words: the record length tells.
        if (r.size() - 3 * W == size_t(nw) * valBytes && valBytes != W) bytesData = size_t(nw) * valBytes;
        if (bytesData % valBytes) rs.fail("data words do not make whole values");
        const int64_t n = int64_t(bytesData / valBytes);
        if (irow > h.nrow || irow - 1 + n > h.nrow) rs.fail("column " + std::to_string(icol) + " runs past row " + std::to_string(h.nrow));
        for (int64_t k = 0; k < n; ++k) es.push_back({irow - 1 + k, icol - 1, value(d + k * valBytes)});
      } else if (irow == 0) {
        sawSparse = true;
        size_t left = size_t(nw);  // words
        const unsigned char* q = d;
        while (left > 0) {
          int64_t row, L;
          if (h.bigmat) {
            if (left < 2) rs.fail("truncated BIGMAT string header");
            const int64_t lp1 = loadI(q, int(W), lay.big);  // L + 1; may be any 64-bit value
            L = lp1 >= 1 && uint64_t(lp1) <= left ? lp1 - 1 : -1;
            row = loadI(q + W, int(W), lay.big);
            q += 2 * W; left -= 2;
          } else {
            int64_t is = loadI(q, int(W), lay.big);
            L = is / 65536 - 1; row = is % 65536;
            q += W; left -= 1;
          }
          if (L < 0 || uint64_t(L) > left || row < 1 || row > h.nrow || (size_t(L) * W) % valBytes)
            rs.fail("string header announces " + std::to_string(L) + " words at row " + std::to_string(row) + " (" + std::to_string(left) + " words left)");
          const int64_t n = int64_t(size_t(L) * W / valBytes);
          if (row - 1 + n > h.nrow) rs.fail("string runs past row " + std::to_string(h.nrow));
          for (int64_t k = 0; k < n; ++k) es.push_back({row - 1 + k, icol - 1, value(q + k * valBytes)});
          q += size_t(L) * W;
          left -= size_t(L);
        }
      } else {
        rs.fail("negative first row");
      }
    }
    if (!ended) rs.fail("matrix " + h.name + " has no end record (ICOL = NCOL + 1)");
    try {
      out.push_back(finish(h, es, sawSparse, limits, file));
    } catch (Error& e) { rs.fail(e.what()); }
  }
  return out;
}

}  // namespace

bool looksLikeBinaryOp4(std::string_view bytes) {
  Layout lay;
  return detectLayout(bytes, lay);
}

bool looksLikeTextOp4(std::string_view bytes) {
  Lines lines(bytes.substr(0, std::min<size_t>(bytes.size(), 4096)), "");
  while (!lines.atEnd()) {
    std::string_view l = lines.get();
    if (detail::trim(l).empty()) continue;
    Header h;
    size_t w;
    return (parseTextHeader(l, h, w) || parseHeader95(l, h)) && h.type >= 1 && h.type <= 4 && h.form >= 0 &&
           h.form <= 9 && h.ncol >= 0;
  }
  return false;
}

std::vector<NamedMatrix> readOp4Bytes(std::string_view bytes, const std::string& fileName,
                                      const ReadLimits& limits) {
  if (looksLikeBinaryOp4(bytes)) return readBinary(bytes, fileName, limits);
  return readText(bytes, fileName, limits);
}

std::vector<NamedMatrix> readOp4(const std::string& path, const ReadLimits& limits) {
  std::string b = detail::readWholeFile(path);
  return readOp4Bytes(b, path, limits);
}

}  // namespace flaps::formats
