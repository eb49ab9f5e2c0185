#include "commands/purge.h"

#include "commands/print.h"

namespace flaps::commands {

std::vector<lang::OptionInfo> PurgeCommand::options() const { return {}; }

void PurgeCommand::run(const lang::CommandCall& call, Context& ctx) {
  lang::OptionReader opts(call, options());
  IdRequest req = collectIds(opts, call);
  opts.rejectUnused();
  if (req.empty()) throw Error("purge needs one or more matrix ids (purge{\"genforce,...\"})", call.loc);
  // No automatic ellipsis: purge{genforce} removes "genforce" only, never
  // every genforce by surprise; write "genforce,..." for that.
  std::vector<db::Entry> doomed = selectIds(req, ctx.database, false, false);
  if (doomed.empty()) {
    std::string what;
    for (const auto& n : req.names) what += (what.empty() ? "" : ", ") + n.text;
    if (what.empty()) what = "the attributes given";
    *ctx.err << "purge: warning: nothing matches " << what;
    if (req.names.size() == 1 && !selectIds(req, ctx.database, true, false).empty())
      *ctx.err << " (\"" << req.names[0].text << ",...\" would select matrices with more attributes)";
    *ctx.err << '\n';
    return;
  }
  for (const auto& e : doomed) {
    ctx.database.remove(e.id);
    *ctx.out << "purged " << e.id.str() << '\n';
  }
}

}  // namespace flaps::commands
