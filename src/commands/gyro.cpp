// gyro: see gyro.h and docs/gyro.md.
#include "commands/gyro.h"

#include "commands/nodal_inputs.h"
#include "flaps/core/error.h"
#include "flaps/structures/nodal.h"

namespace flaps::commands {

using Eigen::MatrixXd;

std::vector<lang::OptionInfo> GyroCommand::options() const {
  return {{"set", "nodal set N: nodes,set=N freedoms,set=N coordsys,set=N (modes,set=N with modal)"},
          {"nodes", "nodes of the model"},
          {"freedoms", "freedoms: rows and columns of the nodal matrix"},
          {"coordsys", "coordinate systems of the nodes' displacements"},
          {"modal", "reduce to the generalized coordinates of modes,set=N: Phi' G Phi"},
          {"modes", "reduce with this modes matrix instead"},
          {"node", "node=int{orient=(x,y,z), spin=rad/s, inertia=lbf-in-s^2}: a spinning body (repeatable)"},
          {"o", "name of the output matrix (default gyro)"}};
}

namespace {

structures::SpinningBody body(const lang::Option& o) {
  structures::SpinningBody b;
  b.node = lang::toInt(*o.value);
  bool orient = false;
  for (const lang::Option& k : o.value->options) {
    const std::string& key = k.key.text;
    if (!k.value) lang::fail(k, "gyro: " + key + " needs a value");
    if (key == "orient") {
      const auto v = lang::toRealList(*k.value);
      if (v.size() != 3) lang::fail(*k.value, "gyro: orient=(x, y, z) needs three numbers");
      b.orient = Eigen::Vector3d(v[0], v[1], v[2]);
      orient = true;
    } else if (key == "spin") {
      b.spin = lang::toReal(*k.value);
    } else if (key == "inertia") {
      b.inertia = lang::toReal(*k.value);
    } else {
      const std::string near = nearestName(key, {"orient", "spin", "inertia"});
      lang::fail(k, "gyro: unknown node option '" + key + "'" + (near.empty() ? "" : "; did you mean '" + near + "'?"));
    }
  }
  if (!orient) lang::fail(o, "gyro: node=" + std::to_string(b.node) + " needs orient=(x, y, z), the spin axis");
  return b;
}

}  // namespace

void GyroCommand::run(const lang::CommandCall& call, Context& ctx) {
  lang::OptionReader opts(call, options());
  try {
    const auto set = opts.getString("set");
    std::vector<structures::SpinningBody> bodies;
    for (const lang::Option* o : opts.findAll("node")) {
      if (!o->value) lang::fail(*o, "gyro: node= needs a node number with {orient=..., spin=..., inertia=...}");
      bodies.push_back(body(*o));
    }
    if (bodies.empty()) throw Error("gyro: at least one node=N{orient=(x,y,z), spin=..., inertia=...} is needed", call.loc);
    const NodalSet ns = nodalSet(opts, "gyro", ctx, true);
    const bool modal = opts.getFlag("modal");
    const auto modesName = opts.getString("modes");
    const std::string oname = opts.getString("o", "gyro");
    opts.rejectUnused();
    MatrixXd G = structures::gyroscopicMatrix(bodies, *ns.nodes, *ns.freedoms, ns.systems);
    auto& os = *ctx.out;
    os << "gyro: " << bodies.size() << " spinning bod" << (bodies.size() == 1 ? "y" : "ies");
    for (const auto& b : bodies) os << "; node " << b.node << " h = " << b.inertia * b.spin << " lbf-in-s";
    os << '\n';
    if (modal || modesName) {
      if (modal && modesName) throw Error("gyro: give modal or modes=, not both", call.loc);
      if (modal && !set) throw Error("gyro: modal needs set=N (the modes are modes,set=N)", call.loc);
      const std::string mname = modesName ? *modesName : "modes,set=" + *set;
      const db::Entry e = ctx.database.fetchOne(mname, call.loc);
      auto m = std::dynamic_pointer_cast<const db::Matrix>(e.object);
      if (!m || m->isComplex()) throw Error("gyro: the modes '" + e.id.str() + "' must be a real matrix", call.loc);
      if (m->rows() != G.rows())
        throw Error("gyro: the modes '" + e.id.str() + "' have " + std::to_string(m->rows()) + " rows but " +
                        ns.freedomsId.str() + " has " + std::to_string(G.rows()) + " freedoms",
                    call.loc);
      G = m->real().transpose() * G * m->real();
      G = 0.5 * (G - G.transpose()).eval();  // skew-symmetric to the last bit
      os << "  reduced to the " << G.rows() << " generalized coordinates of " << e.id.str() << '\n';
    }
    os << "  " << oname << ": " << G.rows() << " by " << G.cols() << " real (skew-symmetric)\n";
    ctx.database.put(db::MatrixId::parse(oname, call.loc), std::make_shared<db::Matrix>(G));
  } catch (Error& e) {
    if (!e.where().known()) throw Error("gyro: " + std::string(e.what()), call.loc);
    throw;
  }
}

}  // namespace flaps::commands
