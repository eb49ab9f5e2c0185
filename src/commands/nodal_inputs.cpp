#include "commands/nodal_inputs.h"

#include <cmath>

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

int64_t integral(double v, const std::string& command, const std::string& what, const std::string& id) {
  if (!std::isfinite(v) || v != std::floor(v) || std::fabs(v) > 9e15)
    throw Error(command + ": " + what + " in '" + id + "' must be integers, not " + std::to_string(v));
  return static_cast<int64_t>(v);
}

// A deck may give nodes as a matrix (node x y z [cs]) and freedoms as (node component), as amv takes them.
std::shared_ptr<const db::Nodes> nodesFrom(const db::Entry& e, const std::string& command) {
  if (auto n = std::dynamic_pointer_cast<const db::Nodes>(e.object)) return n;
  auto m = std::dynamic_pointer_cast<const db::Matrix>(e.object);
  if (!m || m->isComplex() || (m->cols() != 4 && m->cols() != 5))
    throw Error(command + ": '" + e.id.str() + "' is a " + e.object->describe() +
                ", not nodes (a nodes object or a real matrix: node x y z [coordinate system])");
  auto out = std::make_shared<db::Nodes>();
  const Eigen::MatrixXd& a = m->real();
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    db::Node p;
    p.number = integral(a(i, 0), command, "node numbers", e.id.str());
    p.x = a(i, 1);
    p.y = a(i, 2);
    p.z = a(i, 3);
    if (a.cols() == 5) p.coordSystem = integral(a(i, 4), command, "coordinate systems", e.id.str());
    out->nodes.push_back(p);
  }
  return out;
}

std::shared_ptr<const db::Freedoms> freedomsFrom(const db::Entry& e, const std::string& command) {
  if (auto f = std::dynamic_pointer_cast<const db::Freedoms>(e.object)) return f;
  auto m = std::dynamic_pointer_cast<const db::Matrix>(e.object);
  if (!m || m->isComplex() || m->cols() != 2)
    throw Error(command + ": '" + e.id.str() + "' is a " + e.object->describe() +
                ", not freedoms (a freedoms object or a real matrix: node component)");
  auto out = std::make_shared<db::Freedoms>();
  for (Eigen::Index i = 0; i < m->rows(); ++i) {
    db::Freedom f;
    f.node = integral(m->real()(i, 0), command, "freedoms", e.id.str());
    f.dof = int(integral(m->real()(i, 1), command, "freedoms", e.id.str()));
    if (f.dof < 1 || f.dof > 6)
      throw Error(command + ": row " + std::to_string(i + 1) + " of '" + e.id.str() + "' has component " + std::to_string(f.dof) +
                  " (1-6: tx ty tz rx ry rz)");
    out->freedoms.push_back(f);
  }
  return out;
}

}  // namespace

NodalSet nodalSet(lang::OptionReader& opts, const std::string& command, Context& ctx, bool needNodes) {
  const auto set = opts.getString("set");
  NodalSet out;
  bool found = false;
  db::Entry n = pickEntry(opts, command, "nodes", "nodes", set, ctx, needNodes, found);
  if (found) {
    out.nodes = nodesFrom(n, command);
    out.nodesId = n.id;
  }
  db::Entry f = pickEntry(opts, command, "freedoms", "freedoms", set, ctx, true, found);
  out.freedoms = freedomsFrom(f, command);
  out.freedomsId = f.id;
  db::Entry c = pickEntry(opts, command, "coordsys", "coordsys", set, ctx, false, found);
  if (found) {
    if (auto cs = std::dynamic_pointer_cast<const db::CoordSystems>(c.object)) {
      out.systems = cs->systems;
    } else if (auto m = std::dynamic_pointer_cast<const db::Matrix>(c.object); m && !m->isComplex() && m->cols() == 13) {
      // As a deck writes them: number, origin x y z, then the local x, y, z axes in basic.
      for (Eigen::Index i = 0; i < m->rows(); ++i) {
        db::CoordSystem s;
        const auto row = m->real().row(i);
        s.number = integral(row(0), command, "coordinate system numbers", c.id.str());
        s.origin = Eigen::Vector3d(row(1), row(2), row(3));
        for (int a = 0; a < 3; ++a) s.axes.row(a) = Eigen::Vector3d(row(4 + 3 * a), row(5 + 3 * a), row(6 + 3 * a)).transpose();
        // Orthonormal axes: a change of basis, not a distortion.
        if ((s.axes * s.axes.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-9)
          throw Error(command + ": the axes of coordinate system " + std::to_string(s.number) + " in '" + c.id.str() +
                      "' are not orthonormal");
        out.systems.push_back(s);
      }
    } else {
      throw Error(command + ": '" + c.id.str() + "' is a " + c.object->describe() +
                  ", not coordinate systems (or a matrix: number, origin x y z, axes x y z as 9 numbers)");
    }
  }
  return out;
}

std::string withSet(const std::string& name, const std::optional<std::string>& set) {
  return set ? name + ",set=" + *set : name;
}

}  // namespace flaps::commands
