// modes: see modes.h and docs/modes.md.
#include "commands/modes.h"

#include <map>

#include "commands/nodal_inputs.h"
#include "flaps/core/error.h"
#include "flaps/structures/nodal.h"

namespace flaps::commands {

using Eigen::MatrixXd;

std::vector<lang::OptionInfo> ModesCommand::options() const {
  return {{"set", "nodal set N: nodes,set=N freedoms,set=N coordsys,set=N modes,set=N"},
          {"nodes", "nodes of the model"},
          {"freedoms", "freedoms (rows of the modes)"},
          {"coordsys", "coordinate systems of the nodes' displacements"},
          {"rigid", "create the six rigid-body modes (tx ty tz rx ry rz) about ref"},
          {"ref", "reference point (x, y, z) of the rigid-body rotations (default the origin)"},
          {"refnode", "a node as the reference point"},
          {"modes", "with local=: the modes matrix to transform (default modes,set=N)"},
          {"local", "coordinate system number to put the nodes' displacements in (0 = basic)"},
          {"lnodes", "with local=: the nodes to move (default all)"},
          {"o", "output modes matrix (default rbmodes for rigid, else the input modes)"},
          {"onodes", "with local=: output nodes (default the input nodes)"}};
}

void ModesCommand::run(const lang::CommandCall& call, Context& ctx) {
  lang::OptionReader opts(call, options());
  try {
    const auto set = opts.getString("set");
    const NodalSet ns = nodalSet(opts, "modes", ctx, true);
    const bool rigid = opts.getFlag("rigid");
    const lang::Option* local = opts.find("local");
    if (rigid == (local != nullptr)) throw Error("modes: give rigid (rigid-body modes) or local=N (a coordinate change)", call.loc);
    auto& os = *ctx.out;
    if (rigid) {
      Eigen::Vector3d ref = Eigen::Vector3d::Zero();
      const auto r = opts.getRealList("ref");
      const auto refnode = opts.getInt("refnode", -1);
      if (!r.empty() && refnode >= 0) throw Error("modes: give ref= or refnode=, not both", call.loc);
      if (!r.empty()) {
        if (r.size() != 3) throw Error("modes: ref=(x, y, z) needs three coordinates", call.loc);
        ref = Eigen::Vector3d(r[0], r[1], r[2]);
      } else if (refnode >= 0) {
        const int64_t i = ns.nodes->indexOf(refnode);
        if (i < 0) throw Error("modes: refnode=" + std::to_string(refnode) + " is not in " + ns.nodesId.str(), call.loc);
        const auto& p = ns.nodes->nodes[size_t(i)];
        ref = Eigen::Vector3d(p.x, p.y, p.z);
      }
      const std::string oname = withSet(opts.getString("o", "rbmodes"), set);
      opts.rejectUnused();
      const MatrixXd phi = structures::rigidBodyModes(*ns.nodes, *ns.freedoms, ns.systems, ref);
      os << "modes: six rigid-body modes of " << ns.freedoms->freedoms.size() << " freedoms about (" << ref(0) << ", " << ref(1)
         << ", " << ref(2) << "): translations x y z, rotations (radians) about x y z\n";
      os << "  " << oname << ": " << phi.rows() << " by 6 real\n";
      ctx.database.put(db::MatrixId::parse(oname), std::make_shared<db::Matrix>(phi));
      return;
    }
    // Coordinate change: the listed nodes' displacements go to system `local`.
    if (!local->value) lang::fail(*local, "modes: local= needs a coordinate system number");
    const int64_t cs = lang::toInt(*local->value);
    std::string inModes;
    if (const lang::Option* m = opts.find("modes")) {
      if (!m->value) lang::fail(*m, "modes: modes= needs a matrix name");
      inModes = lang::text(*m->value);
    } else if (set) {
      inModes = "modes,set=" + *set;
    } else {
      throw Error("modes: give modes= (the modes matrix to transform) or set=N", call.loc);
    }
    const db::Entry me = ctx.database.fetchOne(inModes, call.loc);
    auto mm = std::dynamic_pointer_cast<const db::Matrix>(me.object);
    if (!mm || mm->isComplex()) throw Error("modes: '" + me.id.str() + "' must be a real matrix", call.loc);
    const auto which = opts.getIntList("lnodes");
    const std::string oname = opts.getString("o", me.id.str());
    const std::string onodes = opts.getString("onodes", ns.nodesId.str());
    opts.rejectUnused();
    if (cs != 0) {
      bool known = false;
      for (const auto& s : ns.systems) known = known || s.number == cs;
      if (!known) throw Error("modes: coordinate system " + std::to_string(cs) + " is not among the coordinate systems given (coordsys=)", call.loc);
    }
    db::Nodes moved = *ns.nodes;
    size_t count = 0;
    std::map<int64_t, bool> pick;
    for (auto k : which) pick[k] = true;
    for (auto k : which)
      if (ns.nodes->indexOf(k) < 0) throw Error("modes: lnodes names node " + std::to_string(k) + ", which is not in " + ns.nodesId.str(), call.loc);
    for (auto& p : moved.nodes)
      if (which.empty() || pick.count(p.number)) {
        p.coordSystem = cs;
        ++count;
      }
    // Old local -> basic -> new local.
    const MatrixXd basic = structures::transformModes(mm->real(), *ns.nodes, *ns.freedoms, ns.systems, false);
    const MatrixXd out = structures::transformModes(basic, moved, *ns.freedoms, ns.systems, true);
    os << "modes: " << count << " nodes put in coordinate system " << cs << "; " << out.cols() << " modes transformed\n";
    os << "  " << oname << ": " << out.rows() << " by " << out.cols() << " real\n  " << onodes << ": " << moved.describe() << '\n';
    ctx.database.put(db::MatrixId::parse(oname), std::make_shared<db::Matrix>(out));
    ctx.database.put(db::MatrixId::parse(onodes), std::make_shared<db::Nodes>(moved));
  } catch (Error& e) {
    if (!e.where().known()) throw Error("modes: " + std::string(e.what()), call.loc);
    throw;
  }
}

}  // namespace flaps::commands
