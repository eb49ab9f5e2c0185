#include "number.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <string>

namespace flaps::db {

namespace {

bool isDigit(char c) { return c >= '0' && c <= '9'; }

// Length of the longest prefix of s that is a real number of section 2.4
// (0 if none); `allowSign` for a leading + or -.
size_t realPrefix(std::string_view s, bool allowSign) {
  size_t i = 0;
  if (allowSign && i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
  size_t digits = 0;
  while (i < s.size() && isDigit(s[i])) ++i, ++digits;
  if (i < s.size() && s[i] == '.') {
    ++i;
    while (i < s.size() && isDigit(s[i])) ++i, ++digits;
  }
  if (digits == 0) return 0;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E' || s[i] == 'd' || s[i] == 'D')) {
    size_t j = i + 1;
    if (j < s.size() && (s[j] == '+' || s[j] == '-')) ++j;
    size_t ed = 0;
    while (j < s.size() && isDigit(s[j])) ++j, ++ed;
    if (ed > 0) i = j;  // "1e" alone: the 'e' is not part of the number
  }
  return i;
}

double toDouble(std::string_view s) {
  std::string t(s);
  for (char& c : t)
    if (c == 'd' || c == 'D') c = 'e';
  return std::strtod(t.c_str(), nullptr);
}

std::optional<double> parseReal(std::string_view s) {
  size_t n = realPrefix(s, true);
  if (n == 0 || n != s.size()) return std::nullopt;
  return toDouble(s);
}

}  // namespace

std::optional<std::complex<double>> parseAttributeNumber(std::string_view s) {
  if (s.empty()) return std::nullopt;
  if (s.front() != '(') {
    auto r = parseReal(s);
    if (!r) return std::nullopt;
    return std::complex<double>(*r, 0.0);
  }
  if (s.back() != ')') return std::nullopt;
  std::string t;
  for (char c : s.substr(1, s.size() - 2))
    if (!std::isspace(static_cast<unsigned char>(c))) t += c;
  // u, then a sign, then either "i"v / "j"v or v"i" / v"j".
  size_t n = realPrefix(t, true);
  if (n == 0 || n >= t.size() || (t[n] != '+' && t[n] != '-')) return std::nullopt;
  double u = toDouble(std::string_view(t).substr(0, n));
  double sign = t[n] == '-' ? -1.0 : 1.0;
  std::string_view rest = std::string_view(t).substr(n + 1);
  if (rest.empty()) return std::nullopt;
  std::string_view mag;
  if (rest.front() == 'i' || rest.front() == 'j') mag = rest.substr(1);
  else if (rest.back() == 'i' || rest.back() == 'j') mag = rest.substr(0, rest.size() - 1);
  else return std::nullopt;
  size_t m = realPrefix(mag, false);
  if (m == 0 || m != mag.size()) return std::nullopt;
  return std::complex<double>(u, sign * toDouble(mag));
}

bool numbersEqual(std::complex<double> a, std::complex<double> b, int nsig) {
  if (a == b) return true;
  if (nsig < 1) nsig = 1;
  double tol = 0.5 * std::pow(10.0, 1 - nsig);
  double scale = std::max(std::abs(a), std::abs(b));
  if (!std::isfinite(scale)) return false;
  return std::abs(a - b) <= tol * scale;
}

}  // namespace flaps::db
