// Universal-file reader and writer; see universal.h.
#include "flaps/formats/universal.h"

#include <cmath>
#include <cstdio>
#include <map>

#include "util.h"

namespace flaps::formats {
namespace {

using detail::trim;

bool isDelimiter(std::string_view l) {
  while (!l.empty() && (l.back() == ' ' || l.back() == '\t')) l.remove_suffix(1);
  return l.size() <= 6 && trim(l) == "-1";
}

// One dataset: its number and the lines (numbers in the file) between the delimiters.
struct Dataset {
  int64_t number = 0;
  int firstLine = 0;  // 1-based line of the first content line
  std::vector<std::string_view> lines;
};

class Reader {
 public:
  Reader(const Dataset& d, const detail::Lines& all) : d_(d), all_(all) {}
  bool atEnd() const { return k_ >= d_.lines.size(); }
  std::string_view line(const char* what) {
    if (atEnd()) fail(std::string("the dataset ends where ") + what + " was expected");
    return d_.lines[k_++];
  }
  // The integers of one line: I10 fields, or blank-separated when wider.
  std::vector<int64_t> lineInts(const char* what) {
    std::string_view l = line(what);
    std::vector<int64_t> v;
    bool ok = true;
    for (auto t : detail::splitNumbers(l)) {
      int64_t x;
      if (!detail::parseInt(t, x)) { ok = false; break; }
      v.push_back(x);
    }
    if (ok) return v;
    v.clear();
    for (size_t p = 0; p < l.size(); p += 10) {
      int64_t x;
      if (trim(l.substr(p, 10)).empty()) continue;
      if (!detail::parseInt(l.substr(p, 10), x)) fail(std::string(what) + ": '" + std::string(trim(l.substr(p, 10))) + "' is not an integer");
      v.push_back(x);
    }
    return v;
  }
  // Integers of the next lines until `n` are read.
  std::vector<int64_t> ints(size_t n, const char* what) {
    std::vector<int64_t> v;
    while (v.size() < n) {
      auto more = lineInts(what);
      if (more.empty()) fail(std::string("expected ") + what);
      v.insert(v.end(), more.begin(), more.end());
    }
    if (v.size() > n) fail(std::string("too many integers for ") + what);
    return v;
  }
  std::vector<double> reals(size_t n, const char* what) {
    std::vector<double> v;
    while (v.size() < n) {
      std::string_view l = line(what);
      size_t before = v.size();
      for (auto t : detail::splitNumbers(l)) {
        double x;
        if (!detail::parseReal(t, x)) fail(std::string(what) + ": '" + std::string(t) + "' is not a number");
        v.push_back(x);
      }
      if (v.size() == before) fail(std::string("expected ") + what);
    }
    if (v.size() > n) fail(std::string("too many values for ") + what);
    return v;
  }
  [[noreturn]] void fail(const std::string& what) const {
    int ln = d_.firstLine + int(k_ == 0 ? 0 : k_ - 1);
    all_.failAtLine(ln, "dataset " + std::to_string(d_.number) + ": " + what);
  }
  size_t remainingLines() const { return d_.lines.size() - k_; }

 private:
  const Dataset& d_;
  const detail::Lines& all_;
  size_t k_ = 0;
};

std::vector<Dataset> datasets(detail::Lines& ls) {
  std::vector<Dataset> out;
  while (!ls.atEnd()) {
    std::string_view l = ls.get();
    if (trim(l).empty()) continue;
    if (!isDelimiter(l)) ls.fail("expected a dataset delimiter '    -1'");
    // Tolerate a stray delimiter (empty dataset) and trailing blank lines.
    while (!ls.atEnd() && trim(ls.peek()).empty()) ls.get();
    if (ls.atEnd()) break;
    std::string_view numLine = ls.get();
    if (isDelimiter(numLine)) { ls.unget(); continue; }
    Dataset d;
    auto tok = detail::splitNumbers(numLine);
    if (tok.empty() || !detail::parseInt(tok[0].substr(0, std::min<size_t>(tok[0].size(), 6)), d.number))
      ls.fail("expected a dataset number after the delimiter");
    if (tok.size() > 1 && detail::upper(tok[1]) == "B") ls.fail("binary universal datasets are not supported");
    d.firstLine = ls.lineNo() + 1;
    bool closed = false;
    while (!ls.atEnd()) {
      std::string_view c = ls.get();
      if (isDelimiter(c)) { closed = true; break; }
      d.lines.push_back(c);
    }
    if (!closed) ls.failAtLine(d.firstLine - 1, "dataset " + std::to_string(d.number) + " has no closing '    -1'");
    out.push_back(std::move(d));
  }
  return out;
}

void addPolyline(std::vector<int64_t>& c, std::initializer_list<int64_t> ids) {
  for (int64_t id : ids) c.push_back(id);
  c.push_back(0);
}

void elementOutline(std::vector<int64_t>& c, int64_t fe, const std::vector<int64_t>& n) {
  auto N = [&](size_t k) { return n[k]; };
  const size_t k = n.size();
  if (fe == 111 && k == 4) { addPolyline(c, {N(0), N(1), N(2), N(0), N(3), N(1)}); addPolyline(c, {N(2), N(3)}); return; }
  if (fe == 112 && k == 6) {
    addPolyline(c, {N(0), N(1), N(2), N(0), N(3), N(4), N(5), N(3)});
    addPolyline(c, {N(1), N(4)}); addPolyline(c, {N(2), N(5)}); return;
  }
  if (fe == 115 && k == 8) {
    addPolyline(c, {N(0), N(1), N(2), N(3), N(0), N(4), N(5), N(6), N(7), N(4)});
    addPolyline(c, {N(1), N(5)}); addPolyline(c, {N(2), N(6)}); addPolyline(c, {N(3), N(7)}); return;
  }
  const bool face = fe >= 41 && fe <= 96 && k >= 3;
  for (int64_t id : n) c.push_back(id);
  if (face) c.push_back(n[0]);
  c.push_back(0);
}

bool isBeam(int64_t fe) { return fe == 11 || fe == 21 || fe == 22 || fe == 23 || fe == 24; }

}  // namespace

bool looksLikeUniversal(std::string_view text) {
  detail::Lines ls(text.substr(0, std::min<size_t>(text.size(), 4096)), "");
  while (!ls.atEnd()) {
    std::string_view l = ls.get();
    if (trim(l).empty()) continue;
    if (!isDelimiter(l) || ls.atEnd()) return false;
    auto tok = detail::splitNumbers(ls.get());
    int64_t n;
    return !tok.empty() && detail::parseInt(tok[0], n) && n > 0;
  }
  return false;
}

NodalSet readUniversalText(std::string_view text, const std::string& file,
                           const UniversalReadOptions& opt) {
  detail::Lines ls(text, file);
  NodalSet set;
  std::map<int64_t, size_t> nodeIndex;
  auto putNode = [&](const Node& n) {
    auto [it, fresh] = nodeIndex.emplace(n.id, set.nodes.size());
    if (fresh) set.nodes.push_back(n);
    else set.nodes[it->second] = n;
  };
  struct Mode { std::map<size_t, std::complex<double>> values; };
  std::vector<Mode> modes;
  std::map<Freedom, size_t> freedomIndex;
  bool complexModes = false;
  for (const Dataset& d : datasets(ls)) {
    Reader r(d, ls);
    switch (d.number) {
      case 15:
        while (!r.atEnd()) {
          std::string_view l = r.line("a node record");
          if (trim(l).empty()) continue;
          auto tok = detail::splitNumbers(l);
          if (tok.size() != 7) r.fail("a node record has label, 3 coordinate-system/colour fields and x y z");
          Node n;
          int64_t iv[4];
          double xv[3];
          for (int k = 0; k < 4; ++k) if (!detail::parseInt(tok[k], iv[k])) r.fail("bad integer '" + std::string(tok[k]) + "'");
          for (int k = 0; k < 3; ++k) if (!detail::parseReal(tok[4 + k], xv[k])) r.fail("bad coordinate '" + std::string(tok[4 + k]) + "'");
          n.id = iv[0]; n.defCs = int(iv[1]); n.dispCs = int(iv[2]); n.color = int(iv[3]);
          n.x = xv[0]; n.y = xv[1]; n.z = xv[2];
          if (n.id <= 0) r.fail("node labels are positive");
          putNode(n);
        }
        break;
      case 2411:
        while (!r.atEnd()) {
          auto iv = r.ints(4, "node label, coordinate systems and colour");
          auto xv = r.reals(3, "node coordinates");
          Node n;
          n.id = iv[0]; n.defCs = int(iv[1]); n.dispCs = int(iv[2]); n.color = int(iv[3]);
          n.x = xv[0]; n.y = xv[1]; n.z = xv[2];
          if (n.id <= 0) r.fail("node labels are positive");
          putNode(n);
        }
        break;
      case 2412:
        while (!r.atEnd()) {
          auto h = r.ints(6, "element label, descriptor, properties, colour and node count");
          const int64_t fe = h[1], nn = h[5];
          if (nn < 1 || nn > 4096) r.fail("element node count " + std::to_string(nn) + " is out of range");
          if (isBeam(fe)) r.ints(3, "beam orientation and cross sections");
          auto nodes = r.ints(size_t(nn), "element nodes");
          elementOutline(set.connectivity, fe, nodes);
        }
        break;
      case 82:
        while (!r.atEnd()) {
          auto h = r.ints(3, "trace line number, node count and colour");
          const int64_t nn = h[1];
          if (nn < 0 || size_t(nn) > 8 * r.remainingLines() + 8) r.fail("trace line node count " + std::to_string(nn) + " is more than the dataset holds");
          r.line("the trace line identification");
          auto nodes = r.ints(size_t(nn), "trace line nodes");
          for (int64_t id : nodes) {
            if (id < 0) r.fail("negative node label in a trace line");
            set.connectivity.push_back(id);
          }
          if (set.connectivity.empty() || set.connectivity.back() != 0) set.connectivity.push_back(0);
        }
        break;
      case 164: {
        auto code = r.line("the units code");
        int64_t c = 0;
        if (!detail::parseInt(code.substr(0, std::min<size_t>(code.size(), 10)), c)) r.fail("expected the units code (I10)");
        set.units.present = true;
        set.units.code = int(c);
        set.units.description = code.size() > 10 ? std::string(trim(code.substr(10, 20))) : std::string();
        std::vector<double> f;
        while (!r.atEnd() && f.size() < 4) {
          for (auto t : detail::splitNumbers(r.line("unit factors"))) {
            double x;
            if (!detail::parseReal(t, x)) r.fail("unit factor '" + std::string(t) + "' is not a number");
            f.push_back(x);
          }
        }
        if (f.size() < 3) r.fail("expected the length, force and temperature factors");
        if (!(f[0] > 0) || !(f[1] > 0) || !(f[2] > 0)) r.fail("unit factors must be positive");
        set.units.length = f[0]; set.units.force = f[1]; set.units.temperature = f[2];
        if (f.size() > 3) set.units.temperatureOffset = f[3];
        break;
      }
      case 55: {
        for (int k = 0; k < 5; ++k) r.line("an identification line");
        auto h = r.ints(6, "model type, analysis type, data characteristic, specific type, data type, values per node");
        const int64_t analysis = h[1], dtype = h[4], ndv = h[5];
        const bool cplx = dtype == 5 || dtype == 6;
        if (!cplx && dtype != 2 && dtype != 4) r.fail("data type " + std::to_string(dtype) + " is not 2, 4 (real) or 5, 6 (complex)");
        if (ndv != 1 && ndv != 3 && ndv != 6) r.fail(std::to_string(ndv) + " values per node (1, 3 or 6 expected)");
        auto iv = r.lineInts("the integer and real counts");
        if (iv.size() < 2) r.fail("record 7 starts with the integer and real counts");
        const int64_t nint = iv[0], nreal = iv[1];
        if (nint < 0 || nint > 64 || nreal < 0 || nreal > 64) r.fail("implausible record 7/8 counts");
        if (iv.size() > size_t(2 + nint)) r.fail("record 7 has more integers than it announces");
        if (iv.size() < size_t(2 + nint)) {
          auto more = r.ints(size_t(2 + nint) - iv.size(), "analysis-specific integers");
          iv.insert(iv.end(), more.begin(), more.end());
        }
        auto rv = r.reals(size_t(nreal), "analysis-specific reals");
        complexModes |= cplx;
        Mode mode;
        double freq = 0;
        std::complex<double> eig;
        if (analysis == 3 || analysis == 7) {
          if (nreal >= 2) eig = {rv[0], rv[1]};
          freq = std::abs(eig.imag()) / (2 * M_PI);
        } else if (nreal >= 1) {
          freq = rv[0];
        }
        set.modeNumbers.push_back(nint >= 2 ? iv[3] : int64_t(modes.size() + 1));
        set.frequencies.push_back(freq);
        set.eigenvalues.push_back(eig);
        const int per = cplx ? 2 : 1;
        while (!r.atEnd()) {
          std::string_view nl = r.line("a node number");
          if (trim(nl).empty()) continue;
          int64_t node;
          auto tok = detail::splitNumbers(nl);
          if (tok.size() != 1 || !detail::parseInt(tok[0], node) || node <= 0) r.fail("expected a node number (I10)");
          auto v = r.reals(size_t(ndv * per), "nodal values");
          for (int64_t k = 0; k < ndv; ++k) {
            Freedom f{node, ndv == 1 ? 0 : int(k + 1)};
            auto [it, fresh] = freedomIndex.emplace(f, set.freedoms.size());
            if (fresh) set.freedoms.push_back(f);
            mode.values[it->second] = cplx ? std::complex<double>(v[2 * k], v[2 * k + 1]) : std::complex<double>(v[k]);
          }
        }
        modes.push_back(std::move(mode));
        break;
      }
      default:
        break;
    }
  }
  // Units: SI = file / factor; target = SI * targetPerSI.
  if (opt.applyUnits && set.units.present) set.lengthScale = opt.targetLengthPerMeter / set.units.length;
  const double s = set.lengthScale;
  for (Node& n : set.nodes) { n.x *= s; n.y *= s; n.z *= s; }
  const int64_t nf = int64_t(set.freedoms.size()), nm = int64_t(modes.size());
  auto scaleOf = [&](size_t row) { int dof = set.freedoms[row].dof; return (dof >= 1 && dof <= 3) ? s : 1.0; };
  if (complexModes) {
    ComplexDense m = ComplexDense::Zero(nf, nm);
    for (int64_t j = 0; j < nm; ++j)
      for (auto& [i, v] : modes[size_t(j)].values) m(int64_t(i), j) = v * scaleOf(i);
    set.modes = std::move(m);
  } else {
    RealDense m = RealDense::Zero(nf, nm);
    for (int64_t j = 0; j < nm; ++j)
      for (auto& [i, v] : modes[size_t(j)].values) m(int64_t(i), j) = v.real() * scaleOf(i);
    set.modes = std::move(m);
    set.eigenvalues.clear();
  }
  return set;
}

NodalSet readUniversal(const std::string& path, const UniversalReadOptions& opt) {
  std::string t = detail::readWholeFile(path);
  return readUniversalText(t, path, opt);
}

std::vector<NamedMatrix> nodalSetMatrices(const NodalSet& set, int n) {
  std::vector<NamedMatrix> out;
  const std::string tag = ",set=" + std::to_string(n);
  if (!set.nodes.empty()) {
    RealDense m(int64_t(set.nodes.size()), 5);
    for (size_t k = 0; k < set.nodes.size(); ++k) {
      const Node& p = set.nodes[k];
      m.row(int64_t(k)) << double(p.id), p.x, p.y, p.z, double(p.defCs);
    }
    out.push_back(namedMatrix("nodes" + tag, m));
  }
  if (!set.freedoms.empty()) {
    RealDense f(int64_t(set.freedoms.size()), 2);
    for (size_t k = 0; k < set.freedoms.size(); ++k) f.row(int64_t(k)) << double(set.freedoms[k].node), double(set.freedoms[k].dof);
    out.push_back(namedMatrix("freedoms" + tag, f));
    NamedMatrix m = namedMatrix("modes" + tag, set.modes);
    m.rowLabels = set.freedoms;
    out.push_back(std::move(m));
    RealDense q(int64_t(set.frequencies.size()), 1);
    for (size_t k = 0; k < set.frequencies.size(); ++k) q(int64_t(k), 0) = set.frequencies[k];
    out.push_back(namedMatrix("freqs" + tag, q));
  }
  if (!set.connectivity.empty()) {
    RealDense c(int64_t(set.connectivity.size()), 1);
    for (size_t k = 0; k < set.connectivity.size(); ++k) c(int64_t(k), 0) = double(set.connectivity[k]);
    out.push_back(namedMatrix("connectivity" + tag, c));
  }
  return out;
}

namespace {

class Out {
 public:
  explicit Out(bool full) : full_(full) {}
  void delim() { s_ += "    -1\n"; }
  void line(const std::string& l) { s_ += l + "\n"; }
  void ints(const std::vector<int64_t>& v, size_t per = 8) {
    char b[32];
    for (size_t k = 0; k < v.size(); ++k) {
      std::snprintf(b, sizeof b, "%10lld", (long long)v[k]);
      s_ += b;
      if ((k + 1) % per == 0 || k + 1 == v.size()) s_ += "\n";
    }
  }
  std::string real(double x, bool wideOk = true) const {
    char b[40];
    if (full_ && wideOk) std::snprintf(b, sizeof b, "%25.16E", x);
    else std::snprintf(b, sizeof b, "%13.5E", x);
    return b;
  }
  void reals(const std::vector<double>& v) {
    const size_t per = full_ ? 3 : 6;
    for (size_t k = 0; k < v.size(); ++k) {
      s_ += real(v[k]);
      if ((k + 1) % per == 0 || k + 1 == v.size()) s_ += "\n";
    }
  }
  std::string& str() { return s_; }

 private:
  bool full_;
  std::string s_;
};

}  // namespace

std::string writeUniversalText(const NodalSet& set, const UniversalWriteOptions& opt) {
  Out o(opt.fullPrecision);
  char b[160];
  if (!set.nodes.empty()) {
    o.delim();
    o.line("    15");
    for (const Node& n : set.nodes) {
      std::snprintf(b, sizeof b, "%10lld%10d%10d%10d", (long long)n.id, n.defCs, n.dispCs, n.color);
      o.line(b + o.real(n.x) + o.real(n.y) + o.real(n.z));
    }
    o.delim();
  }
  if (!set.connectivity.empty()) {
    o.delim();
    o.line("    82");
    std::vector<int64_t> c = set.connectivity;
    size_t p = 0, line = 1;
    while (p < c.size()) {
      std::vector<int64_t> chunk;
      while (p < c.size() && chunk.size() < 250) chunk.push_back(c[p++]);
      // A stroke cut between two trace lines continues from its last node.
      if (p < c.size() && chunk.back() != 0 && c[p] != 0) --p;
      std::snprintf(b, sizeof b, "%10zu%10zu%10d", line++, chunk.size(), 0);
      o.line(b);
      o.line("NONE");
      o.ints(chunk);
    }
    o.delim();
  }
  const bool cplx = set.modes.index() == 1;
  const Eigen::Index nm = std::visit([](const auto& m) { return m.cols(); }, set.modes);
  const Eigen::Index nf = std::visit([](const auto& m) { return m.rows(); }, set.modes);
  if (nm > 0 && nf != Eigen::Index(set.freedoms.size()))
    throw Error("universal file: the modes have " + std::to_string(nf) + " rows but there are " + std::to_string(set.freedoms.size()) + " freedoms");
  bool six = false, scalar = true;
  for (const Freedom& f : set.freedoms) { six |= f.dof > 3; scalar &= f.dof == 0; }
  const int ndv = scalar ? 1 : six ? 6 : 3;
  std::vector<int64_t> nodeOrder;
  std::map<int64_t, std::vector<int64_t>> rowsOf;  // node -> rows by dof slot (-1: none)
  for (size_t i = 0; i < set.freedoms.size(); ++i) {
    const Freedom& f = set.freedoms[i];
    auto [it, fresh] = rowsOf.emplace(f.node, std::vector<int64_t>(size_t(ndv), -1));
    if (fresh) nodeOrder.push_back(f.node);
    const int slot = ndv == 1 ? 0 : f.dof - 1;
    if (slot < 0 || slot >= ndv) throw Error("universal file: freedom component " + std::to_string(f.dof) + " cannot be written with " + std::to_string(ndv) + " values per node");
    it->second[size_t(slot)] = int64_t(i);
  }
  for (Eigen::Index j = 0; j < nm; ++j) {
    o.delim();
    o.line("    55");
    o.line(opt.title);
    o.line("NONE");
    o.line("NONE");
    o.line("NONE");
    o.line("NONE");
    const int dtype = cplx ? (opt.fullPrecision ? 6 : 5) : (opt.fullPrecision ? 4 : 2);
    const int64_t modeNo = size_t(j) < set.modeNumbers.size() ? set.modeNumbers[size_t(j)] : j + 1;
    o.ints({1, cplx ? 7 : 2, ndv == 1 ? 1 : ndv == 3 ? 2 : 3, 8, dtype, ndv}, 6);
    const double f = size_t(j) < set.frequencies.size() ? set.frequencies[size_t(j)] : 0.0;
    if (cplx) {
      std::complex<double> e = size_t(j) < set.eigenvalues.size() ? set.eigenvalues[size_t(j)] : std::complex<double>(0, 2 * M_PI * f);
      o.ints({2, 6, 1, modeNo});
      o.reals({e.real(), e.imag(), 0, 0, 0, 0});
    } else {
      o.ints({2, 4, 1, modeNo});
      o.reals({f, 0, 0, 0});
    }
    for (int64_t node : nodeOrder) {
      std::snprintf(b, sizeof b, "%10lld", (long long)node);
      o.line(b);
      std::vector<double> v;
      for (int64_t row : rowsOf[node]) {
        std::complex<double> z = 0;
        if (row >= 0) z = cplx ? std::get<ComplexDense>(set.modes)(row, j) : std::complex<double>(std::get<RealDense>(set.modes)(row, j));
        v.push_back(z.real());
        if (cplx) v.push_back(z.imag());
      }
      o.reals(v);
    }
    o.delim();
  }
  return o.str();
}

void writeUniversal(const std::string& path, const NodalSet& set, const UniversalWriteOptions& opt) {
  detail::writeWholeFile(path, writeUniversalText(set, opt));
}

}  // namespace flaps::formats
