#include "flaps/database/database.h"

#include <algorithm>

namespace flaps::db {

Database::Database() : nsig_(significantFiguresFromEnvironment()) {}

void Database::put(const MatrixId& id, ObjectPtr object) {
  if (id.name().empty() || id.ellipsis())
    throw Error("cannot store an object under the pattern \"" + id.str() +
                "\": a stored matrix id needs a name and no \"...\"");
  if (!object) throw Error("cannot store an empty object under \"" + id.str() + "\"");
  for (auto& e : entries_)
    if (e.id.sameAs(id, nsig_)) {
      // Keep the catalog position; the id takes the spelling written last.
      e.id = id;
      e.object = std::move(object);
      return;
    }
  entries_.push_back({id, std::move(object)});
}

ObjectPtr Database::get(const MatrixId& id) const {
  for (const auto& e : entries_)
    if (e.id.sameAs(id, nsig_)) return e.object;
  return nullptr;
}

std::vector<Entry> Database::select(const MatrixId& pattern) const {
  std::vector<Entry> out;
  for (const auto& e : entries_)
    if (pattern.matches(e.id, nsig_)) out.push_back(e);
  return out;
}

std::vector<Entry> Database::selectRegex(const std::regex& re) const {
  std::vector<Entry> out;
  for (const auto& e : entries_)
    if (std::regex_search(e.id.str(), re)) out.push_back(e);
  return out;
}

std::vector<Entry> Database::fetch(const std::string& text, const SourceLoc& where,
                                   bool autoEllipsis) const {
  MatrixId pattern = MatrixId::parse(text, where);
  std::vector<Entry> found = select(pattern);
  if (found.empty() && autoEllipsis && !pattern.ellipsis() && !pattern.name().empty()) {
    pattern.setEllipsis(true);
    found = select(pattern);
  }
  if (found.empty()) {
    std::string msg = "no matrix matches \"" + text + "\"";
    if (!pattern.name().empty()) {
      std::vector<std::string> names;
      for (const auto& e : entries_)
        if (std::find(names.begin(), names.end(), e.id.name()) == names.end())
          names.push_back(e.id.name());
      std::string near = nearestName(pattern.name(), names);
      if (!near.empty() && near != pattern.name()) msg += "; did you mean \"" + near + "\"?";
    }
    throw Error(msg, where);
  }
  return found;
}

Entry Database::fetchOne(const std::string& text, const SourceLoc& where) const {
  auto found = fetch(text, where, true);
  if (found.size() > 1) {
    std::string msg = std::to_string(found.size()) + " matrices match \"" + text +
                      "\" where one is needed:";
    size_t shown = std::min<size_t>(found.size(), 5);
    for (size_t i = 0; i < shown; ++i) msg += " \"" + found[i].id.str() + "\"";
    if (shown < found.size()) msg += " ...";
    throw Error(msg, where);
  }
  return found.front();
}

bool Database::remove(const MatrixId& id) {
  auto it = std::find_if(entries_.begin(), entries_.end(),
                         [&](const Entry& e) { return e.id.sameAs(id, nsig_); });
  if (it == entries_.end()) return false;
  entries_.erase(it);
  return true;
}

size_t Database::removeMatching(const MatrixId& pattern) {
  size_t before = entries_.size();
  entries_.erase(std::remove_if(entries_.begin(), entries_.end(),
                                [&](const Entry& e) { return pattern.matches(e.id, nsig_); }),
                 entries_.end());
  return before - entries_.size();
}

void Database::rename(const MatrixId& from, const MatrixId& to) {
  if (to.name().empty() || to.ellipsis())
    throw Error("cannot rename \"" + from.str() + "\" to the pattern \"" + to.str() + "\"");
  auto it = std::find_if(entries_.begin(), entries_.end(),
                         [&](const Entry& e) { return e.id.sameAs(from, nsig_); });
  if (it == entries_.end()) throw Error("no matrix \"" + from.str() + "\" to rename");
  if (it->id.sameAs(to, nsig_)) {
    it->id = to;
    return;
  }
  ObjectPtr obj = it->object;
  size_t pos = static_cast<size_t>(it - entries_.begin());
  // An existing object under the new id is replaced, as put() would.
  auto old = std::find_if(entries_.begin(), entries_.end(),
                          [&](const Entry& e) { return e.id.sameAs(to, nsig_); });
  if (old != entries_.end()) {
    size_t opos = static_cast<size_t>(old - entries_.begin());
    entries_.erase(old);
    if (opos < pos) --pos;
  }
  entries_[pos].id = to;
  entries_[pos].object = std::move(obj);
}

}  // namespace flaps::db
