#include "commands/rename.h"

#include <algorithm>
#include <regex>

namespace flaps::commands {

namespace {

struct Part {
  std::string name;
  std::optional<std::string> value;
};

std::string trim(const std::string& s) {
  size_t b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

std::vector<Part> splitParts(const std::string& text, const SourceLoc& where) {
  std::vector<Part> parts;
  size_t start = 0;
  while (start <= text.size()) {
    size_t comma = text.find(',', start);
    if (comma == std::string::npos) comma = text.size();
    std::string item = trim(text.substr(start, comma - start));
    if (item.empty()) throw Error("rename: empty item in \"" + text + "\"", where);
    size_t eq = item.find('=');
    Part p;
    if (eq == std::string::npos) {
      p.name = item;
    } else {
      p.name = trim(item.substr(0, eq));
      p.value = trim(item.substr(eq + 1));
      if (p.name.empty() || p.value->empty())
        throw Error("rename: bad attribute \"" + item + "\"", where);
    }
    if (p.name.find_first_of(" \t") != std::string::npos || p.name == "...")
      throw Error("rename: bad item \"" + item + "\"", where);
    parts.push_back(p);
    start = comma + 1;
  }
  return parts;
}

}  // namespace

std::vector<std::pair<db::MatrixId, db::MatrixId>> planRename(const std::string& oldText,
                                                              const std::string& newText,
                                                              const db::Database& database,
                                                              const SourceLoc& where) {
  std::vector<Part> oldParts = splitParts(oldText, where);
  std::vector<Part> newParts = splitParts(newText, where);
  const int nsig = database.significantFigures();
  const auto& entries = database.entries();

  std::string oldName;
  size_t k = 0;
  if (!oldParts[0].value) {
    bool isName = std::any_of(entries.begin(), entries.end(),
                              [&](const db::Entry& e) { return e.id.name() == oldParts[0].name; });
    if (isName) oldName = oldParts[k++].name;
  }
  std::vector<Part> oldAttrs(oldParts.begin() + static_cast<long>(k), oldParts.end());
  std::string newName;
  size_t j = 0;
  if (!oldName.empty() && !newParts[0].value) newName = newParts[j++].name;
  std::vector<Part> newAttrs(newParts.begin() + static_cast<long>(j), newParts.end());
  for (size_t i = oldAttrs.size(); i < newAttrs.size(); ++i)
    if (!newAttrs[i].value)
      throw Error("rename: the new attribute \"" + newAttrs[i].name +
                  "\" needs a value (it replaces no attribute of \"" + oldText + "\")", where);

  std::vector<std::pair<db::MatrixId, db::MatrixId>> plan;
  for (const auto& e : entries) {
    if (!oldName.empty() && e.id.name() != oldName) continue;
    bool all = true;
    for (const auto& a : oldAttrs) {
      auto v = e.id.attribute(a.name);
      if (!v || (a.value && !db::attributeValuesEqual(*a.value, *v, nsig))) {
        all = false;
        break;
      }
    }
    if (!all) continue;
    // Rebuild the attribute list in its stored order.
    db::MatrixId to(newName.empty() ? e.id.name() : newName);
    size_t added = 0;  // setAttribute merges equal names: a count that falls short is a clash
    for (const auto& a : e.id.attributes()) {
      auto it = std::find_if(oldAttrs.begin(), oldAttrs.end(),
                             [&](const Part& p) { return p.name == a.name; });
      if (it == oldAttrs.end()) {
        to.setAttribute(a.name, a.value);
        ++added;
        continue;
      }
      size_t idx = static_cast<size_t>(it - oldAttrs.begin());
      if (idx >= newAttrs.size()) continue;  // left out of `new`: removed
      to.setAttribute(newAttrs[idx].name, newAttrs[idx].value ? *newAttrs[idx].value : a.value);
      ++added;
    }
    for (size_t i = oldAttrs.size(); i < newAttrs.size(); ++i, ++added)
      to.setAttribute(newAttrs[i].name, *newAttrs[i].value);
    if (to.attributes().size() != added)
      throw Error("rename: \"" + e.id.str() + "\" would get the same attribute twice", where);
    plan.emplace_back(e.id, to);
  }
  if (plan.empty()) {
    if (oldName.empty() && !oldParts[0].value && oldAttrs.size() == oldParts.size())
      throw Error("rename: no matrix has the name or attribute \"" + oldParts[0].name + "\"", where);
    throw Error("rename: no matrix matches \"" + oldText + "\"", where);
  }
  for (size_t a = 0; a < plan.size(); ++a)
    for (size_t b = a + 1; b < plan.size(); ++b)
      if (plan[a].second.sameAs(plan[b].second, nsig))
        throw Error("rename: \"" + plan[a].first.str() + "\" and \"" + plan[b].first.str() +
                    "\" would both become \"" + plan[a].second.str() + "\"", where);
  return plan;
}

void applyRename(const std::vector<std::pair<db::MatrixId, db::MatrixId>>& plan,
                 db::Database& database) {
  const int nsig = database.significantFigures();
  std::vector<db::Entry> next;
  for (const auto& e : database.entries()) {
    auto it = std::find_if(plan.begin(), plan.end(),
                           [&](const auto& p) { return p.first.sameAs(e.id, nsig); });
    next.push_back({it == plan.end() ? e.id : it->second, e.object});
  }
  // Renamed objects win over untouched ones already stored under the new id.
  std::vector<db::Entry> kept;
  for (size_t i = 0; i < next.size(); ++i) {
    bool renamed = std::any_of(plan.begin(), plan.end(),
                               [&](const auto& p) { return p.first.sameAs(database.entries()[i].id, nsig); });
    bool shadowed = !renamed && std::any_of(plan.begin(), plan.end(), [&](const auto& p) {
      return p.second.sameAs(next[i].id, nsig);
    });
    if (!shadowed) kept.push_back(next[i]);
  }
  database.clear();
  for (auto& e : kept) database.put(e.id, e.object);
}

std::vector<lang::OptionInfo> RenameCommand::options() const { return {}; }

void RenameCommand::run(const lang::CommandCall& call, Context& ctx) {
  // "old to new" arrives split at commas into several options; rejoin the
  // text as written and drop quotes (matrix ids contain none).
  std::string text;
  for (const auto& o : call.options) {
    std::string piece = o.rawText;
    if (piece.empty()) piece = o.key.text + (o.value ? "=" + o.value->text : "");
    if (!text.empty()) text += ',';
    text += piece;
  }
  text.erase(std::remove_if(text.begin(), text.end(), [](char c) { return c == '"' || c == '\''; }),
             text.end());
  static const std::regex sep("\\s+to\\s+");
  std::vector<std::string> sides;
  std::sregex_token_iterator it(text.begin(), text.end(), sep, -1), end;
  for (; it != end; ++it) sides.push_back(trim(*it));
  if (sides.size() != 2 || sides[0].empty() || sides[1].empty())
    throw Error("rename needs exactly one \"old to new\", e.g. rename { AEQHH to gaf }", call.loc);
  auto plan = planRename(sides[0], sides[1], ctx.database, call.loc);
  applyRename(plan, ctx.database);
  for (const auto& p : plan) *ctx.out << p.first.str() << " -> " << p.second.str() << '\n';
}

}  // namespace flaps::commands
