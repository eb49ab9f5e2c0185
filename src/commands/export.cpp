#include "commands/export.h"

#include "commands/print.h"
#include "flaps/formats/matfile.h"
#include "flaps/formats/matrix_market.h"
#include "flaps/formats/op4.h"
#include "flaps/solutions/solution.h"

namespace flaps::commands {

namespace {
bool endsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}
}  // namespace

std::vector<lang::OptionInfo> ExportCommand::options() const {
  return {{"o", "file to write; the extension chooses the format: .esa, .mm, .mat, .op4"},
          {"id", "solution to write as an ESA file (10.8.3)"}};
}

void ExportCommand::run(const lang::CommandCall& call, Context& ctx) {
  lang::OptionReader opts(call, options());
  const lang::Option* oOpt = opts.find("o");
  std::string o = opts.getString("o", "");
  if (const lang::Option* idOpt = opts.find("id")) {
    // export{ id=pk, vtas, freq, growth }: the solution's curves with those
    // parameters (all when none are named) in an ESA file, pk.esa by default.
    if (!idOpt->value) lang::fail(*idOpt, "export: id= needs a solution id");
    const std::string id = lang::text(*idOpt->value);
    std::vector<std::string> params;
    for (const auto* p : opts.unused()) {
      if (p->form != lang::Option::Form::Keyword || p->value)
        lang::fail(*p, "export{id=...} takes parameter names, e.g. export{id=pk, vtas, freq, growth}");
      params.push_back(p->key.text);
      opts.markUsed(p);
    }
    if (o.empty()) o = id + ".esa";
    if (!endsWith(o, ".esa")) lang::fail(oOpt ? *oOpt : *idOpt, "export: solutions are written as ESA files (.esa)");
    try {
      auto sol = solutions::findSolution(ctx.database, id);
      auto curves = solutions::esaCurves(*sol, params);
      formats::writeEsa(o, curves);
      *ctx.out << "exported " << curves.size() << " curves of solution " << id << " to " << o << '\n';
    } catch (Error& e) {
      e.at(idOpt->value->loc);
      throw;
    }
    return;
  }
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
