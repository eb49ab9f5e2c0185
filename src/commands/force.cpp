// force: see force.h and docs/force.md.
#include "commands/force.h"

#include "flaps/core/error.h"
#include "flaps/database/object.h"
#include "flaps/language/interpreter.h"
#include "flaps/study/force.h"

namespace flaps::commands {

namespace {

Eigen::MatrixXcd matrixOption(lang::OptionReader& opts, const char* key, Context& ctx) {
  const auto* o = opts.find(key);
  if (!o->value) lang::fail(*o, std::string(key) + "= names a matrix");
  auto entry = ctx.database.fetchOne(lang::text(*o->value), o->value->loc);
  auto m = std::dynamic_pointer_cast<const db::Matrix>(entry.object);
  if (!m) lang::fail(*o->value, "'" + entry.id.str() + "' is a " + entry.object->kind() + ", not a matrix");
  return m->asComplex();
}

}  // namespace

std::vector<lang::OptionInfo> ForceCommand::options() const {
  return {{"o", "name of the force matrix made"},
          {"order", "number of generalized coordinates (or give mass=)"},
          {"mass", "a matrix whose order is the number of generalized coordinates"},
          {"gc", "generalized coordinates loaded (1-based)"},
          {"modes", "modes matrix: one row per nodal freedom, one column per mode"},
          {"dof", "rows of the modes matrix loaded (nodal freedoms)"},
          {"nodal", "nodal force matrix (one column per force vector), with modes="},
          {"mag", "magnitudes, one or one per coordinate (default 1)"},
          {"phase", "phases in degrees, one or one per coordinate (default 0)"}};
}

void ForceCommand::run(const lang::CommandCall& call, Context& ctx) {
  lang::OptionReader opts(call, options());
  const std::string out = opts.getString("o", "");
  if (out.empty()) throw Error("force: give o=name for the force vector", call.loc);
  const std::vector<double> mags = opts.getRealList("mag"), phases = opts.getRealList("phase");
  const bool hasModes = opts.has("modes"), hasGc = opts.has("gc"), hasDof = opts.has("dof"),
             hasNodal = opts.has("nodal");
  if (hasGc + hasDof + hasNodal != 1)
    throw Error("force: give exactly one of gc= (generalized), dof= or nodal= (with modes=)", call.loc);
  Eigen::MatrixXcd f;
  try {
    if (hasGc) {
      if (hasModes) lang::fail(*opts.find("modes"), "modes= goes with dof= or nodal=, not gc=");
      int order = static_cast<int>(opts.getInt("order", 0));
      if (opts.has("mass")) order = static_cast<int>(matrixOption(opts, "mass", ctx).rows());
      if (order < 1) throw Error("force: give order= (or mass=) for gc= forces", call.loc);
      f = study::pointForces(order, opts.getIntList("gc"), mags, phases);
    } else {
      if (!hasModes) throw Error("force: dof= and nodal= need modes= (the modes matrix)", call.loc);
      const Eigen::MatrixXcd phi = matrixOption(opts, "modes", ctx);
      Eigen::MatrixXcd nodal;
      if (hasDof) {
        nodal = study::pointForces(static_cast<int>(phi.rows()), opts.getIntList("dof"), mags, phases);
      } else {
        if (!mags.empty() || !phases.empty())
          throw Error("force: mag= and phase= go with gc= or dof=; scale a nodal= matrix with alge", call.loc);
        nodal = matrixOption(opts, "nodal", ctx);
      }
      f = study::generalizedForces(phi, nodal);
    }
  } catch (Error& e) {
    e.at(call.loc);
    throw;
  }
  opts.rejectUnused();
  ctx.database.put(db::MatrixId::parse(out, call.loc), std::make_shared<db::Matrix>(f));
  *ctx.out << "force " << out << ": " << f.rows() << " by " << f.cols() << "\n";
}

}  // namespace flaps::commands
