// The in-process matrix database shared by every command (manual 2.3).
//
// Objects are stored under their MatrixId in insertion order (catalogs and
// savefiles list them in the order they were created). Storing under an id
// that already exists (to AXNSIG significant figures) replaces the object.
#pragma once

#include <memory>
#include <regex>
#include <string>
#include <vector>

#include "flaps/database/matrix_id.h"
#include "flaps/database/object.h"

namespace flaps::db {

struct Entry {
  MatrixId id;
  ObjectPtr object;
};

class Database {
 public:
  Database();  // nsig from AXNSIG

  int significantFigures() const { return nsig_; }
  void setSignificantFigures(int n) { nsig_ = n; }

  void put(const MatrixId& id, ObjectPtr object);
  // Exact lookup (sameAs); nullptr when absent.
  ObjectPtr get(const MatrixId& id) const;
  template <class T> std::shared_ptr<T> getAs(const MatrixId& id) const {
    return std::dynamic_pointer_cast<T>(get(id));
  }
  // Every entry a pattern selects (MatrixId::matches), in insertion order.
  std::vector<Entry> select(const MatrixId& pattern) const;
  // Entries whose canonical id text matches a regular expression (appendix I).
  std::vector<Entry> selectRegex(const std::regex& re) const;
  // The lookup commands use for a name the user wrote: exact match first; when
  // `autoEllipsis` and nothing matches exactly, the pattern with a trailing
  // "..." (2.3: "some modules automatically add the trailing ellipsis").
  // Throws flaps::Error at `where` when nothing is found.
  std::vector<Entry> fetch(const std::string& text, const SourceLoc& where,
                           bool autoEllipsis = true) const;
  // One object that must exist and be unique; error otherwise.
  Entry fetchOne(const std::string& text, const SourceLoc& where) const;

  bool remove(const MatrixId& id);  // exact; returns whether something was removed
  size_t removeMatching(const MatrixId& pattern);
  void rename(const MatrixId& from, const MatrixId& to);

  const std::vector<Entry>& entries() const { return entries_; }
  void clear() { entries_.clear(); }

 private:
  std::vector<Entry> entries_;
  int nsig_;
};

}  // namespace flaps::db
