// Parsing and name resolution for alge equations (manual 10.5).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <set>

#include "flaps/commands/alge_expression.h"
#include "flaps/parameters/constants.h"

namespace flaps::commands::alge {

namespace {

const std::set<std::string>& scalarFunctions() {
  static const std::set<std::string> names = {
      "abs",  "acos", "asin", "atan", "arccos", "arcsin", "arctan", "cos",  "cosh", "exp",
      "log",  "log10", "max", "min",  "pow",    "sign",   "sin",    "sinh", "sqrt", "tan",
      "tanh"};
  return names;
}
const std::set<std::string>& matrixFunctions() {
  static const std::set<std::string> names = {"diag", "real", "imag", "conj", "MAC"};
  return names;
}

bool isIdentStart(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; }
bool isIdentChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }
bool isDigit(char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }

std::string trim(const std::string& s) {
  size_t a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return {};
  size_t b = s.find_last_not_of(" \t\r\n");
  return s.substr(a, b - a + 1);
}

NodePtr makeNode(Node::Kind k, size_t offset) {
  auto n = std::make_unique<Node>();
  n->kind = k;
  n->offset = offset;
  return n;
}

// Recursive-descent parser working directly on the text, so that braces can
// be read as raw option text and every node keeps its column.
class Parser {
 public:
  Parser(const Equation& eq, size_t begin, size_t end) : eq_(eq), t_(eq.text), pos_(begin), end_(end) {}

  NodePtr parseAll() {
    NodePtr e = expression();
    skip();
    if (pos_ < end_) {
      if (t_[pos_] == ',')
        eq_.fail(pos_, "unexpected ',' in the expression (quote the whole expression, or the matrix id, "
                       "if it contains commas)");
      eq_.fail(pos_, std::string("unexpected '") + t_[pos_] + "' in the expression");
    }
    return e;
  }

 private:
  const Equation& eq_;
  const std::string& t_;
  size_t pos_, end_;

  void skip() {
    while (pos_ < end_ && std::isspace(static_cast<unsigned char>(t_[pos_]))) ++pos_;
  }
  bool peek(char c) {
    skip();
    return pos_ < end_ && t_[pos_] == c;
  }
  void expect(char c, const char* what) {
    skip();
    if (pos_ >= end_) eq_.fail(std::min(pos_, t_.size()), std::string("expected '") + c + "' " + what + " at the end of the equation");
    if (t_[pos_] != c) eq_.fail(pos_, std::string("expected '") + c + "' " + what);
    ++pos_;
  }

  NodePtr expression() {
    NodePtr left = term();
    while (true) {
      skip();
      if (pos_ < end_ && (t_[pos_] == '+' || t_[pos_] == '-')) {
        auto n = makeNode(t_[pos_] == '+' ? Node::Kind::Add : Node::Kind::Sub, pos_);
        ++pos_;
        n->children.push_back(std::move(left));
        n->children.push_back(term());
        left = std::move(n);
      } else {
        return left;
      }
    }
  }

  NodePtr term() {
    NodePtr left = unary();
    while (true) {
      skip();
      if (pos_ < end_ && (t_[pos_] == '*' || t_[pos_] == '/')) {
        auto n = makeNode(t_[pos_] == '*' ? Node::Kind::Mul : Node::Kind::Div, pos_);
        ++pos_;
        n->children.push_back(std::move(left));
        n->children.push_back(unary());
        left = std::move(n);
      } else {
        return left;
      }
    }
  }

  NodePtr unary() {
    skip();
    if (pos_ < end_ && (t_[pos_] == '-' || t_[pos_] == '+')) {
      size_t at = pos_;
      bool neg = t_[pos_] == '-';
      ++pos_;
      NodePtr operand = unary();
      if (!neg) return operand;
      auto n = makeNode(Node::Kind::Negate, at);
      n->children.push_back(std::move(operand));
      return n;
    }
    return postfix();
  }

  // After a term, "(t)", "(T)", "(*)", "(-1)", "(-t)", "(-T)" are postfix operators.
  // Returns the operator kind and moves past it, or leaves pos_ alone.
  std::optional<Node::Kind> postfixOperator() {
    size_t p = pos_;
    auto sp = [&] {
      while (p < end_ && std::isspace(static_cast<unsigned char>(t_[p]))) ++p;
    };
    if (p >= end_ || t_[p] != '(') return std::nullopt;
    ++p;
    sp();
    std::optional<Node::Kind> kind;
    if (p < end_ && (t_[p] == 't' || t_[p] == 'T')) {
      kind = Node::Kind::Transpose;
      ++p;
    } else if (p < end_ && t_[p] == '*') {
      kind = Node::Kind::Adjoint;
      ++p;
    } else if (p < end_ && t_[p] == '-') {
      ++p;
      sp();
      if (p < end_ && t_[p] == '1') {
        kind = Node::Kind::Inverse;
        ++p;
      } else if (p < end_ && (t_[p] == 't' || t_[p] == 'T')) {
        kind = Node::Kind::InverseTranspose;
        ++p;
      }
    }
    if (!kind) return std::nullopt;
    sp();
    if (p >= end_ || t_[p] != ')') return std::nullopt;
    pos_ = p + 1;
    return kind;
  }

  NodePtr postfix() {
    NodePtr n = primary();
    while (true) {
      skip();
      if (pos_ >= end_) return n;
      size_t at = pos_;
      if (t_[pos_] == '(') {
        auto k = postfixOperator();
        if (!k)
          eq_.fail(at, "expected an operator before '(' (postfix operators are (t), (*), (-1) and (-t))");
        auto p = makeNode(*k, at);
        p->children.push_back(std::move(n));
        n = std::move(p);
      } else if (t_[pos_] == '[') {
        ++pos_;
        auto e = makeNode(Node::Kind::Element, at);
        e->children.push_back(std::move(n));
        e->children.push_back(expression());
        expect(',', "between the row and column of an element");
        e->children.push_back(expression());
        expect(']', "after the element's column");
        n = std::move(e);
      } else {
        return n;
      }
    }
  }

  // The text between '{' at pos_ and its matching '}', split at top-level
  // commas into (key, value, offset of key) triples.
  struct BraceItem {
    std::string key, value;
    size_t keyOffset, valueOffset;
  };
  std::vector<BraceItem> braces() {
    size_t open = pos_;
    ++pos_;
    std::vector<BraceItem> items;
    size_t itemStart = pos_;
    int depth = 0;
    char quote = 0;
    auto finishItem = [&](size_t stop) {
      std::string raw = t_.substr(itemStart, stop - itemStart);
      if (trim(raw).empty()) return;
      size_t eqPos = raw.find('=');
      size_t lead = raw.find_first_not_of(" \t\r\n");
      if (eqPos == std::string::npos)
        eq_.fail(itemStart + lead, "expected 'keyword = value' in the braces after a matrix");
      BraceItem it;
      it.key = trim(raw.substr(0, eqPos));
      it.keyOffset = itemStart + lead;
      std::string v = raw.substr(eqPos + 1);
      size_t vlead = v.find_first_not_of(" \t\r\n");
      it.valueOffset = itemStart + eqPos + 1 + (vlead == std::string::npos ? 0 : vlead);
      it.value = trim(v);
      if (it.value.size() >= 2 && (it.value.front() == '"' || it.value.front() == '\'') &&
          it.value.back() == it.value.front())
        it.value = it.value.substr(1, it.value.size() - 2);
      if (it.value.empty()) eq_.fail(it.valueOffset, "missing value for '" + it.key + "'");
      items.push_back(std::move(it));
    };
    while (pos_ < end_) {
      char c = t_[pos_];
      if (quote) {
        if (c == quote) quote = 0;
      } else if (c == '"' || c == '\'') {
        quote = c;
      } else if (c == '(' || c == '{' || c == '[') {
        ++depth;
      } else if (c == ')' || c == ']' || (c == '}' && depth > 0)) {
        --depth;
      } else if (c == '}' && depth == 0) {
        finishItem(pos_);
        ++pos_;
        return items;
      } else if (c == ',' && depth == 0) {
        finishItem(pos_);
        itemStart = pos_ + 1;
      }
      ++pos_;
    }
    eq_.fail(open, "unbalanced '{': no matching '}'");
  }

  void matrixBraces(Node& n) {
    n.ref.braces = true;
    n.ref.baseId = n.ref.idText;
    for (auto& it : braces()) {
      if (it.key == "row" || it.key == "rows") {
        n.ref.rows = parseIntList(it.value, eq_, it.valueOffset);
      } else if (it.key == "col" || it.key == "cols") {
        n.ref.cols = parseIntList(it.value, eq_, it.valueOffset);
      } else if (it.key == "size") {
        eq_.fail(it.keyOffset, "'size' applies only to the identity I");
      } else {
        // Further attributes narrow the id: X{mach=0.8} selects "X,mach=0.8".
        n.ref.values.push_back({it.key, it.value, it.valueOffset});
        std::string& id = n.ref.idText;
        std::string add = it.key + "=" + it.value;
        if (id.size() >= 3 && id.compare(id.size() - 3, 3, "...") == 0)
          id.insert(id.size() - 3, add + ",");
        else
          id += "," + add;
      }
    }
    n.forcedMatrix = true;
  }

  NodePtr number() {
    size_t start = pos_;
    size_t p = pos_;
    while (p < end_ && isDigit(t_[p])) ++p;
    if (p < end_ && t_[p] == '.') {
      ++p;
      while (p < end_ && isDigit(t_[p])) ++p;
    }
    if (p < end_ && (t_[p] == 'e' || t_[p] == 'E' || t_[p] == 'd' || t_[p] == 'D')) {
      size_t q = p + 1;
      if (q < end_ && (t_[q] == '+' || t_[q] == '-')) ++q;
      if (q < end_ && isDigit(t_[q])) {
        while (q < end_ && isDigit(t_[q])) ++q;
        p = q;
      }
    }
    std::string s = t_.substr(start, p - start);
    for (char& c : s)
      if (c == 'd' || c == 'D') c = 'e';
    if (s == ".") eq_.fail(start, "expected a number");
    double v = std::strtod(s.c_str(), nullptr);
    if (!std::isfinite(v)) eq_.fail(start, "number " + s + " is out of range (magnitudes up to 1.8e308)");
    auto n = makeNode(Node::Kind::Number, start);
    n->value.v = v;
    // 3i, 6.28j: an imaginary literal.
    if (p < end_ && (t_[p] == 'i' || t_[p] == 'j') && !(p + 1 < end_ && isIdentChar(t_[p + 1]))) {
      ++p;
      n->value.v = Complex(0.0, v);
      n->value.complex = true;
    }
    if (p < end_ && isIdentChar(t_[p])) eq_.fail(p, "unexpected '" + std::string(1, t_[p]) + "' after a number");
    pos_ = p;
    return n;
  }

  NodePtr primary() {
    skip();
    if (pos_ >= end_) eq_.fail(std::min(pos_, t_.size()), "expected a matrix, scalar or '(' at the end of the equation");
    size_t at = pos_;
    char c = t_[pos_];
    if (isDigit(c) || (c == '.' && pos_ + 1 < end_ && isDigit(t_[pos_ + 1]))) return number();
    if (c == '(') {
      ++pos_;
      NodePtr inner = expression();
      expect(')', "to close '('");
      return inner;
    }
    if (c == '"' || c == '\'') {
      size_t close = t_.find(c, pos_ + 1);
      if (close == std::string::npos || close >= end_) eq_.fail(at, "unterminated quoted matrix id");
      auto n = makeNode(Node::Kind::Name, at);
      n->ref.idText = t_.substr(pos_ + 1, close - pos_ - 1);
      n->ref.written = t_.substr(pos_, close - pos_ + 1);
      n->ref.offset = at;
      n->name = n->ref.idText;
      n->forcedMatrix = true;
      if (trim(n->ref.idText).empty()) eq_.fail(at, "empty matrix id");
      pos_ = close + 1;
      if (pos_ < end_ && t_[pos_] == '{') matrixBraces(*n);
      return n;
    }
    if (c == '@') {
      ++pos_;
      if (pos_ >= end_ || !isIdentStart(t_[pos_])) eq_.fail(at, "expected a constant name after '@'");
      size_t s = pos_;
      while (pos_ < end_ && isIdentChar(t_[pos_])) ++pos_;
      auto n = makeNode(Node::Kind::Constant, at);
      n->name = t_.substr(s, pos_ - s);
      return n;
    }
    if (isIdentStart(c)) {
      // i0.03, j6.3: imaginary literals written with the unit first.
      bool unitFirst = false, identLike = false;
      if ((c == 'i' || c == 'j') && pos_ + 1 < end_ &&
          (isDigit(t_[pos_ + 1]) || (t_[pos_ + 1] == '.' && pos_ + 2 < end_ && isDigit(t_[pos_ + 2])))) {
        size_t p = pos_ + 1;
        while (p < end_ && isDigit(t_[p])) ++p;
        bool exponent = p < end_ && (t_[p] == 'e' || t_[p] == 'E' || t_[p] == 'd' || t_[p] == 'D') &&
                        ((p + 1 < end_ && isDigit(t_[p + 1])) ||
                         (p + 2 < end_ && (t_[p + 1] == '+' || t_[p + 1] == '-') && isDigit(t_[p + 2])));
        bool fraction = p < end_ && t_[p] == '.';
        identLike = !exponent && !fraction;
        // i3x is a name, not 3i followed by x.
        unitFirst = !(identLike && p < end_ && isIdentChar(t_[p]));
      }
      if (unitFirst) {
        ++pos_;
        NodePtr num = number();
        num->offset = at;
        num->value.v = Complex(0.0, num->value.v.real());
        num->value.complex = true;
        if (!identLike) return num;
        // "i3" might also be a matrix or temporary; resolve() decides.
        auto n = makeNode(Node::Kind::Name, at);
        n->name = t_.substr(at, pos_ - at);
        n->ref.idText = n->name;
        n->ref.written = n->name;
        n->ref.offset = at;
        n->imaginary = num->value;
        return n;
      }
      size_t s = pos_;
      while (pos_ < end_ && isIdentChar(t_[pos_])) ++pos_;
      std::string word = t_.substr(s, pos_ - s);
      size_t after = pos_;
      skip();
      bool call = pos_ < end_ && t_[pos_] == '(';
      if (call && (scalarFunctions().count(word) || matrixFunctions().count(word))) {
        auto n = makeNode(Node::Kind::Call, at);
        n->name = word;
        ++pos_;
        n->children.push_back(expression());
        while (peek(',')) {
          ++pos_;
          n->children.push_back(expression());
        }
        expect(')', ("to close the arguments of " + word).c_str());
        return n;
      }
      pos_ = after;
      if (word == "I") {
        auto n = makeNode(Node::Kind::Identity, at);
        if (pos_ < end_ && t_[pos_] == '{') {
          for (auto& it : braces()) {
            if (it.key != "size") eq_.fail(it.keyOffset, "unknown option '" + it.key + "' for I (only size=n)");
            auto list = parseIntList(it.value, eq_, it.valueOffset);
            if (list.size() != 1 || list[0] < 1)
              eq_.fail(it.valueOffset, "size of I must be one positive integer");
            n->size = list[0];
          }
        }
        return n;
      }
      auto n = makeNode(Node::Kind::Name, at);
      n->name = word;
      n->ref.idText = word;
      n->ref.written = word;
      n->ref.offset = at;
      if (pos_ < end_ && t_[pos_] == '{') matrixBraces(*n);
      return n;
    }
    eq_.fail(at, std::string("unexpected '") + c + "'");
  }
};

// Position of the top-level '=' that separates the output name from the expression.
size_t findAssignment(const std::string& t) {
  char quote = 0;
  int depth = 0;
  for (size_t i = 0; i < t.size(); ++i) {
    char c = t[i];
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '(' || c == '{' || c == '[') {
      ++depth;
    } else if (c == ')' || c == '}' || c == ']') {
      --depth;
    } else if (c == '=' && depth == 0) {
      return i;
    }
  }
  return std::string::npos;
}

void resolveNode(Node& n, Equation& eq, const Scope& scope) {
  for (auto& c : n.children) resolveNode(*c, eq, scope);
  if (n.kind == Node::Kind::Constant) {
    if (auto t = scope.temporary(n.name)) {
      n.value = *t;
      return;
    }
    if (auto c = constant(n.name)) {
      n.value = Scalar{*c, false};
      return;
    }
    std::string near = nearestName(n.name, constantNames());
    eq.fail(n.offset, "unknown constant '@" + n.name + "'" + (near.empty() ? "" : "; did you mean '@" + near + "'?"));
  }
  if (n.kind != Node::Kind::Name) return;
  if (!n.forcedMatrix) {
    if (auto t = scope.temporary(n.name)) {
      n.kind = Node::Kind::Constant;
      n.value = *t;
      return;
    }
  }
  if (scope.hasMatrix(n.ref.idText) || (n.ref.braces && scope.hasMatrix(n.ref.baseId))) {
    n.kind = Node::Kind::Matrix;
    n.refIndex = static_cast<int>(eq.refs.size());
    eq.refs.push_back(n.ref);
    return;
  }
  if (!n.forcedMatrix) {
    if (auto c = constant(n.name)) {
      n.kind = Node::Kind::Constant;
      n.value = Scalar{*c, false};
      return;
    }
    if (n.imaginary) {
      n.kind = Node::Kind::Number;
      n.value = *n.imaginary;
      return;
    }
    if (n.name == "i" || n.name == "j") {
      n.kind = Node::Kind::Number;
      n.value = Scalar{Complex(0.0, 1.0), true};
      return;
    }
  }
  std::string near = scope.suggestMatrix(n.ref.idText);
  if (near.empty() && !n.forcedMatrix) near = nearestName(n.name, constantNames());
  eq.fail(n.offset, "no matrix '" + n.ref.idText + "'" + (n.forcedMatrix ? "" : " (nor a scalar or constant of that name)") +
                        (near.empty() ? "" : "; did you mean '" + near + "'?"));
}

}  // namespace

// Manual 2.5: the one table of constants is the parameter engine's.
std::optional<double> constant(const std::string& name) {
  if (const auto* c = parameters::findConstant(name)) return c->value;
  return std::nullopt;
}

std::vector<std::string> constantNames() {
  std::vector<std::string> names;
  for (const auto& c : parameters::constants()) names.push_back(c.name);
  return names;
}

SourceLoc Equation::locAt(size_t offset) const {
  SourceLoc where = loc;
  offset = std::min(offset, text.size());
  size_t lines = static_cast<size_t>(std::count(text.begin(), text.begin() + static_cast<long>(offset), '\n'));
  if (lines == 0) {
    if (where.column > 0) where.column += static_cast<int>(offset);
    else where.column = static_cast<int>(offset) + 1;
    return where;
  }
  size_t lineStart = text.rfind('\n', offset == 0 ? 0 : offset - 1) + 1;
  size_t lineEnd = text.find('\n', lineStart);
  if (where.line > 0) where.line += static_cast<int>(lines);
  where.column = static_cast<int>(offset - lineStart) + 1;
  where.lineText = text.substr(lineStart, lineEnd == std::string::npos ? std::string::npos : lineEnd - lineStart);
  return where;
}

void Equation::fail(size_t offset, const std::string& message) const {
  throw Error("alge: " + message, locAt(offset));
}

std::vector<int64_t> parseIntList(const std::string& textIn, const Equation& eq, size_t offset) {
  std::string s = trim(textIn);
  if (!s.empty() && s.front() == '(') {
    if (s.back() != ')') eq.fail(offset, "unbalanced '(' in the list");
    s = s.substr(1, s.size() - 2);
  }
  std::vector<int64_t> out;
  size_t start = 0;
  while (start <= s.size()) {
    size_t comma = s.find(',', start);
    std::string item = trim(s.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (item.empty()) eq.fail(offset, "empty item in the list '" + textIn + "'");
    // "a to b [by c]"
    std::vector<std::string> words;
    {
      size_t p = 0;
      while (p < item.size()) {
        while (p < item.size() && std::isspace(static_cast<unsigned char>(item[p]))) ++p;
        size_t q = p;
        while (q < item.size() && !std::isspace(static_cast<unsigned char>(item[q]))) ++q;
        if (q > p) words.push_back(item.substr(p, q - p));
        p = q;
      }
    }
    auto toInt = [&](const std::string& w) -> int64_t {
      char* endp = nullptr;
      long long v = std::strtoll(w.c_str(), &endp, 10);
      if (w.empty() || *endp != '\0') eq.fail(offset, "'" + w + "' is not an integer in the list '" + textIn + "'");
      return v;
    };
    if (words.size() == 1) {
      out.push_back(toInt(words[0]));
    } else if ((words.size() == 3 && words[1] == "to") || (words.size() == 5 && words[1] == "to" && words[3] == "by")) {
      int64_t a = toInt(words[0]), b = toInt(words[2]), step = words.size() == 5 ? toInt(words[4]) : 1;
      if (step == 0 || (b - a) / step < 0) eq.fail(offset, "the range '" + item + "' is empty or never ends");
      if ((b - a) / step > 10000000) eq.fail(offset, "the range '" + item + "' is too long");
      for (int64_t v = a; step > 0 ? v <= b : v >= b; v += step) out.push_back(v);
    } else {
      eq.fail(offset, "cannot read '" + item + "' as an integer or 'i to j [by k]'");
    }
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

Equation parseEquation(const std::string& text, const SourceLoc& loc) {
  Equation eq;
  eq.text = text;
  eq.loc = loc;
  size_t assign = findAssignment(text);
  if (assign == std::string::npos)
    eq.fail(0, "expected an equation 'name = expression' (got '" + trim(text) + "')");
  std::string lhsRaw = text.substr(0, assign);
  size_t lead = lhsRaw.find_first_not_of(" \t\r\n");
  eq.lhsOffset = lead == std::string::npos ? 0 : lead;
  eq.lhs = trim(lhsRaw);
  if (eq.lhs.size() >= 2 && (eq.lhs.front() == '"' || eq.lhs.front() == '\'') && eq.lhs.back() == eq.lhs.front())
    eq.lhs = eq.lhs.substr(1, eq.lhs.size() - 2);
  if (trim(eq.lhs).empty()) eq.fail(eq.lhsOffset, "missing output name before '='");

  size_t b = text.find_first_not_of(" \t\r\n", assign + 1);
  if (b == std::string::npos) eq.fail(text.size(), "missing expression after '='");
  size_t e = text.find_last_not_of(" \t\r\n") + 1;
  eq.rhsOffset = b;
  // A wholly quoted right side: the quotes only protect commas (10.5), unless
  // what they hold is a matrix id.
  char q = text[b];
  if ((q == '"' || q == '\'') && e - b >= 2 && text[e - 1] == q && text.find(q, b + 1) == e - 1) {
    try {
      Parser inner(eq, b + 1, e - 1);
      eq.rhs = inner.parseAll();
      return eq;
    } catch (const Error&) {
      Parser whole(eq, b, e);
      try {
        eq.rhs = whole.parseAll();
        return eq;
      } catch (const Error&) {
      }
      Parser again(eq, b + 1, e - 1);
      eq.rhs = again.parseAll();  // rethrows the first, more useful, error
      return eq;
    }
  }
  Parser p(eq, b, e);
  eq.rhs = p.parseAll();
  return eq;
}

void resolve(Equation& eq, const Scope& scope) {
  eq.refs.clear();
  resolveNode(*eq.rhs, eq, scope);
}

}  // namespace flaps::commands::alge
