// reduce: see reduce.h and docs/reduce.md.
#include "commands/reduce.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "commands/nodal_inputs.h"
#include "flaps/core/error.h"
#include "flaps/structures/reduction.h"

namespace flaps::commands {

using Eigen::Index;
using Eigen::MatrixXd;

std::vector<lang::OptionInfo> ReduceCommand::options() const {
  return {{"method", "guyan (default), cb (Craig-Bampton) or branch (branch modes)"},
          {"stif", "stiffness matrix K"},
          {"mass", "mass matrix M"},
          {"set", "nodal set N: freedoms,set=N names the rows"},
          {"freedoms", "freedoms of the rows of K and M"},
          {"retain", "retained (Guyan) or boundary (cb) freedoms: (node/dof, ...), e.g. (1001/tz, 1002/rx)"},
          {"rnodes", "retain every freedom of these nodes (with rdof: only those components)"},
          {"rdof", "retain these components (tx ty tz rx ry rz) of every node (or of rnodes)"},
          {"nmodes", "cb: fixed-interface modes of the interior; branch: clamped branch modes (default 10)"},
          {"nroot", "branch: modes of the root with the branch Guyan-reduced onto it (default 10)"},
          {"o", "name of the basis T, n by m (default T)"},
          {"ostif", "name of T' K T (default kr)"},
          {"omass", "name of T' M T (default mr)"},
          {"ofreedoms", "name of the retained freedoms (default freedoms,reduced=1)"}};
}

namespace {

std::vector<Index> retained(lang::OptionReader& opts, const db::Freedoms& f, const std::string& fid) {
  std::vector<Index> out;
  std::set<Index> seen;
  auto add = [&](Index i) {
    if (seen.insert(i).second) out.push_back(i);
  };
  if (const lang::Option* r = opts.find("retain")) {
    if (!r->value) lang::fail(*r, "reduce: retain= needs a list of node/dof freedoms");
    for (const std::string& s : lang::toStringList(*r->value)) {
      const auto slash = s.find('/');
      db::Freedom fr;
      try {
        if (slash == std::string::npos) throw std::invalid_argument(s);
        fr.node = std::stoll(s.substr(0, slash));
        fr.dof = db::Freedom::dofFromName(s.substr(slash + 1));
      } catch (const std::exception&) {
        lang::fail(*r->value, "reduce: '" + s + "' is not a freedom (write node/dof, e.g. 1001/tz)");
      }
      if (fr.dof == 0) lang::fail(*r->value, "reduce: '" + s + "': the component must be tx ty tz rx ry rz or 1-6");
      const int64_t i = f.indexOf(fr);
      if (i < 0) lang::fail(*r->value, "reduce: freedom " + s + " is not in " + fid);
      add(Index(i));
    }
  }
  const auto nodes = opts.getIntList("rnodes");
  std::vector<int> dofs;
  for (const std::string& d : opts.getStringList("rdof")) {
    const int k = db::Freedom::dofFromName(d);
    if (k == 0) throw Error("reduce: rdof: '" + d + "' is not a component (tx ty tz rx ry rz or 1-6)", opts.call().loc);
    dofs.push_back(k);
  }
  if (!nodes.empty() || !dofs.empty()) {
    for (int64_t n : nodes) {
      bool any = false;
      for (const auto& x : f.freedoms) any = any || x.node == n;
      if (!any) throw Error("reduce: rnodes names node " + std::to_string(n) + ", which has no freedoms in " + fid, opts.call().loc);
    }
    for (size_t i = 0; i < f.freedoms.size(); ++i) {
      const auto& x = f.freedoms[i];
      if ((nodes.empty() || std::find(nodes.begin(), nodes.end(), x.node) != nodes.end()) &&
          (dofs.empty() || std::find(dofs.begin(), dofs.end(), x.dof) != dofs.end()))
        add(Index(i));
    }
  }
  if (out.empty()) throw Error("reduce: no freedoms retained: give retain=, rnodes= or rdof=", opts.call().loc);
  return out;
}

}  // namespace

void ReduceCommand::run(const lang::CommandCall& call, Context& ctx) {
  lang::OptionReader opts(call, options());
  try {
    const std::string method = opts.getString("method", "guyan");
    if (method != "guyan" && method != "cb" && method != "branch")
      throw Error("reduce: method=" + method + ": use guyan, cb (Craig-Bampton) or branch (branch modes)", call.loc);
    const RealInput K = *realInput(opts, "reduce", "stif", "stiffness", ctx, true);
    const RealInput M = *realInput(opts, "reduce", "mass", "mass", ctx, true);
    const NodalSet ns = nodalSet(opts, "reduce", ctx, false);
    if (Index(ns.freedoms->freedoms.size()) != K.rows())
      throw Error("reduce: " + ns.freedomsId.str() + " lists " + std::to_string(ns.freedoms->freedoms.size()) +
                      " freedoms but the stiffness '" + K.id + "' has " + std::to_string(K.rows()),
                  call.loc);
    const std::vector<Index> kept = retained(opts, *ns.freedoms, ns.freedomsId.str());
    const int nmodes = int(opts.getInt("nmodes", method == "guyan" ? 0 : 10));
    const int nroot = int(opts.getInt("nroot", 10));
    const std::string oT = opts.getString("o", "T"), oK = opts.getString("ostif", "kr"), oM = opts.getString("omass", "mr");
    const std::string oF = opts.getString("ofreedoms", "freedoms,reduced=1");
    opts.rejectUnused();
    const std::string kName = "stiffness '" + K.id + "'";
    const std::string mName = "mass '" + M.id + "'";
    const structures::Reduction r =
        method == "guyan" ? structures::guyan(K.asSparse(), M.asSparse(), kept, kName)
        : method == "cb"  ? structures::craigBampton(K.asSparse(), M.asSparse(), kept, nmodes, kName, mName)
                          : structures::branchModes(K.asSparse(), M.asSparse(), kept, nroot, nmodes, kName, mName);
    auto& os = *ctx.out;
    if (method == "branch") {
      os << "reduce: branch modes, " << K.rows() << " freedoms to " << r.K.rows() << " (" << nroot << " root modes, "
         << nmodes << " clamped modes of the " << kept.size() << "-freedom branch)\n";
      for (Eigen::Index j = 0; j < r.rootLambda.size(); ++j) {
        char line[120];
        std::snprintf(line, sizeof line, "  root mode %3ld  %.10g Hz\n", long(j + 1), std::sqrt(std::max(0.0, r.rootLambda(j))) / (2 * M_PI));
        os << line;
      }
    } else {
      os << "reduce: " << (method == "guyan" ? "Guyan" : "Craig-Bampton") << ", " << K.rows() << " freedoms to " << r.K.rows()
         << " (" << kept.size() << (method == "guyan" ? " retained" : " boundary") << " freedoms";
      if (method == "cb") os << " and " << nmodes << " fixed-interface modes";
      os << ")\n";
    }
    for (Index j = 0; j < r.interiorLambda.size(); ++j) {
      char line[120];
      std::snprintf(line, sizeof line, method == "branch" ? "  branch mode %3ld  %.10g Hz\n" : "  interior mode %3ld  %.10g Hz\n", long(j + 1),
                    std::sqrt(std::max(0.0, r.interiorLambda(j))) / (2 * M_PI));
      os << line;
    }
    db::Freedoms fk;
    if (method != "branch")
      for (Index i : kept) fk.freedoms.push_back(ns.freedoms->freedoms[size_t(i)]);
    auto put = [&](const std::string& id, db::ObjectPtr o) {
      os << "  " << id << ": " << o->describe() << '\n';
      ctx.database.put(db::MatrixId::parse(id, call.loc), std::move(o));
    };
    put(oT, std::make_shared<db::Matrix>(r.T));
    put(oK, std::make_shared<db::Matrix>(r.K));
    put(oM, std::make_shared<db::Matrix>(r.M));
    if (method != "branch") put(oF, std::make_shared<db::Freedoms>(fk));
  } catch (Error& e) {
    if (!e.where().known()) throw Error("reduce: " + std::string(e.what()), call.loc);
    throw;
  }
}

}  // namespace flaps::commands
