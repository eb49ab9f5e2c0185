// Matrix ids (manual 2.3): parsing, canonical text and pattern matching.
#include "flaps/database/matrix_id.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <string>

#include "number.h"

namespace flaps::db {

namespace {

std::string_view trim(std::string_view s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

bool endsWithEllipsis(std::string_view s) {
  return s.size() >= 3 && s.substr(s.size() - 3) == "...";
}

// Splits at commas that are not inside parentheses (complex values such as
// "(1,2)" are not a 2.4 form, but a value in parentheses should never be cut).
std::vector<std::string_view> splitTopLevel(std::string_view s) {
  std::vector<std::string_view> parts;
  int depth = 0;
  size_t start = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '(') ++depth;
    else if (s[i] == ')' && depth > 0) --depth;
    else if (s[i] == ',' && depth == 0) {
      parts.push_back(s.substr(start, i - start));
      start = i + 1;
    }
  }
  parts.push_back(s.substr(start));
  return parts;
}

bool hasBlank(std::string_view s) {
  return std::any_of(s.begin(), s.end(),
                     [](char c) { return std::isspace(static_cast<unsigned char>(c)); });
}

[[noreturn]] void syntax(std::string_view text, const std::string& what, const SourceLoc& where) {
  throw Error("invalid matrix id \"" + std::string(text) + "\": " + what, where);
}

}  // namespace

MatrixId MatrixId::parse(std::string_view text, const SourceLoc& where) {
  MatrixId id;
  std::string_view body = trim(text);
  if (body.empty()) syntax(text, "empty", where);
  auto parts = splitTopLevel(body);
  for (size_t k = 0; k < parts.size(); ++k) {
    std::string_view part = trim(parts[k]);
    if (part.empty()) syntax(text, k == 0 ? "empty name" : "empty item between commas", where);
    if (part == "...") {
      if (k + 1 != parts.size()) syntax(text, "\"...\" must come last", where);
      id.ellipsis_ = true;
      continue;
    }
    // "rfi=0.02..." (10.17 example): an ellipsis glued to the last item.
    if (endsWithEllipsis(part)) {
      if (k + 1 != parts.size()) syntax(text, "\"...\" must come last", where);
      id.ellipsis_ = true;
      part = trim(part.substr(0, part.size() - 3));
      if (part.empty()) syntax(text, "empty item before \"...\"", where);
    }
    size_t eq = part.find('=');
    if (eq == std::string_view::npos) {
      if (k != 0) syntax(text, "attribute \"" + std::string(part) + "\" has no value", where);
      if (hasBlank(part)) syntax(text, "blank inside the name", where);
      id.name_ = std::string(part);
      continue;
    }
    std::string_view an = trim(part.substr(0, eq));
    std::string_view av = trim(part.substr(eq + 1));
    if (an.empty()) syntax(text, "attribute with no name", where);
    if (hasBlank(an)) syntax(text, "blank inside attribute name \"" + std::string(an) + "\"", where);
    if (av.empty()) syntax(text, "attribute \"" + std::string(an) + "\" has no value", where);
    if (av.find('=') != std::string_view::npos)
      syntax(text, "two '=' in \"" + std::string(part) + "\"", where);
    if (id.attribute(std::string(an)))
      syntax(text, "attribute \"" + std::string(an) + "\" given twice", where);
    id.attrs_.push_back({std::string(an), std::string(av)});
  }
  if (id.name_.empty() && id.attrs_.empty() && !id.ellipsis_) syntax(text, "empty", where);
  return id;
}

std::optional<std::string> MatrixId::attribute(const std::string& name) const {
  for (const auto& a : attrs_)
    if (a.name == name) return a.value;
  return std::nullopt;
}

void MatrixId::setAttribute(const std::string& name, const std::string& value) {
  for (auto& a : attrs_)
    if (a.name == name) {
      a.value = value;
      return;
    }
  attrs_.push_back({name, value});
}

void MatrixId::removeAttribute(const std::string& name) {
  attrs_.erase(std::remove_if(attrs_.begin(), attrs_.end(),
                              [&](const Attribute& a) { return a.name == name; }),
               attrs_.end());
}

std::string MatrixId::str() const {
  std::string s = name_;
  for (const auto& a : attrs_) {
    if (!s.empty()) s += ',';
    s += a.name + '=' + a.value;
  }
  if (ellipsis_) s += s.empty() ? "..." : ",...";
  return s;
}

bool MatrixId::matches(const MatrixId& stored, int nsig) const {
  if (!name_.empty() && name_ != stored.name_) return false;
  for (const auto& a : attrs_) {
    auto v = stored.attribute(a.name);
    if (!v || !attributeValuesEqual(a.value, *v, nsig)) return false;
  }
  if (ellipsis_ || name_.empty()) return true;
  // Without an ellipsis the stored id may have no attribute the pattern lacks;
  // attribute names are unique, so equal counts mean equal sets.
  return stored.attrs_.size() == attrs_.size();
}

bool MatrixId::sameAs(const MatrixId& other, int nsig) const {
  if (name_ != other.name_ || attrs_.size() != other.attrs_.size()) return false;
  for (const auto& a : attrs_) {
    auto v = other.attribute(a.name);
    if (!v || !attributeValuesEqual(a.value, *v, nsig)) return false;
  }
  return true;
}

bool attributeValuesEqual(const std::string& a, const std::string& b, int nsig) {
  if (a == b) return true;
  auto x = parseAttributeNumber(a);
  auto y = parseAttributeNumber(b);
  if (!x || !y) return false;
  return numbersEqual(*x, *y, nsig);
}

int significantFiguresFromEnvironment() {
  const char* s = std::getenv("AXNSIG");
  if (!s || !*s) return 6;
  char* end = nullptr;
  long n = std::strtol(s, &end, 10);
  while (end && std::isspace(static_cast<unsigned char>(*end))) ++end;
  // Beyond 17 figures doubles cannot distinguish anything more.
  if (!end || *end != '\0' || n <= 0) return 6;
  return static_cast<int>(std::min<long>(n, 17));
}

}  // namespace flaps::db
