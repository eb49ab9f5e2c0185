#include "commands/export.h"

#include "commands/print.h"
#include "flaps/formats/matfile.h"
#include "flaps/formats/matrix_market.h"
#include "flaps/formats/op4.h"
#include "flaps/solutions/solution.h"
#include "flaps/solutions/table.h"
#include "flaps/formats/csv.h"

namespace flaps::commands {

namespace {
bool endsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// A solution's points (or targets) as named columns: a CSV table or a MAT-file struct named
// after the solution, one field per column.
void exportSolutionTable(const solutions::Solution& sol, const std::vector<std::string>& params, bool targets,
                         const std::string& o, std::ostream& out) {
  solutions::TableOptions topt;
  topt.params = params;
  topt.targetsOnly = targets;
  const auto table = solutions::solutionTable(sol, topt);
  const size_t rows = table.empty() ? 0 : table[0].size();
  if (endsWith(o, ".csv")) {
    formats::writeCsv(o, table);
  } else {
    std::vector<formats::MatField> fields;
    for (const auto& c : table) fields.push_back({c.name, c.numbers, c.text});
    formats::writeMatStruct(o, sol.id, fields);
  }
  out << "exported " << rows << (targets ? " target" : " point") << (rows == 1 ? "" : "s") << " of solution " << sol.id << " ("
      << table.size() << " columns: mode, cut, point, target";
  for (size_t k = 4; k < table.size(); ++k) out << ", " << table[k].name;
  out << ") to " << o;
  if (endsWith(o, ".mat")) out << " as struct " << formats::matlabName(sol.id);
  out << '\n';
}
}  // namespace

std::vector<lang::OptionInfo> ExportCommand::options() const {
  return {{"o", "file to write; the extension chooses the format: .esa, .csv, .mat (solutions); .mm, .mat, .op4 (matrices)"},
          {"id", "solution to write (10.8.3): curves as ESA (default id.esa), points as .csv or .mat"},
          {"targets", "with id=: only the target points (.csv, .mat)"}};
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
    const lang::Option* targetsOpt = opts.find("targets");
    if (targetsOpt && targetsOpt->value) lang::fail(*targetsOpt, "export: targets takes no value");
    std::vector<std::string> params;
    for (const auto* p : opts.unused()) {
      if (p->form != lang::Option::Form::Keyword || p->value)
        lang::fail(*p, "export{id=...} takes parameter names, e.g. export{id=pk, vtas, freq, growth}");
      params.push_back(p->key.text);
      opts.markUsed(p);
    }
    if (o.empty()) o = id + ".esa";
    const bool esa = endsWith(o, ".esa"), csv = endsWith(o, ".csv"), mat = endsWith(o, ".mat");
    if (!esa && !csv && !mat)
      lang::fail(oOpt ? *oOpt : *idOpt, "export: a solution is written as .esa (curves), .csv or .mat (points); not \"" + o + "\"");
    if (esa && targetsOpt) lang::fail(*targetsOpt, "export: targets goes with .csv or .mat files, not ESA curves");
    try {
      auto sol = solutions::findSolution(ctx.database, id);
      if (esa) {
        auto curves = solutions::esaCurves(*sol, params);
        formats::writeEsa(o, curves);
        *ctx.out << "exported " << curves.size() << " curves of solution " << id << " to " << o << '\n';
        return;
      }
      exportSolutionTable(*sol, params, targetsOpt != nullptr, o, *ctx.out);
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
