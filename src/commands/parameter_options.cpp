#include "flaps/commands/parameter_options.h"

#include <algorithm>
#include <cctype>

#include "flaps/language/options.h"
#include "flaps/parameterizations/parameterized.h"

namespace flaps::commands {

std::vector<std::string> defineParameterList(const lang::Value& list, parameters::ParameterTable& table) {
  std::vector<std::string> names;
  const std::string whole = lang::text(list);
  for (const std::string& item : lang::toStringList(list)) {
    // The item's own column, so an error points into the list.
    SourceLoc where = list.loc;
    const std::size_t at = whole.find(item);
    if (at != std::string::npos && where.column > 0) where.column += static_cast<int>(at);
    parameters::ParameterDefinition d = parameters::parseParameterDefinition(item, where);
    if (d.rhs != parameters::ParameterDefinition::Rhs::None)
      throw Error("\"" + item + "\": a parameter in this list takes limits, a description or a conversion, " +
                      "not a value or an equation",
                  where);
    try {
      table.get(d.name);  // "undefined parameter ... (did you mean ...)"
      if (d.description || d.hasLimits || d.conversion) table.define(d);
    } catch (Error& e) {
      throw Error(e.what(), e.where().known() ? e.where() : where);
    }
    names.push_back(d.name);
  }
  return names;
}

namespace {

bool identChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

// How often `name` stands as a whole word in `text`.
int wordCount(const std::string& text, const std::string& name) {
  int n = 0;
  for (std::size_t p = text.find(name); p != std::string::npos; p = text.find(name, p + 1)) {
    const bool before = p > 0 && identChar(text[p - 1]);
    const bool after = p + name.size() < text.size() && identChar(text[p + name.size()]);
    if (!before && !after) ++n;
  }
  return n;
}

bool readByAnEquation(const parameters::ParameterTable& table, const std::string& name) {
  for (const auto& n : table.names()) {
    const auto& p = table.get(n);
    if (p.equation.empty()) continue;
    const auto& r = p.equation.refs();
    if (std::find(r.parameters.begin(), r.parameters.end(), name) != r.parameters.end()) return true;
    for (const auto& d : r.derivatives)
      if (d.substr(0, d.find('/')) == name || d.substr(d.find('/') + 1) == name) return true;
  }
  return false;
}

bool aMatrixDependsOn(const db::Database& database, const std::string& name) {
  for (const auto& e : database.entries()) {
    auto m = parameterizations::asParameterized(e.object);
    if (!m) continue;
    const auto deps = m->valueNames();
    if (std::find(deps.begin(), deps.end(), name) != deps.end()) return true;
  }
  return false;
}

}  // namespace

std::vector<std::string> unusedNewParameters(const lang::CommandCall& call, const parameters::ParameterTable& table,
                                             const db::Database& database, const std::vector<std::string>& before) {
  std::vector<std::string> out;
  for (const auto& n : table.names()) {
    if (std::binary_search(before.begin(), before.end(), n)) continue;
    const auto& p = table.get(n);
    // A derived parameter is a result the command computes (5.6 pratio, 5.7 ot parameters).
    if (p.state == parameters::ParamState::Derived || p.state == parameters::ParamState::Active) continue;
    if (n.find('[') != std::string::npos) continue;  // AEKHH[3,5]: made by an element equation (6.3)
    if (wordCount(call.optionsText, n) > 1) continue;
    if (readByAnEquation(table, n) || aMatrixDependsOn(database, n)) continue;
    out.push_back(n);
  }
  return out;
}

std::string unusedParameterWarning(const lang::CommandCall& call, const parameters::ParameterTable& table,
                                   const std::string& name, const std::vector<std::string>& before) {
  (void)table;
  std::vector<std::string> candidates = before, close;
  for (std::string n; close.size() < 3 && !(n = nearestName(name, candidates)).empty();) {
    close.push_back(n);
    candidates.erase(std::find(candidates.begin(), candidates.end(), n));
  }
  std::string msg = call.name + " defines a new parameter " + name + " that nothing uses";
  if (!close.empty()) {
    msg += " (did you mean ";
    for (std::size_t i = 0; i < close.size(); ++i) msg += (i ? (i + 1 == close.size() ? " or " : ", ") : "") + close[i];
    msg += "?)";
  }
  msg += "; a definition of an unknown name creates a parameter (5.6), so the one meant keeps its old value";
  SourceLoc where = call.loc;
  for (const auto& o : call.options) {
    const std::string head = o.form == lang::Option::Form::Keyword ? o.key.text : o.rawText.substr(0, name.size());
    if (head == name && (o.form == lang::Option::Form::Keyword || o.rawText.size() == name.size() ||
                         !identChar(o.rawText[name.size()]))) {
      where = o.loc;
      break;
    }
  }
  return formatMessage("warning", msg, where);
}

std::map<std::string, std::string> equationTexts(const parameters::ParameterTable& table) {
  std::map<std::string, std::string> out;
  for (const auto& n : table.names())
    if (const auto& p = table.get(n); !p.equation.empty()) out[n] = p.equation.text();
  return out;
}

std::vector<std::string> conversionByHandWarnings(const lang::CommandCall& call, const parameters::ParameterTable& table,
                                                  const std::map<std::string, std::string>& before) {
  std::vector<std::string> out;
  for (const auto& [name, text] : equationTexts(table)) {
    if (auto b = before.find(name); b != before.end() && b->second == text) continue;
    std::string squeezed;
    for (char c : text)
      if (!std::isspace(static_cast<unsigned char>(c))) squeezed += c;
    for (const auto& ref : table.get(name).equation.refs().parameters) {
      const auto* p = table.find(ref);
      if (!p || !p->conversion || p->conversion->form != parameters::Conversion::Form::Constant) continue;
      const std::string& k = p->conversion->constant;
      // p*k is the external value, a deliberate conversion; p/k converts an internal value as
      // if it were external.
      for (const char op : {'/'}) {
        const std::string pattern = ref + op + k;
        for (std::size_t at = squeezed.find(pattern); at != std::string::npos; at = squeezed.find(pattern, at + 1)) {
          const bool startsWord = at == 0 || !identChar(squeezed[at - 1]);
          const std::size_t end = at + pattern.size();
          if (!startsWord || (end < squeezed.size() && identChar(squeezed[end]))) continue;
          out.push_back(formatMessage(
              "warning",
              "the equation of " + name + " has " + ref + op + k + ", but equations see internal values (" + ref +
                  " in " + (p->conversion->internal.empty() ? std::string("internal units") : p->conversion->internal) +
                  ", 5.2), so this converts " + ref + " a second time; write " + ref + " alone",
              call.loc));
          break;
        }
      }
    }
  }
  return out;
}

}  // namespace flaps::commands
