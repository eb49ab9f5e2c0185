// Typed option accessors (manual 10.1, 2.4). All wording of option errors
// lives here so that every command reports them the same way.
#include "flaps/language/options.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>

#include "flaps/language/expand.h"

namespace flaps::lang {

std::string text(const Value& v) {
  try {
    return expandAtUse(v.text);
  } catch (Error& e) {
    throw Error(e.what(), v.loc);
  }
}

// ---------------------------------------------------------------- numbers

// One real number in the forms of 2.4; `pos` advances past it.
static bool scanReal(std::string_view s, size_t& pos, double& out) {
  size_t i = pos;
  std::string buf;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) buf += s[i++];
  size_t digits = 0;
  while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]))) buf += s[i++], ++digits;
  if (i < s.size() && s[i] == '.') {
    buf += s[i++];
    while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]))) buf += s[i++], ++digits;
  }
  if (digits == 0) return false;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E' || s[i] == 'd' || s[i] == 'D')) {
    size_t j = i + 1;
    std::string ex = "e";
    if (j < s.size() && (s[j] == '+' || s[j] == '-')) ex += s[j++];
    size_t ed = 0;
    while (j < s.size() && std::isdigit(static_cast<unsigned char>(s[j]))) ex += s[j++], ++ed;
    if (ed > 0) {  // otherwise the letter is not ours (e.g. the 'i' of "2i" is handled by the caller)
      buf += ex;
      i = j;
    }
  }
  out = std::strtod(buf.c_str(), nullptr);
  pos = i;
  return true;
}

static bool isImagUnit(char c) { return c == 'i' || c == 'j' || c == 'I' || c == 'J'; }

std::optional<std::complex<double>> parseNumber(std::string_view s) {
  auto trim = [](std::string_view t) {
    while (!t.empty() && std::isspace(static_cast<unsigned char>(t.front()))) t.remove_prefix(1);
    while (!t.empty() && std::isspace(static_cast<unsigned char>(t.back()))) t.remove_suffix(1);
    return t;
  };
  s = trim(s);
  if (s.empty()) return std::nullopt;
  if (s.front() != '(') {
    size_t pos = 0;
    double x;
    if (!scanReal(s, pos, x) || pos != s.size()) return std::nullopt;
    return std::complex<double>(x, 0.0);
  }
  if (s.back() != ')') return std::nullopt;
  std::string t;  // contents without blanks
  for (char c : s.substr(1, s.size() - 2))
    if (!std::isspace(static_cast<unsigned char>(c))) t += c;
  if (t.empty()) return std::nullopt;
  // Terms: [sign] number [i] | [sign] i number ; at most one real and one imaginary.
  double re = 0, im = 0;
  bool haveRe = false, haveIm = false;
  size_t p = 0;
  while (p < t.size()) {
    double sign = 1;
    if (t[p] == '+' || t[p] == '-') {
      sign = t[p] == '-' ? -1 : 1;
      ++p;
    } else if (p != 0) {
      return std::nullopt;
    }
    bool imag = false;
    if (p < t.size() && isImagUnit(t[p])) {
      imag = true;
      ++p;
    }
    double x = 1;
    size_t q = p;
    bool num = scanReal(t, q, x) && (t[p] != '+' && t[p] != '-');
    if (num) p = q;
    else if (!imag) return std::nullopt;
    else x = 1;  // "(1+i)"
    if (!imag && p < t.size() && isImagUnit(t[p])) {
      imag = true;
      ++p;
    }
    if (imag) {
      if (haveIm) return std::nullopt;
      haveIm = true;
      im = sign * x;
    } else {
      if (haveRe) return std::nullopt;
      haveRe = true;
      re = sign * x;
    }
  }
  return std::complex<double>(re, im);
}

[[noreturn]] void fail(const Value& v, const std::string& message) { throw Error(message, v.loc); }
[[noreturn]] void fail(const Option& o, const std::string& message) { throw Error(message, o.loc); }

// A literal beyond the range of a double reads as inf: an error, not a value.
static void checkRange(const Value& v, const std::string& t, const std::optional<std::complex<double>>& z) {
  if (z && !(std::isfinite(z->real()) && std::isfinite(z->imag())))
    fail(v, "number \"" + t + "\" is out of range (magnitudes up to 1.8e308)");
}

double toReal(const Value& v) {
  std::string t = text(v);
  auto z = parseNumber(t);
  checkRange(v, t, z);
  if (!z) fail(v, "expected a number, found \"" + t + "\"");
  if (z->imag() != 0) fail(v, "expected a real number, found the complex number \"" + t + "\"");
  return z->real();
}

std::complex<double> toComplex(const Value& v) {
  std::string t = text(v);
  auto z = parseNumber(t);
  checkRange(v, t, z);
  if (!z) fail(v, "expected a (complex) number, found \"" + t + "\"");
  return *z;
}

int64_t toInt(const Value& v) {
  std::string t = text(v);
  auto z = parseNumber(t);
  if (!z || z->imag() != 0 || std::nearbyint(z->real()) != z->real() || std::fabs(z->real()) > 9.0e18)
    fail(v, "expected an integer, found \"" + t + "\"");
  return static_cast<int64_t>(z->real());
}

bool toBool(const Value& v) {
  std::string t = text(v);
  std::string l;
  for (char c : t) l += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (l == "true" || l == "yes" || l == "on" || l == "1" || l == "t") return true;
  if (l == "false" || l == "no" || l == "off" || l == "0" || l == "f") return false;
  fail(v, "expected true/false (yes/no, on/off, 1/0), found \"" + t + "\"");
}

// ---------------------------------------------------------------- lists

namespace {

struct Item {
  std::string text;  // quotes removed when the whole item was quoted
  bool quoted = false;
};

// Splits a list body at top-level commas (outside quotes and parentheses).
std::vector<std::string> splitTop(std::string_view s, char sep) {
  std::vector<std::string> parts;
  std::string cur;
  int depth = 0;
  char quote = 0;
  for (char c : s) {
    if (quote) {
      if (c == quote) quote = 0;
      cur += c;
    } else if (c == '"' || c == '\'') {
      quote = c;
      cur += c;
    } else if (c == '(' || c == '[') {
      ++depth;
      cur += c;
    } else if ((c == ')' || c == ']') && depth > 0) {
      --depth;
      cur += c;
    } else if (c == sep && depth == 0) {
      parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  parts.push_back(cur);
  return parts;
}

// Splits an item into words at blanks outside quotes and parentheses.
std::vector<Item> words(std::string_view s) {
  std::vector<Item> out;
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    if (i >= s.size()) break;
    Item it;
    if (s[i] == '"' || s[i] == '\'') {
      char q = s[i];
      size_t close = s.find(q, i + 1);
      if (close == std::string_view::npos) throw Error("unterminated quote in list");
      it.text = std::string(s.substr(i + 1, close - i - 1));
      it.quoted = true;
      i = close + 1;
    } else {
      int depth = 0;
      while (i < s.size() && (depth > 0 || !std::isspace(static_cast<unsigned char>(s[i])))) {
        if (s[i] == '(') ++depth;
        if (s[i] == ')') --depth;
        it.text += s[i++];
      }
    }
    out.push_back(it);
  }
  return out;
}

std::string trimmed(std::string_view t) {
  while (!t.empty() && std::isspace(static_cast<unsigned char>(t.front()))) t.remove_prefix(1);
  while (!t.empty() && std::isspace(static_cast<unsigned char>(t.back()))) t.remove_suffix(1);
  return std::string(t);
}

// The items of a list value; each is one word or "a to b [by k]" (3 or 5 words).
std::vector<std::vector<Item>> listItems(const Value& v, bool allowBareRange) {
  std::string t = trimmed(text(v));
  std::vector<std::string> parts;
  bool paren = false;
  if (v.quote == Quote::None && t.size() >= 2 && t.front() == '(' && t.back() == ')') {
    // "(1+i2)" is a complex number, not a list of one.
    std::string body = t.substr(1, t.size() - 2);
    if (!parseNumber(t) || body.find(',') != std::string::npos) {
      parts = splitTop(body, ',');
      paren = true;
    }
  }
  std::vector<std::vector<Item>> items;
  if (!paren) {
    if (v.quote != Quote::None) return {{Item{t, true}}};
    std::vector<Item> w = words(t);
    if (!allowBareRange || w.size() <= 1) return {{Item{t, false}}};
    items.push_back(w);
    return items;
  }
  for (const auto& p : parts) {
    std::vector<Item> w = words(p);
    if (w.empty()) fail(v, "empty item in list \"" + t + "\"");
    items.push_back(w);
  }
  return items;
}

void checkRangeShape(const Value& v, const std::vector<Item>& w) {
  bool ok = (w.size() == 3 && !w[1].quoted && w[1].text == "to") ||
            (w.size() == 5 && !w[1].quoted && w[1].text == "to" && !w[3].quoted && w[3].text == "by");
  if (!ok) {
    std::string joined;
    for (auto& x : w) joined += (joined.empty() ? "" : " ") + x.text;
    fail(v, "bad list item \"" + joined + "\": expected \"a\", \"a to b\" or \"a to b by c\"");
  }
}

double realOf(const Value& v, const std::string& s) {
  auto z = parseNumber(s);
  checkRange(v, s, z);
  if (!z || z->imag() != 0) fail(v, "expected a number in list, found \"" + s + "\"");
  return z->real();
}

int64_t intOf(const Value& v, const std::string& s) {
  double x = realOf(v, s);
  if (std::nearbyint(x) != x || std::fabs(x) > 9.0e18)
    fail(v, "expected an integer in list, found \"" + s + "\"");
  return static_cast<int64_t>(x);
}

constexpr size_t kMaxList = 10'000'000;  // a typo like "1 to 1e12" must not exhaust memory

}  // namespace

std::vector<int64_t> toIntList(const Value& v) {
  std::vector<int64_t> out;
  for (const auto& w : listItems(v, true)) {
    if (w.size() == 1) {
      out.push_back(intOf(v, w[0].text));
      continue;
    }
    checkRangeShape(v, w);
    int64_t a = intOf(v, w[0].text), b = intOf(v, w[2].text);
    int64_t k = w.size() == 5 ? intOf(v, w[4].text) : (b >= a ? 1 : -1);
    if (k == 0 || (b - a) / k < 0) fail(v, "list range never reaches its end (step " + std::to_string(k) + ")");
    if (static_cast<uint64_t>((b - a) / k) > kMaxList) fail(v, "list range is too long");
    for (int64_t x = a; k > 0 ? x <= b : x >= b; x += k) out.push_back(x);
  }
  return out;
}

std::vector<double> toRealList(const Value& v) {
  std::vector<double> out;
  for (const auto& w : listItems(v, true)) {
    if (w.size() == 1) {
      out.push_back(realOf(v, w[0].text));
      continue;
    }
    checkRangeShape(v, w);
    double a = realOf(v, w[0].text), b = realOf(v, w[2].text);
    double k = w.size() == 5 ? realOf(v, w[4].text) : (b >= a ? 1.0 : -1.0);
    if (k == 0 || (b - a) / k < 0) fail(v, "list range never reaches its end");
    // Count the points with a relative tolerance so (1.0 to 2.5 by 0.5) includes 2.5.
    double steps = (b - a) / k;
    if (steps > static_cast<double>(kMaxList)) fail(v, "list range is too long");
    auto n = static_cast<int64_t>(std::floor(steps + 1e-9 * std::max(1.0, steps)));
    for (int64_t i = 0; i <= n; ++i) out.push_back(a + static_cast<double>(i) * k);
  }
  return out;
}

// String ranges: the two ends share a prefix and a suffix; what differs is
// either a number ("x1" to "x10") or one character ("...AAA" to "...AEA").
static std::vector<std::string> stringRange(const Value& v, const std::string& a, const std::string& b,
                                            int64_t step, bool haveStep) {
  size_t p = 0;
  while (p < a.size() && p < b.size() && a[p] == b[p]) ++p;
  auto digit = [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; };
  while (p > 0 && digit(a[p - 1]) &&
         ((p < a.size() && digit(a[p])) || (p < b.size() && digit(b[p])) || p == a.size() || p == b.size()))
    --p;
  size_t s = 0;
  while (s < a.size() - p && s < b.size() - p && a[a.size() - 1 - s] == b[b.size() - 1 - s]) ++s;
  while (s > 0 && digit(a[a.size() - s]) &&
         ((a.size() - s > p && digit(a[a.size() - s - 1])) || (b.size() - s > p && digit(b[b.size() - s - 1]))))
    --s;
  std::string prefix = a.substr(0, p), suffix = a.substr(a.size() - s);
  std::string ma = a.substr(p, a.size() - p - s), mb = b.substr(p, b.size() - p - s);
  std::vector<std::string> out;
  bool allDigits = !ma.empty() && !mb.empty() && std::all_of(ma.begin(), ma.end(), digit) &&
                   std::all_of(mb.begin(), mb.end(), digit) && ma.size() < 18 && mb.size() < 18;
  if (allDigits) {
    int64_t x0 = std::stoll(ma), x1 = std::stoll(mb);
    int64_t k = haveStep ? step : (x1 >= x0 ? 1 : -1);
    if (k == 0 || (x1 - x0) / k < 0) fail(v, "string range \"" + a + "\" to \"" + b + "\" never reaches its end");
    if (static_cast<uint64_t>((x1 - x0) / k) > kMaxList) fail(v, "list range is too long");
    size_t width = (ma.size() > 1 && ma[0] == '0') ? ma.size() : 0;  // keep zero padding (m01 to m10)
    for (int64_t x = x0; k > 0 ? x <= x1 : x >= x1; x += k) {
      std::string num = std::to_string(x);
      if (num.size() < width) num.insert(0, width - num.size(), '0');
      out.push_back(prefix + num + suffix);
    }
    return out;
  }
  if (ma.size() == 1 && mb.size() == 1) {
    int k = haveStep ? static_cast<int>(step) : (mb[0] >= ma[0] ? 1 : -1);
    if (k == 0 || (mb[0] - ma[0]) / k < 0)
      fail(v, "string range \"" + a + "\" to \"" + b + "\" never reaches its end");
    for (int c = ma[0]; k > 0 ? c <= mb[0] : c >= mb[0]; c += k)
      out.push_back(prefix + static_cast<char>(c) + suffix);
    return out;
  }
  fail(v, "cannot form a range from \"" + a + "\" to \"" + b +
              "\": they must differ in a number or in one character");
}

std::vector<std::string> toStringList(const Value& v) {
  std::vector<std::string> out;
  for (const auto& w : listItems(v, false)) {
    if (w.size() == 1) {
      out.push_back(w[0].text);
      continue;
    }
    checkRangeShape(v, w);
    int64_t k = w.size() == 5 ? intOf(v, w[4].text) : 0;
    auto r = stringRange(v, w[0].text, w[2].text, k, w.size() == 5);
    out.insert(out.end(), r.begin(), r.end());
  }
  return out;
}

// ---------------------------------------------------------------- OptionReader

OptionReader::OptionReader(const CommandCall& call, std::vector<OptionInfo> known)
    : call_(call), known_(std::move(known)), used_(call.options.size(), false) {}

const Option* OptionReader::find(std::string_view keyword, bool allowRepeat) {
  const Option* found = nullptr;
  for (size_t i = 0; i < call_.options.size(); ++i) {
    const Option& o = call_.options[i];
    if (o.form != Option::Form::Keyword || o.key.quote != Quote::None || o.key.text != keyword) continue;
    if (found && !allowRepeat)
      fail(o, "option '" + std::string(keyword) + "' given more than once for " + call_.name);
    if (!found) found = &o;
    used_[i] = true;
  }
  return found;
}

std::vector<const Option*> OptionReader::findAll(std::string_view keyword) {
  std::vector<const Option*> all;
  for (size_t i = 0; i < call_.options.size(); ++i) {
    const Option& o = call_.options[i];
    if (o.form == Option::Form::Keyword && o.key.quote == Quote::None && o.key.text == keyword) {
      all.push_back(&o);
      used_[i] = true;
    }
  }
  return all;
}

static const Value& valueOf(const Option& o, const std::string& cmd) {
  if (!o.value) fail(o, "option '" + o.key.text + "' of " + cmd + " needs a value (" + o.key.text + "=...)");
  return *o.value;
}

std::string OptionReader::getString(std::string_view key, const std::string& dflt) {
  auto s = getString(key);
  return s ? *s : dflt;
}

std::optional<std::string> OptionReader::getString(std::string_view key) {
  const Option* o = find(key);
  if (!o) return std::nullopt;
  return text(valueOf(*o, call_.name));
}

int64_t OptionReader::getInt(std::string_view key, int64_t dflt) {
  const Option* o = find(key);
  return o ? toInt(valueOf(*o, call_.name)) : dflt;
}

double OptionReader::getReal(std::string_view key, double dflt) {
  const Option* o = find(key);
  return o ? toReal(valueOf(*o, call_.name)) : dflt;
}

bool OptionReader::getFlag(std::string_view key) {
  const Option* o = find(key);
  if (!o) return false;
  return o->value ? toBool(*o->value) : true;
}

std::vector<int64_t> OptionReader::getIntList(std::string_view key) {
  const Option* o = find(key);
  return o ? toIntList(valueOf(*o, call_.name)) : std::vector<int64_t>{};
}

std::vector<double> OptionReader::getRealList(std::string_view key) {
  const Option* o = find(key);
  return o ? toRealList(valueOf(*o, call_.name)) : std::vector<double>{};
}

std::vector<std::string> OptionReader::getStringList(std::string_view key) {
  const Option* o = find(key);
  return o ? toStringList(valueOf(*o, call_.name)) : std::vector<std::string>{};
}

std::vector<const Option*> OptionReader::unused() const {
  std::vector<const Option*> out;
  for (size_t i = 0; i < call_.options.size(); ++i)
    if (!used_[i]) out.push_back(&call_.options[i]);
  return out;
}

void OptionReader::markUsed(const Option* opt) {
  for (size_t i = 0; i < call_.options.size(); ++i)
    if (&call_.options[i] == opt) used_[i] = true;
}

void OptionReader::rejectUnused() const {
  for (size_t i = 0; i < call_.options.size(); ++i) {
    if (used_[i]) continue;
    const Option& o = call_.options[i];
    std::vector<std::string> names;
    for (const auto& k : known_) names.push_back(k.name);
    std::string what = o.form == Option::Form::Keyword ? o.key.text : o.rawText;
    std::string msg = "unknown option '" + what + "' for " + call_.name;
    std::string near = o.form == Option::Form::Keyword ? nearestName(o.key.text, names) : "";
    if (!near.empty()) msg += "; did you mean '" + near + "'?";
    else if (!names.empty() && names.size() <= 12) {
      msg += " (known options:";
      for (const auto& nm : names) msg += " " + nm;
      msg += ")";
    }
    fail(o, msg);
  }
}

}  // namespace flaps::lang
