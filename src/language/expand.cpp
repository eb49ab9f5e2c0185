#include "flaps/language/expand.h"

#include <cctype>
#include <cstdlib>

#include "flaps/core/error.h"

namespace flaps::lang {

std::optional<std::string> processEnv(const std::string& name) {
  const char* v = std::getenv(name.c_str());
  if (!v) return std::nullopt;
  return std::string(v);
}

static bool nameStart(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; }
static bool nameChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

std::string expandVariables(std::string_view s, const EnvLookup& env, const ExpandRules& rules) {
  std::string out;
  out.reserve(s.size());
  size_t i = 0;
  const size_t n = s.size();
  while (i < n) {
    char c = s[i];
    if (c == '\\' && i + 1 < n && s[i + 1] == '$') {
      if (rules.readTime) {
        ++i;  // shell escape: read the '$' as a reference below
        c = '$';
      } else {
        out += '$';
        i += 2;
        continue;
      }
    }
    if (c != '$') {
      out += c;
      ++i;
      continue;
    }
    // c == '$' at s[i]
    if (i + 1 < n && s[i + 1] == '$') {
      out += rules.readTime ? "$$" : "$";
      i += 2;
      continue;
    }
    size_t start = i;  // the '$'
    std::string name;
    size_t end;
    if (i + 1 < n && s[i + 1] == '{') {
      size_t close = s.find('}', i + 2);
      if (close == std::string_view::npos) throw Error("unterminated ${ in \"" + std::string(s) + "\"");
      name = std::string(s.substr(i + 2, close - i - 2));
      end = close + 1;
      bool ok = !name.empty() && nameStart(name[0]);
      for (char ch : name) ok = ok && nameChar(ch);
      if (!ok) throw Error("bad variable name \"${" + name + "}\"");
    } else if (i + 1 < n && nameStart(s[i + 1])) {
      size_t j = i + 1;
      while (j < n && nameChar(s[j])) ++j;
      name = std::string(s.substr(i + 1, j - i - 1));
      end = j;
    } else {  // a lone '$' is literal
      out += '$';
      ++i;
      continue;
    }
    std::optional<std::string> value = env(name);
    if (!value && !rules.undefinedToEmpty && !(name == rules.assigned && !name.empty())) {
      out.append(s.substr(start, end - start));  // keep for use time
      i = end;
      continue;
    }
    std::string v = value.value_or("");
    if (v.empty() && !rules.assigned.empty() && name == rules.assigned) {
      // An empty self-reference takes one neighbouring list separator with it.
      if (end < n && s[end] == ':') {
        ++end;
      } else if (!out.empty() && out.back() == ':') {
        out.pop_back();
      }
    }
    out += v;
    i = end;
  }
  return out;
}

std::string expandAtUse(std::string_view text) {
  ExpandRules rules;
  rules.readTime = false;
  return expandVariables(text, processEnv, rules);
}

std::string assignedName(std::string_view text) {
  size_t eq = text.find('=');
  if (eq == std::string_view::npos || eq == 0) return {};
  std::string_view name = text.substr(0, eq);
  while (!name.empty() && std::isspace(static_cast<unsigned char>(name.back()))) name.remove_suffix(1);
  while (!name.empty() && std::isspace(static_cast<unsigned char>(name.front()))) name.remove_prefix(1);
  if (name.empty() || !nameStart(name[0])) return {};
  for (char c : name)
    if (!nameChar(c)) return {};
  return std::string(name);
}

}  // namespace flaps::lang
