// rename (manual 10.18; docs/rename.md).
#pragma once

#include <utility>

#include "flaps/commands/command.h"

namespace flaps::commands {

// The renames `old to new` means (10.18), as (stored id, new id) pairs, in
// catalog order; changes nothing. `old` and `new` are each a name, one or more
// attributes (with or without values), or both. A bare first word of `old` is
// a matrix name when some matrix has that name, otherwise an attribute name.
// The i-th attribute of `old` becomes the i-th attribute of `new` (keeping its
// value when `new` gives none, and its place in the id); attributes of `old`
// beyond those of `new` are removed, extra attributes of `new` are added.
std::vector<std::pair<db::MatrixId, db::MatrixId>> planRename(const std::string& oldText,
                                                              const std::string& newText,
                                                              const db::Database& database,
                                                              const SourceLoc& where = {});
// Applies a plan: every rename at once (so a<->b swaps work), keeping the
// catalog order; an object already stored under a new id is replaced.
void applyRename(const std::vector<std::pair<db::MatrixId, db::MatrixId>>& plan,
                 db::Database& database);

class RenameCommand : public Command {
 public:
  std::string name() const override { return "rename"; }
  std::string summary() const override { return "change matrix names, attribute names or attribute values (old to new)"; }
  std::vector<lang::OptionInfo> options() const override;
  void run(const lang::CommandCall& call, Context& ctx) override;
};

}  // namespace flaps::commands
