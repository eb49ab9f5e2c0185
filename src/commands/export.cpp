#include "commands/export.h"

#include "commands/print.h"
#include "flaps/formats/matfile.h"
#include "flaps/formats/matrix_market.h"
#include "flaps/formats/op4.h"

namespace flaps::commands {

namespace {
bool endsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}
}  // namespace

std::vector<lang::OptionInfo> ExportCommand::options() const {
  return {{"o", "file to write; the extension chooses the format: .mm, .mat, .op4"}};
}

void ExportCommand::run(const lang::CommandCall& call, Context& ctx) {
  lang::OptionReader opts(call, options());
  const lang::Option* oOpt = opts.find("o");
  std::string o = opts.getString("o", "");
  if (opts.find("id"))
    throw Error("export{id=...}: ESA files of solutions are written by the solution commands' "
                "export path, which is not available here yet", call.loc);
  IdRequest req = collectIds(opts, call);
  opts.rejectUnused();
  if (o.empty()) throw Error("export needs o=file (.mm, .mat or .op4)", call.loc);
  if (req.empty()) throw Error("export needs one or more matrix ids", call.loc);
  std::vector<db::Entry> entries = selectIds(req, ctx.database, true, true);
  std::vector<formats::NamedMatrix> mats;
  for (const auto& e : entries) {
    formats::NamedMatrix nm;
    if (!toNamedMatrix(e, nm))
      throw Error("export: \"" + e.id.str() + "\" is a " + e.object->kind() +
                  " object, not a matrix", req.names.empty() ? call.loc : req.names[0].loc);
    mats.push_back(std::move(nm));
  }
  SourceLoc where = oOpt && oOpt->value ? oOpt->value->loc : call.loc;
  try {
    if (endsWith(o, ".mm")) {
      if (mats.size() != 1)
        throw Error("export: a Matrix Market file holds one matrix, but " +
                    std::to_string(mats.size()) + " were selected");
      formats::writeMatrixMarket(o, mats[0]);
    } else if (endsWith(o, ".mat")) {
      formats::writeMatFile(o, mats);
    } else if (endsWith(o, ".op4")) {
      formats::writeOp4(o, mats);
    } else {
      throw Error("export: cannot tell the format from \"" + o + "\" (use .mm, .mat or .op4)");
    }
  } catch (const Error& e) {
    throw Error(e.what(), e.where().known() ? e.where() : where);
  }
  for (const auto& m : mats) *ctx.out << "exported " << m.name << " to " << o << '\n';
}

}  // namespace flaps::commands
