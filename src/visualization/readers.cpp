// Local Matrix Market and Universal-file readers for the viewers (see readers.h).
#include "flaps/visualization/readers.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <unordered_map>

namespace flaps::visualization {

namespace {

std::vector<std::string> readLines(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw Error("cannot open \"" + path + "\"");
  std::vector<std::string> lines;
  std::string l;
  while (std::getline(f, l)) {
    if (!l.empty() && l.back() == '\r') l.pop_back();
    lines.push_back(std::move(l));
  }
  if (f.bad()) throw Error("error reading \"" + path + "\"");
  return lines;
}

Error errAt(const std::string& path, int line, const std::string& text, const std::string& msg) {
  SourceLoc loc;
  loc.file = path;
  loc.line = line;
  loc.lineText = text;
  return Error(msg, loc);
}

std::vector<std::string> words(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> w;
  std::string t;
  while (in >> t) w.push_back(t);
  return w;
}

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Fortran-style reals too (1.0D+00).
bool toDouble(std::string w, double& v) {
  for (auto& c : w)
    if (c == 'd' || c == 'D') c = 'E';
  const char* b = w.data();
  if (*b == '+') ++b;
  auto r = std::from_chars(b, w.data() + w.size(), v);
  return r.ec == std::errc() && r.ptr == w.data() + w.size();
}

bool toLong(const std::string& w, long& v) {
  auto r = std::from_chars(w.data(), w.data() + w.size(), v);
  return r.ec == std::errc() && r.ptr == w.data() + w.size();
}

std::string baseName(const std::string& path) {
  std::string b = path.substr(path.find_last_of('/') + 1);
  auto dot = b.find_last_of('.');
  return dot == std::string::npos || dot == 0 ? b : b.substr(0, dot);
}

}  // namespace

MatrixFile readMatrixMarketLocal(const std::string& path) {
  const auto L = readLines(path);
  if (L.empty()) throw errAt(path, 0, "", "empty Matrix Market file");
  const auto ban = words(lower(L[0]));
  if (ban.size() != 5 || ban[0] != "%%matrixmarket" || ban[1] != "matrix")
    throw errAt(path, 1, L[0], "not a Matrix Market file (expected \"%%MatrixMarket matrix ...\")");
  const std::string& layout = ban[2], field = ban[3], sym = ban[4];
  if (layout != "coordinate" && layout != "array") throw errAt(path, 1, L[0], "unknown layout " + layout);
  if (field != "real" && field != "double" && field != "integer" && field != "complex" && field != "pattern")
    throw errAt(path, 1, L[0], "unknown field " + field);
  if (sym != "general" && sym != "symmetric" && sym != "skew-symmetric" && sym != "hermitian")
    throw errAt(path, 1, L[0], "unknown symmetry " + sym);
  if (layout == "array" && field == "pattern") throw errAt(path, 1, L[0], "array layout cannot be pattern");
  MatrixFile mf;
  mf.id = baseName(path);
  mf.complex = field == "complex";
  size_t i = 1;
  for (; i < L.size(); ++i) {
    const std::string& l = L[i];
    if (l.rfind("%", 0) == 0) {
      auto p = l.find("mid:");
      if (p != std::string::npos && l.find_first_not_of("% \t") == p) {
        auto w = l.substr(p + 4);
        w.erase(0, w.find_first_not_of(" \t"));
        w.erase(w.find_last_not_of(" \t") + 1);
        if (!w.empty()) mf.id = w;
      }
      continue;
    }
    if (words(l).empty()) continue;
    break;
  }
  if (i >= L.size()) throw errAt(path, static_cast<int>(L.size()), "", "Matrix Market file has no size line");
  const auto sz = words(L[i]);
  long R = 0, C = 0, nnz = 0;
  const bool coord = layout == "coordinate";
  if (sz.size() != (coord ? 3u : 2u) || !toLong(sz[0], R) || !toLong(sz[1], C) || (coord && !toLong(sz[2], nnz)) ||
      R < 0 || C < 0 || nnz < 0)
    throw errAt(path, static_cast<int>(i + 1), L[i], "bad size line");
  if (static_cast<double>(R) * static_cast<double>(C) > 2e8)
    throw errAt(path, static_cast<int>(i + 1), L[i], "matrix too large to view densely");
  if (sym != "general" && R != C) throw errAt(path, static_cast<int>(i + 1), L[i], sym + " matrix must be square");
  mf.values = Eigen::MatrixXcd::Zero(R, C);
  const size_t perEntry = (coord ? 2 : 0) + (field == "pattern" ? 0 : field == "complex" ? 2 : 1);
  // Entries in order (array: column-major; lower triangle for the symmetric kinds).
  std::vector<std::pair<long, long>> arrayPos;
  if (!coord)
    for (long c = 0; c < C; ++c)
      for (long r = (sym == "general" ? 0 : sym == "skew-symmetric" ? c + 1 : c); r < R; ++r)
        arrayPos.emplace_back(r, c);
  const size_t want = coord ? static_cast<size_t>(nnz) : arrayPos.size();
  size_t got = 0;
  for (++i; i < L.size() && got < want; ++i) {
    const auto w = words(L[i]);
    if (w.empty() || L[i][0] == '%') continue;
    if (w.size() != perEntry)
      throw errAt(path, static_cast<int>(i + 1), L[i], "expected " + std::to_string(perEntry) + " fields");
    long r = 0, c = 0;
    size_t k = 0;
    if (coord) {
      if (!toLong(w[0], r) || !toLong(w[1], c) || r < 1 || c < 1 || r > R || c > C)
        throw errAt(path, static_cast<int>(i + 1), L[i], "row/column index out of range");
      --r;
      --c;
      k = 2;
    } else {
      r = arrayPos[got].first;
      c = arrayPos[got].second;
    }
    double re = 1, im = 0;
    if (field != "pattern" && !toDouble(w[k], re)) throw errAt(path, static_cast<int>(i + 1), L[i], "bad number " + w[k]);
    if (field == "complex" && !toDouble(w[k + 1], im))
      throw errAt(path, static_cast<int>(i + 1), L[i], "bad number " + w[k + 1]);
    const std::complex<double> v(re, im);
    mf.values(r, c) += v;
    if (r != c) {
      if (sym == "symmetric") mf.values(c, r) += v;
      else if (sym == "skew-symmetric") mf.values(c, r) -= v;
      else if (sym == "hermitian") mf.values(c, r) += std::conj(v);
    }
    ++got;
  }
  if (got < want)
    throw errAt(path, static_cast<int>(L.size()), "", "Matrix Market file ends after " + std::to_string(got) +
                                                           " of " + std::to_string(want) + " entries");
  return mf;
}

// ---------------------------------------------------------------- Universal files
namespace {

struct Dataset {
  int type = 0;
  size_t first = 0;  // index of its first line after the type line
  size_t end = 0;    // index of the closing -1 line
};

bool isDelimiter(const std::string& l) {
  auto w = words(l);
  return w.size() == 1 && w[0] == "-1";
}

// Sequential numeric tokens over a line range, with line numbers for messages.
class Tokens {
 public:
  Tokens(const std::vector<std::string>& L, size_t from, size_t to, const std::string& path)
      : L_(L), line_(from), to_(to), path_(path) {}
  bool more() {
    while (pos_ >= cur_.size()) {
      if (line_ >= to_) return false;
      cur_ = words(L_[line_++]);
      pos_ = 0;
    }
    return true;
  }
  double real() {
    double v = 0;
    if (!more()) throw fail("unexpected end of dataset");
    if (!toDouble(cur_[pos_], v)) throw fail("\"" + cur_[pos_] + "\" is not a number");
    ++pos_;
    return v;
  }
  long integer() {
    long v = 0;
    if (!more()) throw fail("unexpected end of dataset");
    if (!toLong(cur_[pos_], v)) throw fail("\"" + cur_[pos_] + "\" is not an integer");
    ++pos_;
    return v;
  }
  // Skip the rest of the current line and return the next one as text.
  std::string textLine() {
    pos_ = cur_.size();
    if (line_ >= to_) throw fail("unexpected end of dataset");
    return L_[line_++];
  }
  Error fail(const std::string& msg) const {
    const size_t ln = line_ == 0 ? 0 : line_ - 1;
    return errAt(path_, static_cast<int>(ln + 1), ln < L_.size() ? L_[ln] : "", "Universal file: " + msg);
  }

 private:
  const std::vector<std::string>& L_;
  size_t line_, to_;
  const std::string& path_;
  std::vector<std::string> cur_;
  size_t pos_ = 0;
};

}  // namespace

UniversalFile readUniversalLocal(const std::string& path) {
  const auto L = readLines(path);
  std::vector<Dataset> sets;
  for (size_t i = 0; i < L.size(); ++i) {
    if (!isDelimiter(L[i])) continue;
    if (i + 1 >= L.size()) break;
    Dataset d;
    const auto w = words(L[i + 1]);
    long t = 0;
    if (w.empty() || !toLong(w[0], t)) throw errAt(path, static_cast<int>(i + 2), L[i + 1], "Universal file: bad dataset number");
    d.type = static_cast<int>(t);
    d.first = i + 2;
    size_t j = d.first;
    while (j < L.size() && !isDelimiter(L[j])) ++j;
    if (j >= L.size()) throw errAt(path, static_cast<int>(i + 2), L[i + 1], "Universal file: dataset " + std::to_string(t) + " has no closing -1");
    d.end = j;
    sets.push_back(d);
    i = j;
  }
  if (sets.empty()) throw errAt(path, 1, L.empty() ? "" : L[0], "not a Universal file (no \"-1\" delimited datasets)");

  UniversalFile uf;
  std::vector<Eigen::Vector3d> xyz;
  std::unordered_map<long, int> idx;
  struct RawMode {
    UniversalMode m;
    std::vector<std::pair<long, Eigen::Vector3cd>> values;
  };
  std::vector<RawMode> raw;
  for (const auto& d : sets) {
    Tokens t(L, d.first, d.end, path);
    if (d.type == 15 || d.type == 2411) {
      while (t.more()) {
        const long id = t.integer();
        t.integer();
        t.integer();
        t.integer();
        // Separate statements: argument evaluation order is unspecified.
        Eigen::Vector3d p;
        p.x() = t.real();
        p.y() = t.real();
        p.z() = t.real();
        if (!idx.emplace(id, static_cast<int>(xyz.size())).second) throw t.fail("node " + std::to_string(id) + " defined twice");
        uf.nodeIds.push_back(id);
        xyz.push_back(p);
      }
    } else if (d.type == 82) {
      while (t.more()) {
        t.integer();  // trace line number
        const long n = t.integer();
        t.integer();  // colour
        if (n < 0 || n > 10000000) throw t.fail("bad number of trace-line nodes");
        t.textLine();  // ID line
        if (!uf.connectivity.empty() && uf.connectivity.back() != 0) uf.connectivity.push_back(0);
        for (long k = 0; k < n; ++k) uf.connectivity.push_back(t.integer());
      }
    } else if (d.type == 55) {
      RawMode r;
      // Records 1-5: ID lines; record 6: model, analysis, characteristic, specific, data type, NDV.
      if (d.end - d.first < 8) throw errAt(path, static_cast<int>(d.first), L[d.first - 1], "Universal file: dataset 55 too short");
      r.m.title = L[d.first];
      r.m.title.erase(r.m.title.find_last_not_of(" \t") + 1);
      r.m.title.erase(0, r.m.title.find_first_not_of(" \t"));
      Tokens h(L, d.first + 5, d.end, path);
      h.integer();
      const long analysis = h.integer();
      const long character = h.integer();
      h.integer();
      const long dataType = h.integer();
      const long ndv = h.integer();
      if (dataType != 2 && dataType != 5 && dataType != 4 && dataType != 6)
        throw h.fail("dataset 55 data type must be real (2, 4) or complex (5, 6)");
      const bool cplx = dataType == 5 || dataType == 6;
      if (ndv < 1 || ndv > 64) throw h.fail("bad number of values per node");
      (void)character;
      const long nint = h.integer(), nreal = h.integer();
      if (nint < 0 || nint > 100 || nreal < 0 || nreal > 100) throw h.fail("bad record 7 of dataset 55");
      std::vector<long> ints;
      for (long k = 0; k < nint; ++k) ints.push_back(h.integer());
      std::vector<double> reals;
      for (long k = 0; k < nreal; ++k) reals.push_back(h.real());
      r.m.number = nint >= 2 ? static_cast<int>(ints[1]) : static_cast<int>(raw.size() + 1);
      if ((analysis == 3 || analysis == 7) && reals.size() >= 2) {
        r.m.sigma = reals[0];
        r.m.omega = reals[1];
      } else if (!reals.empty()) {
        r.m.omega = 2 * M_PI * reals[0];  // normal mode or response: frequency in Hz
      }
      while (h.more()) {
        const long node = h.integer();
        Eigen::Vector3cd v = Eigen::Vector3cd::Zero();
        for (long k = 0; k < ndv; ++k) {
          const double re = h.real(), im = cplx ? h.real() : 0;
          if (k < 3) v(k) = {re, im};
        }
        r.values.emplace_back(node, v);
      }
      raw.push_back(std::move(r));
    }
    // Other datasets (164 units, 2412 elements, ...) are not needed to draw modes.
  }
  uf.nodes.resize(static_cast<Eigen::Index>(xyz.size()), 3);
  for (size_t k = 0; k < xyz.size(); ++k) uf.nodes.row(static_cast<Eigen::Index>(k)) = xyz[k].transpose();
  for (auto& r : raw) {
    r.m.shape = Eigen::MatrixX3cd::Zero(static_cast<Eigen::Index>(xyz.size()), 3);
    for (const auto& [node, v] : r.values) {
      auto it = idx.find(node);
      if (it != idx.end()) r.m.shape.row(it->second) = v.transpose();
    }
    uf.modes.push_back(std::move(r.m));
  }
  return uf;
}

ModeModel modeModel(const UniversalFile& uf, size_t k) {
  if (k >= uf.modes.size())
    throw Error("the Universal file has " + std::to_string(uf.modes.size()) + " modes; mode " +
                std::to_string(k + 1) + " was asked for");
  ModeModel m;
  m.nodes = uf.nodes;
  m.nodeIds = uf.nodeIds;
  // Trace lines may name nodes the file does not define; drop those points (pen up).
  std::unordered_map<long, int> have;
  for (size_t i = 0; i < uf.nodeIds.size(); ++i) have.emplace(uf.nodeIds[i], 0);
  for (long id : uf.connectivity) m.connectivity.push_back(id == 0 || have.count(id) ? id : 0);
  m.shape = uf.modes[k].shape;
  m.sigma = uf.modes[k].sigma;
  m.omega = uf.modes[k].omega;
  m.title = uf.modes[k].title.empty() ? "mode " + std::to_string(uf.modes[k].number) : uf.modes[k].title;
  return m;
}

}  // namespace flaps::visualization
