// DMIG bulk-data reader and writer; see dmig.h.
#include "flaps/formats/dmig.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "util.h"

namespace flaps::formats {
namespace {

using detail::trim;

struct Card {
  std::string key;                   // upper case, without '*'
  std::vector<std::string> fields;   // fields 2, 3, ... of the logical entry
  int line = 0;
};

std::string expandTabs(std::string_view l) {
  std::string r;
  for (char c : l) {
    if (c == '\t') r.append(8 - r.size() % 8, ' ');
    else r += c;
  }
  return r;
}

// Splits one physical line into field 1 and its data fields; returns false for comments.
bool splitLine(std::string_view raw, std::string& f1, std::vector<std::string>& data) {
  std::string l = expandTabs(raw);
  if (size_t d = l.find('$'); d != std::string::npos) l.resize(d);
  if (trim(l).empty()) return false;
  data.clear();
  if (l.find(',') != std::string::npos) {
    std::vector<std::string> tok;
    size_t p = 0;
    while (true) {
      size_t c = l.find(',', p);
      tok.emplace_back(trim(std::string_view(l).substr(p, c == std::string::npos ? std::string::npos : c - p)));
      if (c == std::string::npos) break;
      p = c + 1;
    }
    f1 = detail::upper(tok[0]);
    const bool large = !f1.empty() && f1.back() == '*';
    const size_t n = large ? 4 : 8;
    for (size_t k = 1; k <= n; ++k) data.push_back(k < tok.size() ? tok[k] : std::string());
    return true;
  }
  auto field = [&](size_t b, size_t w) {
    return b >= l.size() ? std::string() : std::string(trim(std::string_view(l).substr(b, w)));
  };
  f1 = detail::upper(field(0, 8));
  const bool large = !f1.empty() && f1.back() == '*';
  if (large) for (size_t k = 0; k < 4; ++k) data.push_back(field(8 + 16 * k, 16));
  else for (size_t k = 1; k <= 8; ++k) data.push_back(field(8 * k, 8));
  return true;
}

std::vector<Card> cards(std::string_view text, const detail::Lines& lines) {
  std::vector<Card> out;
  detail::Lines ls = lines;
  std::string f1;
  std::vector<std::string> data;
  bool inCard = false;
  while (!ls.atEnd()) {
    std::string_view l = ls.get();
    if (!splitLine(l, f1, data)) continue;
    const bool cont = f1.empty() || f1[0] == '+' || f1[0] == '*';
    if (cont) {
      if (inCard) out.back().fields.insert(out.back().fields.end(), data.begin(), data.end());
      continue;
    }
    std::string key = f1;
    if (!key.empty() && key.back() == '*') key.pop_back();
    inCard = key == "DMIG";
    if (key == "ENDDATA") break;
    if (inCard) out.push_back(Card{key, data, ls.lineNo()});
  }
  (void)text;
  return out;
}

struct Term { Freedom col, row; std::complex<double> v; };
struct Pending {
  bool haveHeader = false;
  int64_t ifo = 0, tin = 0, tout = 0, polar = 0, ncol = 0;
  int headerLine = 0;
  std::vector<Term> terms;
};

}  // namespace

bool looksLikeDmig(std::string_view text) {
  detail::Lines ls(text.substr(0, std::min<size_t>(text.size(), 65536)), "");
  std::string f1;
  std::vector<std::string> data;
  while (!ls.atEnd()) {
    if (!splitLine(ls.get(), f1, data)) continue;
    if (f1 == "DMIG" || f1 == "DMIG*") return true;
  }
  return false;
}

std::vector<NamedMatrix> readDmigText(std::string_view text, const std::string& file,
                                      const ReadLimits& limits) {
  detail::Lines lines(text, file);
  std::map<std::string, Pending> mats;
  std::vector<std::string> order;
  for (const Card& c : cards(text, lines)) {
    auto fail = [&](const std::string& what) { lines.failAtLine(c.line, "DMIG: " + what); };
    auto f = [&](size_t k) -> const std::string& {
      static const std::string empty;
      return k < c.fields.size() ? c.fields[k] : empty;
    };
    auto intField = [&](size_t k, const char* what, int64_t dflt) {
      if (f(k).empty()) return dflt;
      int64_t v;
      if (!detail::parseInt(f(k), v)) fail(std::string(what) + " '" + f(k) + "' is not an integer");
      return v;
    };
    auto realField = [&](size_t k, const char* what) {
      if (f(k).empty()) return 0.0;
      double v;
      if (!detail::parseReal(f(k), v)) fail(std::string(what) + " '" + f(k) + "' is not a number");
      return v;
    };
    const std::string name = detail::upper(f(0));
    if (name.empty()) fail("the matrix name (field 2) is blank");
    if (!mats.count(name)) order.push_back(name);
    Pending& p = mats[name];
    const int64_t gj = intField(1, "GJ", -1);
    if (gj < 0) fail("GJ (field 3) is blank or negative");
    if (gj == 0) {
      if (p.haveHeader) fail("second header entry for " + name);
      p.haveHeader = true;
      p.headerLine = c.line;
      p.ifo = intField(2, "IFO", 0);
      p.tin = intField(3, "TIN", 0);
      p.tout = intField(4, "TOUT", 0);
      p.polar = intField(5, "POLAR", 0);
      p.ncol = intField(7, "NCOL", 0);
      if (p.ifo != 1 && p.ifo != 2 && p.ifo != 6 && p.ifo != 9) fail("IFO " + std::to_string(p.ifo) + " is not 1, 2, 6 or 9");
      if (p.tin < 1 || p.tin > 4) fail("TIN " + std::to_string(p.tin) + " is not 1-4");
      if (p.tout < 0 || p.tout > 4) fail("TOUT " + std::to_string(p.tout) + " is not 0-4");
      if (p.polar != 0 && p.polar != 1) fail("POLAR must be 0 or 1");
      if (p.ncol < 0 || p.ncol > limits.maxDimension) fail("NCOL " + std::to_string(p.ncol) + " is out of range");
      continue;
    }
    const int64_t cj = intField(2, "CJ", 0);
    if (cj < 0 || cj > 6) fail("CJ " + std::to_string(cj) + " is not a component 0-6");
    for (size_t k = 4; k < c.fields.size(); k += 4) {
      bool blank = true;
      for (size_t q = k; q < k + 4; ++q) blank = blank && f(q).empty();
      if (blank) continue;
      const int64_t g = intField(k, "G", -1);
      if (g < 1) fail("row grid '" + f(k) + "' must be a positive integer");
      const int64_t ci = intField(k + 1, "C", 0);
      if (ci < 0 || ci > 6) fail("row component " + std::to_string(ci) + " is not 0-6");
      const double a = realField(k + 2, "A"), b = realField(k + 3, "B");
      p.terms.push_back({Freedom{gj, int(cj)}, Freedom{g, int(ci)}, {a, b}});
    }
  }
  std::vector<NamedMatrix> out;
  for (const std::string& name : order) {
    Pending& p = mats[name];
    if (!p.haveHeader) throw Error(file + ": DMIG " + name + " has column entries but no header (GJ = 0) entry", SourceLoc{file, 0, 0, {}, {}});
    auto fail = [&](const std::string& what) { lines.failAtLine(p.headerLine, "DMIG " + name + ": " + what); };
    const int64_t tout = p.tout ? p.tout : p.tin;
    const bool inCplx = p.tin >= 3, outCplx = tout >= 3;
    std::vector<Freedom> rows, cols;
    for (const Term& t : p.terms) rows.push_back(t.row);
    if (p.ifo == 9) {
      for (int64_t j = 1; j <= p.ncol; ++j) cols.push_back({j, 0});
    } else {
      for (const Term& t : p.terms) cols.push_back(t.col);
    }
    if (p.ifo == 1 || p.ifo == 6) {
      rows.insert(rows.end(), cols.begin(), cols.end());
      cols.clear();
    }
    std::sort(rows.begin(), rows.end());
    rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
    if (p.ifo == 1 || p.ifo == 6) cols = rows;
    else if (p.ifo != 9) {
      std::sort(cols.begin(), cols.end());
      cols.erase(std::unique(cols.begin(), cols.end()), cols.end());
    }
    auto index = [](const std::vector<Freedom>& v, const Freedom& f) {
      return int64_t(std::lower_bound(v.begin(), v.end(), f) - v.begin());
    };
    const int64_t nr = int64_t(rows.size()), nc = int64_t(cols.size());
    const bool preferSparse = int64_t(p.terms.size()) * (p.ifo == 6 ? 2 : 1) * 10 < nr * nc;
    detail::Assembler a(nr, nc, outCplx, limits, file + ": DMIG " + name);
    for (const Term& t : p.terms) {
      std::complex<double> v = t.v;
      if (!inCplx) v = t.v.real();
      else if (p.polar) v = std::polar(t.v.real(), t.v.imag() * M_PI / 180.0);
      if (!outCplx) v = v.real();
      const int64_t i = index(rows, t.row);
      int64_t j;
      if (p.ifo == 9) {
        if (t.col.node > p.ncol || t.col.dof != 0) fail("column " + std::to_string(t.col.node) + " is outside 1..NCOL (" + std::to_string(p.ncol) + ") with CJ 0");
        j = t.col.node - 1;
      } else {
        j = index(cols, t.col);
      }
      a.add(i, j, v);
      if (p.ifo == 6 && i != j) a.add(j, i, v);
    }
    NamedMatrix m;
    m.name = name;
    m.data = a.build(preferSparse);
    m.form = p.ifo == 6 ? kSymmetric : p.ifo == 1 ? kSquare : kRectangular;
    m.precision = (tout == 1 || tout == 3) ? Precision::Single : Precision::Double;
    m.rowLabels = rows;
    m.colLabels = cols;
    out.push_back(std::move(m));
  }
  return out;
}

std::vector<NamedMatrix> readDmig(const std::string& path, const ReadLimits& limits) {
  std::string t = detail::readWholeFile(path);
  return readDmigText(t, path, limits);
}

namespace {

std::string freeReal(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s(buf);
  if (s.find_first_of(".ni") == std::string::npos) {  // NASTRAN needs a point in a real field
    size_t e = s.find('e');
    if (e == std::string::npos) s += '.';
    else s.insert(e, ".");
  }
  return s;
}

std::string largeReal(double v) {
  char buf[40];
  for (int d = 9; d >= 6; --d) {
    std::snprintf(buf, sizeof buf, "%.*E", d, v);
    std::string s(buf);
    if (s.size() > 16) s.erase(s.find('E'), 1);
    if (s.size() <= 16) return s;
  }
  return buf;
}

class CardWriter {
 public:
  CardWriter(std::string& out, bool free) : out_(out), free_(free) {}
  void card(const std::vector<std::string>& fields) {  // fields 2.. of one entry
    if (free_) {
      out_ += "DMIG";
      for (size_t k = 0; k < fields.size(); ++k) {
        if (k > 0 && k % 8 == 0) out_ += "\n";
        out_ += "," + fields[k];
      }
      out_ += "\n";
      return;
    }
    char buf[32];
    for (size_t k = 0; k < fields.size(); k += 4) {
      out_ += k == 0 ? "DMIG*   " : "*       ";
      for (size_t q = k; q < k + 4; ++q) {
        std::snprintf(buf, sizeof buf, "%-16s", q < fields.size() ? fields[q].c_str() : "");
        out_ += buf;
      }
      while (!out_.empty() && out_.back() == ' ') out_.pop_back();
      out_ += "\n";
    }
  }
 private:
  std::string& out_;
  bool free_;
};

}  // namespace

std::string writeDmigText(const std::vector<NamedMatrix>& ms, const DmigWriteOptions& opt) {
  std::string out;
  const bool free = opt.style == DmigWriteOptions::Style::Free;
  CardWriter w(out, free);
  auto real = [&](double v) { return free ? freeReal(v) : largeReal(v); };
  for (const NamedMatrix& m : ms) {
    if (m.name.empty() || m.name.size() > 8 || m.name.find_first_of(" ,$*") != std::string::npos)
      throw Error("DMIG matrix names have 1 to 8 characters and no blanks or commas: '" + m.name + "'");
    std::vector<Freedom> rl = m.rowLabels, cl = m.colLabels;
    if (rl.empty()) for (int64_t i = 0; i < m.rows(); ++i) rl.push_back({i + 1, 0});
    if (cl.empty()) for (int64_t j = 0; j < m.cols(); ++j) cl.push_back({j + 1, 0});
    if (int64_t(rl.size()) != m.rows() || int64_t(cl.size()) != m.cols())
      throw Error("DMIG " + m.name + ": the row/column labels do not match the matrix size");
    const bool squareLabels = rl == cl;
    bool symmetric = false;
    if (squareLabels && m.form == kSymmetric) {
      ComplexSparse s = m.toComplexSparse();
      symmetric = ComplexSparse(s - ComplexSparse(s.transpose())).norm() == 0.0;
    }
    const int ifo = squareLabels ? (symmetric ? 6 : 1) : 2;
    const int type = (m.isComplex() ? 3 : 1) + (m.precision == Precision::Double ? 1 : 0);
    w.card({m.name, "0", std::to_string(ifo), std::to_string(type), "0", "", "",
            ifo == 2 ? std::to_string(m.cols()) : std::string()});
    std::vector<std::vector<std::pair<int64_t, std::complex<double>>>> cols(size_t(m.cols()));
    std::vector<bool> rowSeen(size_t(m.rows()), false);
    detail::forEachNonzero(m.data, [&](Eigen::Index i, Eigen::Index j, std::complex<double> v) {
      if (ifo == 6 && i < j) return;
      cols[size_t(j)].push_back({i, v});
      rowSeen[size_t(i)] = true;
    });
    // Zero terms keep empty rows and columns in the matrix read back (labels define the size).
    for (size_t j = 0; j < cols.size(); ++j)
      if (cols[j].empty()) {
        int64_t i = ifo == 2 ? 0 : int64_t(j);
        if (i < m.rows()) { cols[j].push_back({i, 0.0}); rowSeen[size_t(i)] = true; }
      }
    for (size_t i = 0; i < rowSeen.size(); ++i)
      if (!rowSeen[i] && !cols.empty()) {
        auto& c = cols[ifo == 6 ? std::min(i, cols.size() - 1) : 0];
        c.push_back({int64_t(i), 0.0});
        std::sort(c.begin(), c.end(), [](auto& a, auto& b) { return a.first < b.first; });
      }
    for (size_t j = 0; j < cols.size(); ++j) {
      if (cols[j].empty()) continue;
      std::vector<std::string> f{m.name, std::to_string(cl[j].node), std::to_string(cl[j].dof), ""};
      for (auto& [i, v] : cols[j]) {
        f.push_back(std::to_string(rl[size_t(i)].node));
        f.push_back(std::to_string(rl[size_t(i)].dof));
        f.push_back(real(v.real()));
        f.push_back(m.isComplex() ? real(v.imag()) : std::string());
      }
      w.card(f);
    }
  }
  return out;
}

void writeDmig(const std::string& path, const std::vector<NamedMatrix>& matrices,
               const DmigWriteOptions& opt) {
  detail::writeWholeFile(path, writeDmigText(matrices, opt));
}

}  // namespace flaps::formats
