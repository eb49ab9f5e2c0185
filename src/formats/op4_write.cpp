// OUTPUT4 writers (text and binary); see op4.h for the layout.
#include <cmath>
#include <cstdio>
#include <cstring>

#include "flaps/formats/op4.h"
#include "util.h"

namespace flaps::formats {
namespace {

// One stored column: runs of consecutive nonzero rows (0-based first row, values).
struct Run { int64_t row; std::vector<std::complex<double>> v; };

std::vector<std::vector<Run>> columnRuns(const NamedMatrix& m, bool dense, int64_t maxRun) {
  std::vector<std::vector<std::pair<int64_t, std::complex<double>>>> cols(size_t(m.cols()));
  detail::forEachNonzero(m.data, [&](Eigen::Index i, Eigen::Index j, std::complex<double> v) {
    cols[size_t(j)].push_back({i, v});
  });
  std::vector<std::vector<Run>> out(cols.size());
  for (size_t j = 0; j < cols.size(); ++j) {
    auto& c = cols[j];
    if (c.empty()) continue;
    if (dense) {  // first to last nonzero, zeros in between included
      Run r{c.front().first, {}};
      r.v.assign(size_t(c.back().first - c.front().first + 1), 0.0);
      for (auto& [i, v] : c) r.v[size_t(i - r.row)] = v;
      out[j].push_back(std::move(r));
      continue;
    }
    for (auto& [i, v] : c) {
      auto& rs = out[j];
      if (!rs.empty() && rs.back().row + int64_t(rs.back().v.size()) == i && int64_t(rs.back().v.size()) < maxRun)
        rs.back().v.push_back(v);
      else
        rs.push_back(Run{i, {v}});
    }
  }
  return out;
}

int typeCode(const NamedMatrix& m) {
  return (m.isComplex() ? 3 : 1) + (m.precision == Precision::Double ? 1 : 0);
}

int formCode(const NamedMatrix& m) {
  if (m.form != kFormUnknown) return m.form;
  return m.rows() == m.cols() ? kSquare : kRectangular;
}

// Fortran 1PEw.d: a bare sign before a three-digit exponent keeps the field width.
std::string fortranE(double v, int digits, int width) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*E", digits, v);
  std::string s(buf);
  size_t e = s.find('E');
  if (e != std::string::npos && s.size() - e - 2 >= 3) s.erase(e, 1);
  if (int(s.size()) < width) s.insert(0, size_t(width) - s.size(), ' ');
  return s;
}

void checkName(const NamedMatrix& m) {
  if (m.name.empty() || m.name.size() > 8)
    throw Error("OUTPUT4 matrix names have 1 to 8 characters: '" + m.name + "'");
}

std::string writeText(const std::vector<NamedMatrix>& ms, const Op4WriteOptions& opt) {
  std::string out;
  char buf[128];
  for (const NamedMatrix& m : ms) {
    checkName(m);
    const bool dbl = m.precision == Precision::Double;
    const int digits = dbl ? 16 : 9, width = digits + 7, perLine = dbl ? 3 : 5;
    const bool cplx = m.isComplex();
    const bool sparse = opt.storage == Op4WriteOptions::Storage::Sparse ||
                        (opt.storage == Op4WriteOptions::Storage::Auto && m.isSparse());
    const bool bigmat = opt.bigmat || m.rows() >= 65536;
    auto number = [&](double v) {
      return fortranE(dbl ? v : detail::roundToFloat(v), digits, width);
    };
    std::snprintf(buf, sizeof buf, "%8lld%8lld%8d%8d%-8s1P,%dE%d.%d\n", (long long)m.cols(),
                  (long long)(bigmat ? -m.rows() : m.rows()), formCode(m), typeCode(m),
                  m.name.c_str(), perLine, width, digits);
    out += buf;
    auto values = [&](const std::vector<std::complex<double>>& v) {
      int k = 0;
      for (auto& z : v) {
        for (int part = 0; part < (cplx ? 2 : 1); ++part) {
          out += number(part ? z.imag() : z.real());
          if (++k == perLine) { out += '\n'; k = 0; }
        }
      }
      if (k) out += '\n';
    };
    // Sparse columns count words as NASTRAN does (a double is two words, in NW and in L);
    // short strings keep IS = IROW + 65536 (L + 1) within an 8-digit field.
    const int per = cplx ? 2 : 1;
    const long long wordsPerValue = per * (dbl ? 2 : 1);
    auto runs = columnRuns(m, !sparse, sparse && !bigmat ? 1000 / wordsPerValue : int64_t(1) << 40);
    for (size_t j = 0; j < runs.size(); ++j) {
      if (runs[j].empty()) continue;
      if (!sparse) {
        const Run& r = runs[j][0];
        std::snprintf(buf, sizeof buf, "%8zu%8lld%8lld\n", j + 1, (long long)(r.row + 1), (long long)(per * r.v.size()));
        out += buf;
        values(r.v);
        continue;
      }
      long long nw = 0;
      for (const Run& r : runs[j]) nw += (bigmat ? 2 : 1) + wordsPerValue * (long long)r.v.size();
      std::snprintf(buf, sizeof buf, "%8zu%8d%8lld\n", j + 1, 0, nw);
      out += buf;
      for (const Run& r : runs[j]) {
        const long long L = wordsPerValue * (long long)r.v.size();
        if (bigmat) std::snprintf(buf, sizeof buf, "%8lld%8lld\n", L + 1, (long long)(r.row + 1));
        else std::snprintf(buf, sizeof buf, "%8lld\n", (long long)(r.row + 1) + 65536LL * (L + 1));
        out += buf;
        values(r.v);
      }
    }
    std::snprintf(buf, sizeof buf, "%8lld%8d%8d\n", (long long)m.cols() + 1, 1, 1);
    out += buf;
    out += number(0.0) + "\n";
  }
  return out;
}

class BinOut {
 public:
  BinOut(bool big, int word) : big_(big), word_(word) {}
  void putU(uint64_t v, int n) {
    for (int k = 0; k < n; ++k) {
      int shift = big_ ? 8 * (n - 1 - k) : 8 * k;
      rec_ += char((v >> shift) & 0xff);
    }
  }
  void putInt(int64_t v) { putU(uint64_t(v), word_); }
  void putReal(double v, bool single) {
    if (single) { float f = float(v); uint32_t u; std::memcpy(&u, &f, 4); putU(u, 4); }
    else { uint64_t u; std::memcpy(&u, &v, 8); putU(u, 8); }
  }
  void putBytes(const std::string& s) { rec_ += s; }
  void endRecord(std::string& out) {
    std::string marker;
    const uint64_t n = rec_.size();
    for (int k = 0; k < word_; ++k) {
      int shift = big_ ? 8 * (word_ - 1 - k) : 8 * k;
      marker += char((n >> shift) & 0xff);
    }
    out += marker;
    out += rec_;
    out += marker;
    rec_.clear();
  }

 private:
  bool big_;
  int word_;
  std::string rec_;
};

std::string writeBinary(const std::vector<NamedMatrix>& ms, const Op4WriteOptions& opt) {
  if (opt.intBytes != 4 && opt.intBytes != 8)
    throw Error("OUTPUT4 binary integers are 4 or 8 bytes, not " + std::to_string(opt.intBytes));
  const int W = opt.intBytes;
  std::string out;
  BinOut b(opt.bigEndian, W);
  for (const NamedMatrix& m : ms) {
    checkName(m);
    const bool cplx = m.isComplex();
    // 64-bit files hold every real in an 8-byte word; single precision is then rounded only.
    const bool toFloat = m.precision == Precision::Single;
    const bool single = toFloat && W == 4;
    const int realBytes = single ? 4 : 8;
    const int wordsPerValue = (cplx ? 2 : 1) * realBytes / W;
    const bool sparse = opt.storage == Op4WriteOptions::Storage::Sparse ||
                        (opt.storage == Op4WriteOptions::Storage::Auto && m.isSparse());
    const bool bigmat = opt.bigmat || m.rows() >= 65536;
    b.putInt(m.cols());
    b.putInt(bigmat ? -m.rows() : m.rows());
    b.putInt(formCode(m));
    b.putInt(typeCode(m));
    std::string nm = m.name;
    nm.resize(8, ' ');
    b.putBytes(nm);
    b.endRecord(out);
    auto values = [&](const std::vector<std::complex<double>>& v) {
      for (auto& z : v) {
        b.putReal(toFloat ? detail::roundToFloat(z.real()) : z.real(), single);
        if (cplx) b.putReal(toFloat ? detail::roundToFloat(z.imag()) : z.imag(), single);
      }
    };
    auto runs = columnRuns(m, !sparse, bigmat ? int64_t(1) << 40 : 16000 / wordsPerValue);
    for (size_t j = 0; j < runs.size(); ++j) {
      if (runs[j].empty()) continue;
      b.putInt(int64_t(j) + 1);
      if (!sparse) {
        const Run& r = runs[j][0];
        b.putInt(r.row + 1);
        b.putInt(int64_t(r.v.size()) * wordsPerValue);
        values(r.v);
      } else {
        int64_t nw = 0;
        for (const Run& r : runs[j]) nw += (bigmat ? 2 : 1) + int64_t(r.v.size()) * wordsPerValue;
        b.putInt(0);
        b.putInt(nw);
        for (const Run& r : runs[j]) {
          const int64_t L = int64_t(r.v.size()) * wordsPerValue;
          if (bigmat) { b.putInt(L + 1); b.putInt(r.row + 1); }
          else b.putInt(r.row + 1 + 65536 * (L + 1));
          values(r.v);
        }
      }
      b.endRecord(out);
    }
    b.putInt(m.cols() + 1);
    b.putInt(1);
    b.putInt(realBytes / W);
    b.putReal(0.0, single);
    b.endRecord(out);
  }
  return out;
}

}  // namespace

std::string writeOp4Bytes(const std::vector<NamedMatrix>& matrices, const Op4WriteOptions& opt) {
  return opt.binary ? writeBinary(matrices, opt) : writeText(matrices, opt);
}

void writeOp4(const std::string& path, const std::vector<NamedMatrix>& matrices,
              const Op4WriteOptions& opt) {
  detail::writeWholeFile(path, writeOp4Bytes(matrices, opt));
}

}  // namespace flaps::formats
