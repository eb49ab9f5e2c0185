// Strict reader of appendix D ABCD control-law files.
#include "flaps/formats/abcd.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

namespace flaps::formats {

namespace {

struct Token {
  std::string text;
  int column = 0;  // 1-based
};

struct DataLine {
  int number = 0;  // 1-based line in the file
  std::string text;
  std::vector<Token> tokens;
};

class AbcdParser {
 public:
  AbcdParser(std::istream& in, std::string name) : name_(std::move(name)) {
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      ++n;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      DataLine d;
      d.number = n;
      d.text = line;
      size_t i = 0;
      while (i < line.size()) {
        while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
        if (i >= line.size()) break;
        size_t j = i;
        while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
        d.tokens.push_back({line.substr(i, j - i), static_cast<int>(i) + 1});
        i = j;
      }
      if (d.tokens.empty()) continue;                 // blank line
      if (d.tokens[0].text[0] == '#') continue;       // comment line
      lines_.push_back(std::move(d));
    }
    lastLine_ = n;
  }

  AbcdData parse() {
    AbcdData a;
    a.source = name_;
    const DataLine& hdr = next("the header line 'ns ni no nb nix nin'", 6);
    long v[6];
    const char* what[6] = {"ns (number of states)", "ni (number of inputs)",
                           "no (number of outputs)", "nb (number of breakpoints)",
                           "nix (interpolated elements)", "nin (constant elements)"};
    for (int i = 0; i < 6; ++i) {
      v[i] = integer(hdr, hdr.tokens[i], what[i]);
      if (v[i] < 0 || v[i] > 1000000) fail(hdr, hdr.tokens[i], std::string(what[i]) +
                                                 " must be between 0 and 1000000");
    }
    for (int i = 0; i < 3; ++i)
      if (v[i] < 1) fail(hdr, hdr.tokens[i], std::string(what[i]) + " must be at least 1");
    a.ns = static_cast<int>(v[0]);
    a.ni = static_cast<int>(v[1]);
    a.no = static_cast<int>(v[2]);
    const long nb = v[3], nix = v[4], nin = v[5];
    if (nix + nin > v[0] * v[0])
      fail(hdr, hdr.tokens[4], "nix + nin exceeds the ns*ns elements of A");
    if (nix > 0 && nb < 2)
      fail(hdr, hdr.tokens[3], "interpolated elements need at least 2 breakpoints");
    // Refuse impossible sizes before allocating anything.
    const long long ns = v[0], ni = v[1], no = v[2];
    long long need = nb + nix + nin + 2 * ni + no + ns * ns + ns * ni + no * ns + no * ni +
                     (nb > 0 ? (nb - 1) : 0) * 4 * nix + 1;
    long long have = static_cast<long long>(lines_.size() - pos_);
    if (need > have) {
      std::ostringstream os;
      os << "the header promises at least " << need << " more data lines but the file has "
         << have << " (file truncated, or the header is wrong)";
      fail(hdr, hdr.tokens[0], os.str());
    }
    const DataLine& pl = next("the name of the interpolation parameter", 1);
    a.parameter = pl.tokens[0].text;
    for (long i = 0; i < nb; ++i) {
      const DataLine& l = next("breakpoint " + std::to_string(i + 1), 1);
      double x = real(l, l.tokens[0], "breakpoint");
      if (!a.breakpoints.empty() && x <= a.breakpoints.back())
        fail(l, l.tokens[0], "breakpoints must be strictly increasing");
      a.breakpoints.push_back(x);
    }
    std::set<std::pair<int, int>> seen;
    auto element = [&](const std::string& what) {
      const DataLine& l = next(what + " (row and column)", 2);
      AbcdElement e;
      e.row = static_cast<int>(integer(l, l.tokens[0], "row")) - 1;
      e.col = static_cast<int>(integer(l, l.tokens[1], "column")) - 1;
      if (e.row < 0 || e.row >= a.ns) fail(l, l.tokens[0], "row outside 1 to ns");
      if (e.col < 0 || e.col >= a.ns) fail(l, l.tokens[1], "column outside 1 to ns");
      return std::make_pair(e, &l);
    };
    for (long i = 0; i < nix; ++i) {
      auto [e, l] = element("interpolated element " + std::to_string(i + 1));
      if (!seen.insert({e.row, e.col}).second)
        fail(*l, l->tokens[0], "element of A listed twice");
      a.interpolated.push_back(e);
    }
    for (long i = 0; i < nin; ++i) {
      auto [e, l] = element("constant element " + std::to_string(i + 1));
      if (!seen.insert({e.row, e.col}).second)
        fail(*l, l->tokens[0], "element of A listed twice (interpolated and constant?)");
      a.constant.push_back(e);
    }
    for (int i = 0; i < a.ni; ++i) a.inputDelay.push_back(delay("input time delay", i));
    for (int i = 0; i < a.no; ++i) a.outputDelay.push_back(delay("output time delay", i));
    for (int i = 0; i < a.ni; ++i) {
      const DataLine& l = next("exponent of s for input " + std::to_string(i + 1), 1);
      double e = real(l, l.tokens[0], "exponent of s");
      if (e != 0.0 && e != 1.0 && e != 2.0)
        fail(l, l.tokens[0], "the exponent of s must be 0, 1 or 2 (displacement, velocity, "
                             "acceleration input)");
      a.sExponent.push_back(static_cast<int>(e));
    }
    a.A = matrix("A", a.ns, a.ns);
    a.B = matrix("B", a.ns, a.ni);
    a.C = matrix("C", a.no, a.ns);
    a.D = matrix("D", a.no, a.ni);
    for (long k = 0; k < nix; ++k) {
      Eigen::MatrixXd c(nb - 1, 4);
      for (long i = 0; i < nb - 1; ++i)
        for (int j = 0; j < 4; ++j) {
          const DataLine& l = next("spline coefficient (" + std::to_string(i + 1) + "," +
                                   std::to_string(j + 1) + "," + std::to_string(k + 1) + ")", 1);
          c(i, j) = real(l, l.tokens[0], "spline coefficient");
        }
      a.coef.push_back(c);
    }
    const DataLine& tl = next("the number of internal time delays", 1);
    long ntd = integer(tl, tl.tokens[0], "number of internal time delays");
    if (ntd < 0 || ntd > static_cast<long>(lines_.size()))
      fail(tl, tl.tokens[0], "impossible number of internal time delays");
    for (long d = 0; d < ntd; ++d) {
      AbcdDelay td;
      std::string which = "internal time delay " + std::to_string(d + 1);
      const DataLine& cl = next("the number of elements affected by " + which, 1);
      long ntdi = integer(cl, cl.tokens[0], "number of elements");
      if (ntdi < 1 || ntdi > a.ns * static_cast<long>(a.ns))
        fail(cl, cl.tokens[0], "the number of elements must be between 1 and ns*ns");
      std::set<std::pair<int, int>> mine;
      for (long i = 0; i < ntdi; ++i) {
        auto [e, l] = element("element " + std::to_string(i + 1) + " of " + which);
        if (!mine.insert({e.row, e.col}).second)
          fail(*l, l->tokens[0], "element listed twice for the same delay");
        td.elements.push_back(e);
      }
      td.delay = delay(which, -1);
      a.internalDelays.push_back(std::move(td));
    }
    if (pos_ < lines_.size()) {
      const DataLine& l = lines_[pos_];
      fail(l, l.tokens[0], "unexpected data after the end of the ABCD description");
    }
    return a;
  }

 private:
  [[noreturn]] void fail(const DataLine& l, const Token& t, const std::string& msg) const {
    SourceLoc where;
    where.file = name_;
    where.line = l.number;
    where.column = t.column;
    where.lineText = l.text;
    throw Error(msg, where);
  }

  const DataLine& next(const std::string& what, size_t count) {
    if (pos_ >= lines_.size()) {
      SourceLoc where;
      where.file = name_;
      where.line = lastLine_;
      throw Error("the file ends where " + what + " was expected", where);
    }
    const DataLine& l = lines_[pos_++];
    if (l.tokens.size() != count) {
      std::ostringstream os;
      os << "expected " << what << ": " << count << (count == 1 ? " item" : " items")
         << " on this line, found " << l.tokens.size();
      const Token& t = l.tokens.size() > count ? l.tokens[count] : l.tokens[0];
      fail(l, t, os.str());
    }
    return l;
  }

  long integer(const DataLine& l, const Token& t, const std::string& what) const {
    errno = 0;
    char* end = nullptr;
    long v = std::strtol(t.text.c_str(), &end, 10);
    if (end == t.text.c_str() || *end != '\0' || errno == ERANGE)
      fail(l, t, what + " must be an integer, found '" + t.text + "'");
    return v;
  }

  double real(const DataLine& l, const Token& t, const std::string& what) const {
    std::string s = t.text;
    for (auto& c : s)
      if (c == 'd' || c == 'D') c = 'e';  // Fortran double-precision exponents
    errno = 0;
    char* end = nullptr;
    double v = std::strtod(s.c_str(), &end);
    if (end == s.c_str() || *end != '\0')
      fail(l, t, what + " must be a number, found '" + t.text + "'");
    if (!std::isfinite(v)) fail(l, t, what + " is not a finite number");
    return v;
  }

  double delay(const std::string& what, int index) {
    std::string w = index >= 0 ? what + " " + std::to_string(index + 1) : what;
    const DataLine& l = next(w, 1);
    double v = real(l, l.tokens[0], w);
    if (v < 0.0) fail(l, l.tokens[0], "a time delay cannot be negative");
    return v;
  }

  Eigen::MatrixXd matrix(const std::string& name, int rows, int cols) {
    Eigen::MatrixXd m(rows, cols);
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < cols; ++j) {
        const DataLine& l = next(name + "(" + std::to_string(i + 1) + "," +
                                 std::to_string(j + 1) + ")", 1);
        m(i, j) = real(l, l.tokens[0], "element of " + name);
      }
    return m;
  }

  std::string name_;
  std::vector<DataLine> lines_;
  size_t pos_ = 0;
  int lastLine_ = 0;
};

}  // namespace

AbcdData parseAbcd(std::istream& in, const std::string& name) {
  AbcdParser p(in, name);
  return p.parse();
}

AbcdData parseAbcdText(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  return parseAbcd(in, name);
}

AbcdData readAbcd(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    SourceLoc where;
    where.file = path;
    throw Error("cannot open the ABCD file", where);
  }
  return parseAbcd(in, path);
}

}  // namespace flaps::formats
