#include "commands/nodal_inputs.h"

#include "flaps/core/error.h"

namespace flaps::commands {

Eigen::SparseMatrix<double> RealInput::asSparse() const { return sparse ? sp : Eigen::SparseMatrix<double>(dense.sparseView()); }
Eigen::MatrixXd RealInput::asDense() const { return sparse ? Eigen::MatrixXd(sp) : dense; }

std::optional<RealInput> realInput(lang::OptionReader& opts, const std::string& command, const std::string& key,
                                   const std::string& what, Context& ctx, bool required) {
  const lang::Option* o = opts.find(key);
  if (!o) {
    if (required) throw Error(command + ": give " + key + "= (the " + what + " matrix)", opts.call().loc);
    return std::nullopt;
  }
  if (!o->value) lang::fail(*o, command + ": " + key + "= needs a matrix name");
  const db::Entry e = ctx.database.fetchOne(lang::text(*o->value), o->value->loc);
  RealInput in;
  in.id = e.id.str();
  if (auto m = std::dynamic_pointer_cast<const db::Matrix>(e.object)) {
    if (m->isComplex()) {
      // Complex storage with zero imaginary parts is still a real matrix.
      if (m->complex().imag().cwiseAbs().maxCoeff() != 0)
        lang::fail(*o->value, command + ": the " + what + " matrix '" + in.id + "' is complex; it must be real");
      in.dense = m->complex().real();
    } else {
      in.dense = m->real();
    }
  } else if (auto s = std::dynamic_pointer_cast<const db::SparseMatrix>(e.object)) {
    if (s->isComplex()) lang::fail(*o->value, command + ": the " + what + " matrix '" + in.id + "' is complex; it must be real");
    in.sparse = true;
    in.sp = s->real();
    in.sp.makeCompressed();
  } else {
    lang::fail(*o->value, command + ": '" + in.id + "' is a " + e.object->kind() + ", not a matrix");
  }
  return in;
}

namespace {

db::Entry pickEntry(lang::OptionReader& opts, const std::string& command, const char* key, const char* setName,
                    const std::optional<std::string>& set, Context& ctx, bool required, bool& found) {
  found = false;
  const lang::Option* o = opts.find(key);
  std::string name;
  SourceLoc loc = opts.call().loc;
  if (o) {
    if (!o->value) lang::fail(*o, command + ": " + key + "= needs a name");
    name = lang::text(*o->value);
    loc = o->value->loc;
  } else if (set) {
    name = std::string(setName) + ",set=" + *set;
    // Without an explicit option, an absent optional object is fine.
    if (!required && ctx.database.select(db::MatrixId::parse(name, loc)).empty()) return {};
  } else {
    if (required) throw Error(command + ": give set=N or " + key + "= (the " + setName + " of the model)", opts.call().loc);
    return {};
  }
  found = true;
  return ctx.database.fetchOne(name, loc);
}

}  // namespace

NodalSet nodalSet(lang::OptionReader& opts, const std::string& command, Context& ctx, bool needNodes) {
  const auto set = opts.getString("set");
  NodalSet out;
  bool found = false;
  db::Entry n = pickEntry(opts, command, "nodes", "nodes", set, ctx, needNodes, found);
  if (found) {
    out.nodes = std::dynamic_pointer_cast<const db::Nodes>(n.object);
    if (!out.nodes) throw Error(command + ": '" + n.id.str() + "' is a " + n.object->kind() + ", not nodes", opts.call().loc);
    out.nodesId = n.id;
  }
  db::Entry f = pickEntry(opts, command, "freedoms", "freedoms", set, ctx, true, found);
  out.freedoms = std::dynamic_pointer_cast<const db::Freedoms>(f.object);
  if (!out.freedoms) throw Error(command + ": '" + f.id.str() + "' is a " + f.object->kind() + ", not freedoms", opts.call().loc);
  out.freedomsId = f.id;
  db::Entry c = pickEntry(opts, command, "coordsys", "coordsys", set, ctx, false, found);
  if (found) {
    auto cs = std::dynamic_pointer_cast<const db::CoordSystems>(c.object);
    if (!cs) throw Error(command + ": '" + c.id.str() + "' is a " + c.object->kind() + ", not coordinate systems", opts.call().loc);
    out.systems = cs->systems;
  }
  return out;
}

std::string withSet(const std::string& name, const std::optional<std::string>& set) {
  return set ? name + ",set=" + *set : name;
}

}  // namespace flaps::commands
