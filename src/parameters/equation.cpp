#include "flaps/parameters/equation.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>

#include "flaps/parameters/constants.h"

namespace flaps::parameters {

const char* gcName(GcKind k) {
  switch (k) {
    case GcKind::Gc: return "gc";
    case GcKind::GcDot: return "gcdot";
    case GcKind::GcDotDot: return "gcdotdot";
  }
  return "gc";
}

Ad EquationContext::derivative(const std::string& p, const std::string& q) {
  throw Error("d(" + p + ")/d(" + q + ") is only defined when " + q +
              " is active or a solver relates the two (e.g. along a stab curve)");
}
Ad EquationContext::matrixElement(const std::string& mid, int row, int col) {
  throw Error("matrix element \"" + mid + "\"[" + std::to_string(row) + "," + std::to_string(col) +
              "] cannot be evaluated here: no matrix database is connected");
}
Ad EquationContext::gc(GcKind kind, int index) {
  throw Error(std::string(gcName(kind)) + "[" + std::to_string(index) +
              "] is only available inside a solver (stab, fresp, tresp)");
}
Ad EquationContext::matrixTimesGc(const std::string& mid, GcKind kind) {
  throw Error(mid + "*" + gcName(kind) + " is only available inside a solver (stab, fresp, tresp)");
}
Ad EquationContext::currentElement() {
  throw Error("[] (the nominal matrix element) is only defined in matrix element equations");
}

// ---------------------------------------------------------------------------
// Numbers (manual 2.4)

bool parseNumber(std::string_view s, std::size_t& pos, double& out) {
  std::size_t p = pos;
  std::string buf;
  auto digit = [&](std::size_t k) { return k < s.size() && std::isdigit(static_cast<unsigned char>(s[k])); };
  bool any = false;
  while (digit(p)) { buf += s[p++]; any = true; }
  if (p < s.size() && s[p] == '.') {
    buf += s[p++];
    while (digit(p)) { buf += s[p++]; any = true; }
  }
  if (!any) return false;
  if (p < s.size() && std::strchr("eEdD", s[p])) {
    std::size_t q = p + 1;
    std::string e = "e";
    if (q < s.size() && (s[q] == '+' || s[q] == '-')) e += s[q++];
    if (digit(q)) {
      while (digit(q)) e += s[q++];
      buf += e;
      p = q;
    }
  }
  out = std::strtod(buf.c_str(), nullptr);
  pos = p;
  return true;
}

namespace {

void skipSpace(std::string_view s, std::size_t& p) {
  while (p < s.size() && std::isspace(static_cast<unsigned char>(s[p]))) ++p;
}

bool signedNumber(std::string_view s, std::size_t& p, double& v) {
  std::size_t q = p;
  double sign = 1.0;
  if (q < s.size() && (s[q] == '+' || s[q] == '-')) {
    sign = s[q] == '-' ? -1.0 : 1.0;
    ++q;
    skipSpace(s, q);
  }
  if (!parseNumber(s, q, v)) return false;
  v *= sign;
  p = q;
  return true;
}

bool isImagUnit(char c) { return c == 'i' || c == 'j'; }

// Tries a complex literal "(u+iv)" / "(u+vi)" (i or j) starting at s[p] == '('.
bool tryComplex(std::string_view s, std::size_t& p, cplx& out) {
  if (p >= s.size() || s[p] != '(') return false;
  std::size_t q = p + 1;
  skipSpace(s, q);
  double u, v;
  if (!signedNumber(s, q, u)) return false;
  skipSpace(s, q);
  if (q >= s.size() || (s[q] != '+' && s[q] != '-')) return false;
  const double sign = s[q] == '-' ? -1.0 : 1.0;
  ++q;
  skipSpace(s, q);
  if (q < s.size() && isImagUnit(s[q])) {  // u + iv
    ++q;
    skipSpace(s, q);
    if (!parseNumber(s, q, v)) return false;
  } else {  // u + vi
    if (!parseNumber(s, q, v)) return false;
    skipSpace(s, q);
    if (q >= s.size() || !isImagUnit(s[q])) return false;
    ++q;
  }
  skipSpace(s, q);
  if (q >= s.size() || s[q] != ')') return false;
  out = cplx(u, sign * v);
  p = q + 1;
  return true;
}

}  // namespace

bool parseScalar(std::string_view s, std::complex<double>& out) {
  std::size_t p = 0;
  skipSpace(s, p);
  double v;
  if (p < s.size() && s[p] == '(') {
    if (!tryComplex(s, p, out)) return false;
  } else {
    if (!signedNumber(s, p, v)) return false;
    out = v;
  }
  skipSpace(s, p);
  // An out-of-range literal is not a value: as an equation it is reported at its column.
  return p == s.size() && std::isfinite(out.real()) && std::isfinite(out.imag());
}

// ---------------------------------------------------------------------------
// The tree

enum class Fn { Abs, Acos, Asin, Atan, Cos, Exp, Log, Log10, Max, Min, Pow, Sign, Sin, Sqrt, Tan, Tanh,
                Gap, Gapdf, Ffnasdf, Ffwpdf };

struct FnInfo {
  const char* name;
  Fn fn;
  int arity;
  bool ax;
};

const FnInfo kFunctions[] = {
    {"abs", Fn::Abs, 1, false},    {"acos", Fn::Acos, 1, false},   {"asin", Fn::Asin, 1, false},
    {"atan", Fn::Atan, 1, false},  {"cos", Fn::Cos, 1, false},     {"exp", Fn::Exp, 1, false},
    {"log", Fn::Log, 1, false},    {"log10", Fn::Log10, 1, false}, {"max", Fn::Max, 2, false},
    {"min", Fn::Min, 2, false},    {"pow", Fn::Pow, 2, false},     {"sign", Fn::Sign, 1, false},
    {"sin", Fn::Sin, 1, false},    {"sqrt", Fn::Sqrt, 1, false},   {"tan", Fn::Tan, 1, false},
    {"tanh", Fn::Tanh, 1, false},  {"gap", Fn::Gap, 2, true},      {"gapdf", Fn::Gapdf, 2, true},
    {"ffnasdf", Fn::Ffnasdf, 2, true}, {"ffwpdf", Fn::Ffwpdf, 2, true},
};

const FnInfo* findFunction(std::string_view name) {
  for (const auto& f : kFunctions)
    if (name == f.name) return &f;
  return nullptr;
}

struct Expression {
  enum class Kind { Num, Param, Const, Neg, Add, Sub, Mul, Div, Call, Deriv, MatElem, GcElem, GcVec,
                    MatGc, Current };
  Kind kind = Kind::Num;
  cplx num{0.0};
  std::string name, name2;
  int i = 0, j = 0;
  GcKind gc = GcKind::Gc;
  Fn fn = Fn::Abs;
  std::size_t pos = 0;
  std::vector<std::unique_ptr<Expression>> args;
};

namespace {

using Node = std::unique_ptr<Expression>;
using K = Expression::Kind;

Node make(K k, std::size_t pos) {
  auto n = std::make_unique<Expression>();
  n->kind = k;
  n->pos = pos;
  return n;
}

bool gcKindOf(std::string_view name, GcKind& k) {
  if (name == "gc") k = GcKind::Gc;
  else if (name == "gcdot") k = GcKind::GcDot;
  else if (name == "gcdotdot") k = GcKind::GcDotDot;
  else return false;
  return true;
}

class Parser {
 public:
  Parser(std::string_view s, std::size_t base, const SourceLoc& where, EquationRefs& refs)
      : s_(s), base_(base), where_(where), refs_(refs) {}

  Node parseAll() {
    skip();
    if (p_ >= s_.size()) fail(p_, "empty equation");
    Node n = sum();
    skip();
    if (p_ < s_.size()) fail(p_, std::string("unexpected '") + s_[p_] + "'");
    checkNoBareGc(*n);
    return n;
  }

 private:
  [[noreturn]] void fail(std::size_t at, const std::string& msg) const {
    const std::size_t col = base_ + at + 1;  // 1-based column within the equation text given
    SourceLoc loc = where_;
    if (loc.column > 0) loc.column = where_.column + static_cast<int>(base_ + at);
    else loc.column = static_cast<int>(col);
    throw Error("in equation \"" + std::string(s_) + "\", column " + std::to_string(col) + ": " + msg, loc);
  }

  void skip() { skipSpace(s_, p_); }
  bool peek(char c) {
    skip();
    return p_ < s_.size() && s_[p_] == c;
  }
  void expect(char c, const char* what) {
    if (!peek(c)) fail(p_, std::string("expected '") + c + "' " + what);
    ++p_;
  }

  Node sum() {
    Node left = product();
    for (;;) {
      skip();
      if (p_ < s_.size() && (s_[p_] == '+' || s_[p_] == '-')) {
        const std::size_t at = p_;
        const K k = s_[p_] == '+' ? K::Add : K::Sub;
        ++p_;
        Node right = product();
        Node n = make(k, at);
        n->args.push_back(std::move(left));
        n->args.push_back(std::move(right));
        left = std::move(n);
      } else {
        return left;
      }
    }
  }

  Node product() {
    Node left = unary();
    for (;;) {
      skip();
      if (p_ < s_.size() && (s_[p_] == '*' || s_[p_] == '/')) {
        const std::size_t at = p_;
        const K k = s_[p_] == '*' ? K::Mul : K::Div;
        ++p_;
        Node right = unary();
        if (k == K::Mul && right->kind == K::GcVec) {
          left = matrixTimesGc(std::move(left), *right);
          continue;
        }
        Node n = make(k, at);
        n->args.push_back(std::move(left));
        n->args.push_back(std::move(right));
        left = std::move(n);
      } else {
        return left;
      }
    }
  }

  // "row * gc": the factor just left of gc names a one-row matrix (manual 5.7).
  Node matrixTimesGc(Node left, const Expression& gcv) {
    Expression* host = nullptr;  // the Mul whose right factor is the matrix name
    Expression* factor = left.get();
    while (factor->kind == K::Mul) {
      host = factor;
      factor = factor->args[1].get();
    }
    if (factor->kind != K::Param)
      fail(gcv.pos, std::string(gcName(gcv.gc)) +
                        " is a vector: use " + gcName(gcv.gc) + "[i] or a one-row matrix id times it");
    Node mg = make(K::MatGc, factor->pos);
    mg->name = factor->name;
    mg->gc = gcv.gc;
    refs_.matrices = true;
    refs_.gc = true;
    if (!host) return mg;
    host->args[1] = std::move(mg);
    return left;
  }

  Node unary() {
    // Deep nesting would exhaust the stack; no real equation comes near this.
    struct Depth {
      int& d;
      explicit Depth(int& x) : d(++x) {}
      ~Depth() { --d; }
    } guard(depth_);
    if (depth_ > 500) fail(p_, "equation nested too deeply");
    skip();
    if (p_ < s_.size() && (s_[p_] == '-' || s_[p_] == '+')) {
      const std::size_t at = p_;
      const bool neg = s_[p_] == '-';
      ++p_;
      Node a = unary();
      if (!neg) return a;
      Node n = make(K::Neg, at);
      n->args.push_back(std::move(a));
      return n;
    }
    return primary();
  }

  int index() {
    skip();
    const std::size_t at = p_;
    double v;
    if (!parseNumber(s_, p_, v) || v != std::floor(v) || v < 1 || v > 1e9)
      fail(at, "expected a positive integer index");
    return static_cast<int>(v);
  }

  std::string name() {
    skip();
    const std::size_t at = p_;
    while (p_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[p_])) || s_[p_] == '_')) ++p_;
    if (p_ == at) fail(at, "expected a parameter name");
    return std::string(s_.substr(at, p_ - at));
  }


  Node matrixElement(const std::string& mid, std::size_t at) {
    expect('[', "after the matrix id");
    Node n = make(K::MatElem, at);
    n->name = mid;
    n->i = index();
    expect(',', "between row and column");
    n->j = index();
    expect(']', "after the column");
    refs_.matrices = true;
    return n;
  }

  Node primary() {
    skip();
    if (p_ >= s_.size()) fail(p_, "unexpected end of equation");
    const std::size_t at = p_;
    const char c = s_[p_];
    if (c == '(') {
      cplx z;
      std::size_t q = p_;
      if (tryComplex(s_, q, z)) {
        if (!std::isfinite(z.real()) || !std::isfinite(z.imag()))
          fail(at, "number " + std::string(s_.substr(at, q - at)) + " is out of range (magnitudes up to 1.8e308)");
        p_ = q;
        Node n = make(K::Num, at);
        n->num = z;
        return n;
      }
      ++p_;
      Node n = sum();
      expect(')', "to close the parenthesis");
      return n;
    }
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') {
      double v;
      if (!parseNumber(s_, p_, v)) fail(at, "malformed number");
      if (!std::isfinite(v))
        fail(at, "number " + std::string(s_.substr(at, p_ - at)) + " is out of range (magnitudes up to 1.8e308)");
      Node n = make(K::Num, at);
      n->num = v;
      return n;
    }
    if (c == '"' || c == '\'') {
      const std::size_t close = s_.find(c, p_ + 1);
      if (close == std::string_view::npos) fail(at, "unterminated quoted matrix id");
      std::string mid(s_.substr(p_ + 1, close - p_ - 1));
      p_ = close + 1;
      skip();
      if (peek('*')) {  // "mid"*gc
        std::size_t q = p_ + 1;
        skipSpace(s_, q);
        std::size_t e = q;
        while (e < s_.size() && std::isalpha(static_cast<unsigned char>(s_[e]))) ++e;
        GcKind k;
        if (gcKindOf(s_.substr(q, e - q), k) && !(e < s_.size() && s_[e] == '[')) {
          p_ = e;
          Node n = make(K::MatGc, at);
          n->name = mid;
          n->gc = k;
          refs_.matrices = refs_.gc = true;
          return n;
        }
      }
      return matrixElement(mid, at);
    }
    if (c == '[') {
      ++p_;
      expect(']', "([] is the nominal matrix element)");
      refs_.currentElement = true;
      return make(K::Current, at);
    }
    if (!(std::isalpha(static_cast<unsigned char>(c)) || c == '_'))
      fail(at, std::string("unexpected '") + c + "'");

    std::string id = name();
    bool ax = false;
    if (id == "ax" && p_ + 1 < s_.size() && s_[p_] == ':' && s_[p_ + 1] == ':') {
      p_ += 2;
      id = name();
      ax = true;
    }
    if (ax) {
      const FnInfo* f = findFunction(id);
      if (!f || !f->ax) fail(at, "unknown special function ax::" + id + " (gap, gapdf, ffnasdf, ffwpdf)");
      return call(*f, at);
    }
    if (id == "d" && peek('(')) return derivative(at);
    if (peek('(')) {
      const FnInfo* f = findFunction(id);
      if (!f) {
        std::vector<std::string> names;
        for (const auto& fi : kFunctions) names.push_back(fi.name);
        const std::string near = nearestName(id, names);
        fail(at, "unknown function " + id + (near.empty() ? "" : " (did you mean " + near + "?)"));
      }
      return call(*f, at);
    }
    GcKind k;
    if (gcKindOf(id, k)) {
      if (peek('[')) {
        ++p_;
        Node n = make(K::GcElem, at);
        n->gc = k;
        n->i = index();
        expect(']', "after the index");
        refs_.gc = true;
        return n;
      }
      Node n = make(K::GcVec, at);
      n->gc = k;
      return n;
    }
    if (peek('[')) return matrixElement(id, at);
    if (const Constant* cst = findConstant(id)) {
      Node n = make(K::Const, at);
      n->name = id;
      n->num = cst->value;
      return n;
    }
    Node n = make(K::Param, at);
    n->name = id;
    return n;
  }

  Node call(const FnInfo& f, std::size_t at) {
    expect('(', "after the function name");
    Node n = make(K::Call, at);
    n->fn = f.fn;
    n->name = f.name;
    n->args.push_back(sum());
    while (peek(',')) {
      ++p_;
      n->args.push_back(sum());
    }
    expect(')', "to close the argument list");
    if (static_cast<int>(n->args.size()) != f.arity)
      fail(at, std::string(f.name) + " takes " + std::to_string(f.arity) + " argument" +
                   (f.arity == 1 ? "" : "s") + ", not " + std::to_string(n->args.size()));
    return n;
  }

  Node derivative(std::size_t at) {
    expect('(', "");
    std::string p = name();
    expect(')', "after the parameter in d(p)/d(q)");
    expect('/', "in the derivative reference d(p)/d(q)");
    skip();
    const std::size_t dat = p_;
    if (name() != "d") fail(dat, "expected d(q) in the derivative reference d(p)/d(q)");
    expect('(', "in d(q)");
    std::string q = name();
    expect(')', "after the parameter in d(q)");
    Node n = make(K::Deriv, at);
    n->name = p;
    n->name2 = q;
    refs_.derivatives.push_back(p + "/" + q);
    return n;
  }

  void checkNoBareGc(const Expression& n) {
    if (n.kind == K::GcVec)
      fail(n.pos, std::string(gcName(n.gc)) + " is a vector: use " + gcName(n.gc) +
                      "[i] or a one-row matrix id times it");
    for (const auto& a : n.args) checkNoBareGc(*a);
  }

  std::string_view s_;
  std::size_t base_;
  const SourceLoc& where_;
  EquationRefs& refs_;
  std::size_t p_ = 0;
  int depth_ = 0;
};

// Parameter names in the finished tree (matrix names in mid*gc are not parameters).
void collectParameters(const Expression& n, std::vector<std::string>& out) {
  if (n.kind == K::Param && std::find(out.begin(), out.end(), n.name) == out.end())
    out.push_back(n.name);
  for (const auto& a : n.args) collectParameters(*a, out);
}

double re(const Ad& a) { return a.real(); }

}  // namespace

Ad axGap(const Ad& d, const Ad& x) {
  const Ad dr = realPart(d), xr = realPart(x);
  if (re(xr) > re(dr)) return (xr - dr) / xr;
  if (re(xr) < -re(dr)) return (xr + dr) / xr;
  return Ad(0.0);
}

namespace {
// asin r + r sqrt(1 - r^2), the common part of G.6, G.8 and G.9.
Ad dfCore(const Ad& r) { return asin(r) + r * sqrt(1.0 - r * r); }
}  // namespace

Ad axGapdf(const Ad& d, const Ad& x0) {
  const Ad m = abs(realPart(x0));
  const Ad dr = realPart(d);
  if (re(m) <= std::abs(re(dr)) || re(m) == 0.0) return Ad(0.0);
  const Ad r = dr / m;
  return 1.0 - (2.0 / kPi) * dfCore(r);
}

Ad axFfwpdf(const Ad& h, const Ad& x0) {
  const Ad m = abs(realPart(x0));
  const Ad hr = realPart(h);
  if (re(m) == 0.0 || re(hr) >= re(m)) return Ad(re(hr) >= 0.0 ? 1.0 : 0.0);
  if (re(hr) <= -re(m)) return Ad(0.0);
  return 0.5 + (1.0 / kPi) * dfCore(hr / m);
}

Ad axFfnasdf(const Ad& h, const Ad& x0) {
  const Ad m = abs(realPart(x0));
  const Ad hr = realPart(h);
  if (re(m) == 0.0 || re(hr) >= re(m)) return Ad(re(hr) >= 0.0 ? 0.0 : 1.0);
  if (re(hr) <= -re(m)) return Ad(1.0);
  return 0.5 - (1.0 / kPi) * dfCore(hr / m);
}

namespace {

Ad eval(const Expression& n, EquationContext& ctx) {
  switch (n.kind) {
    case K::Num:
    case K::Const: return Ad(n.num);
    case K::Param: return ctx.parameter(n.name);
    case K::Neg: return -eval(*n.args[0], ctx);
    case K::Add: return eval(*n.args[0], ctx) + eval(*n.args[1], ctx);
    case K::Sub: return eval(*n.args[0], ctx) - eval(*n.args[1], ctx);
    case K::Mul: return eval(*n.args[0], ctx) * eval(*n.args[1], ctx);
    case K::Div: {
      Ad den = eval(*n.args[1], ctx);
      if (den.value() == cplx(0.0)) throw Error("division by zero in equation");
      return eval(*n.args[0], ctx) / den;
    }
    case K::Deriv: return ctx.derivative(n.name, n.name2);
    case K::MatElem: return ctx.matrixElement(n.name, n.i, n.j);
    case K::GcElem: return ctx.gc(n.gc, n.i);
    case K::MatGc: return ctx.matrixTimesGc(n.name, n.gc);
    case K::Current: return ctx.currentElement();
    case K::GcVec: throw Error("gc vector used as a scalar");
    case K::Call: break;
  }
  const Ad a = eval(*n.args[0], ctx);
  switch (n.fn) {
    case Fn::Abs: return abs(a);
    case Fn::Acos: return acos(a);
    case Fn::Asin: return asin(a);
    case Fn::Atan: return atan(a);
    case Fn::Cos: return cos(a);
    case Fn::Exp: return exp(a);
    case Fn::Log: return log(a);
    case Fn::Log10: return log10(a);
    case Fn::Sign: return sign(a);
    case Fn::Sin: return sin(a);
    case Fn::Sqrt: return sqrt(a);
    case Fn::Tan: return tan(a);
    case Fn::Tanh: return tanh(a);
    default: break;
  }
  const Ad b = eval(*n.args[1], ctx);
  switch (n.fn) {
    case Fn::Max: return max(a, b);
    case Fn::Min: return min(a, b);
    case Fn::Pow: return pow(a, b);
    case Fn::Gap: return axGap(a, b);
    case Fn::Gapdf: return axGapdf(a, b);
    case Fn::Ffnasdf: return axFfnasdf(a, b);
    case Fn::Ffwpdf: return axFfwpdf(a, b);
    default: break;
  }
  throw Error("internal: unhandled function " + n.name);
}

}  // namespace

Equation Equation::parse(std::string_view text, const SourceLoc& where) {
  // Remove surrounding quotes (the deck keeps them to protect commas, 5.4).
  std::size_t b = 0, e = text.size();
  while (b < e && std::isspace(static_cast<unsigned char>(text[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(text[e - 1]))) --e;
  if (e - b >= 2 && (text[b] == '"' || text[b] == '\'') && text[e - 1] == text[b]) {
    ++b;
    --e;
  }
  Equation eq;
  eq.text_ = std::string(text.substr(b, e - b));
  Parser parser(eq.text_, b, where, eq.refs_);
  std::unique_ptr<Expression> root = parser.parseAll();
  collectParameters(*root, eq.refs_.parameters);
  eq.root_ = std::shared_ptr<const Expression>(std::move(root));
  return eq;
}

bool Equation::isLiteral() const {
  if (!root_) return false;
  const Expression* n = root_.get();
  if (n->kind == K::Neg) n = n->args[0].get();
  return n->kind == K::Num;
}

Ad Equation::evaluate(EquationContext& ctx) const {
  if (!root_) throw Error("empty equation");
  return eval(*root_, ctx);
}

}  // namespace flaps::parameters
