#include "commands/restore.h"
#include "commands/save.h"

#include "flaps/database/savefile.h"

namespace flaps::commands {

std::vector<lang::OptionInfo> RestoreCommand::options() const { return {}; }

void RestoreCommand::run(const lang::CommandCall& call, Context& ctx) {
  lang::OptionReader opts(call, options());
  std::vector<std::pair<std::string, SourceLoc>> paths;
  for (const lang::Option* o : opts.unused()) {
    if (o->form != lang::Option::Form::Keyword || o->value)
      lang::fail(*o, "restore takes savefile names only, e.g. restore{stab1.sf}");
    for (const auto& p : lang::toStringList(o->key)) paths.emplace_back(p, o->key.loc);
    opts.markUsed(o);
  }
  if (paths.empty()) paths.emplace_back("savefile", call.loc);
  for (const auto& [name, loc] : paths) {
    std::vector<db::Entry> entries;
    try {
      // Everything is read and checked before the database changes, so a
      // damaged file restores nothing rather than half.
      entries = db::readSavefile(ctx.resolveFile(name));
    } catch (Error& e) {
      throw Error(e.what(), loc);
    }
    size_t matrices = 0;
    for (auto& e : entries) {
      if (auto saved = std::dynamic_pointer_cast<SavedParameters>(e.object)) {
        ctx.parameters = std::make_shared<parameters::ParameterTable>(saved->table);
        *ctx.out << "restored the parameter table from " << name << '\n';
        continue;
      }
      ctx.database.put(e.id, e.object);
      ++matrices;
    }
    *ctx.out << "restored " << matrices << (matrices == 1 ? " matrix" : " matrices")
             << " from " << name << '\n';
  }
}

}  // namespace flaps::commands
