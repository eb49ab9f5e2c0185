// Rigid-body modes, coordinate-system changes, gyroscopic matrices: see nodal.h.
#include "flaps/structures/nodal.h"

#include <cmath>
#include <map>
#include <string>

#include "flaps/core/error.h"

namespace flaps::structures {

using Eigen::Index;
using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;

namespace {

struct Lookup {
  std::map<int64_t, size_t> node;
  std::map<int64_t, Matrix3d> axes;
  Lookup(const db::Nodes& nodes, const std::vector<db::CoordSystem>& systems) {
    for (size_t i = 0; i < nodes.nodes.size(); ++i) node[nodes.nodes[i].number] = i;
    for (const auto& s : systems) axes[s.number] = s.axes;
  }
  const db::Node& at(const db::Nodes& nodes, int64_t number, const std::string& what) const {
    auto it = node.find(number);
    if (it == node.end()) throw Error(what + " names node " + std::to_string(number) + ", which is not in the nodes");
    return nodes.nodes[it->second];
  }
  // Rows = local axes in basic; identity for the basic system.
  Matrix3d rotation(int64_t cs, int64_t nodeNumber) const {
    if (cs == 0) return Matrix3d::Identity();
    auto it = axes.find(cs);
    if (it == axes.end())
      throw Error("node " + std::to_string(nodeNumber) + " uses coordinate system " + std::to_string(cs) +
                  ", which is not among the coordinate systems given");
    return it->second;
  }
};

Matrix3d cross(const Vector3d& v) {
  Matrix3d c;
  c << 0, -v(2), v(1), v(2), 0, -v(0), -v(1), v(0), 0;
  return c;
}

}  // namespace

MatrixXd rigidBodyModes(const db::Nodes& nodes, const db::Freedoms& freedoms, const std::vector<db::CoordSystem>& systems,
                        const Vector3d& ref) {
  Lookup look(nodes, systems);
  MatrixXd phi = MatrixXd::Zero(Index(freedoms.freedoms.size()), 6);
  for (size_t r = 0; r < freedoms.freedoms.size(); ++r) {
    const db::Freedom& f = freedoms.freedoms[r];
    if (f.dof < 1 || f.dof > 6) throw Error("freedom " + std::to_string(r + 1) + " has component " + std::to_string(f.dof) + " (1-6 expected)");
    const db::Node& p = look.at(nodes, f.node, "freedom " + f.str());
    const Matrix3d R = look.rotation(p.coordSystem, p.number);
    const Vector3d arm = Vector3d(p.x, p.y, p.z) - ref;
    // Basic displacement of the node per unit of each rigid motion: [I, -[arm x]] for
    // translations (theta x arm = -arm x theta), [0, I] for rotations.
    Eigen::Matrix<double, 3, 6> T, Rot;
    T << Matrix3d::Identity(), -cross(arm);
    Rot << Matrix3d::Zero(), Matrix3d::Identity();
    const Eigen::Matrix<double, 3, 6> local = f.dof <= 3 ? Eigen::Matrix<double, 3, 6>(R * T) : Eigen::Matrix<double, 3, 6>(R * Rot);
    phi.row(Index(r)) = local.row((f.dof - 1) % 3);
  }
  return phi;
}

MatrixXd transformModes(const MatrixXd& phi, const db::Nodes& nodes, const db::Freedoms& freedoms,
                        const std::vector<db::CoordSystem>& systems, bool toLocal) {
  if (phi.rows() != Index(freedoms.freedoms.size()))
    throw Error("the modes have " + std::to_string(phi.rows()) + " rows but there are " +
                std::to_string(freedoms.freedoms.size()) + " freedoms");
  Lookup look(nodes, systems);
  // Row of each (node, dof).
  std::map<std::pair<int64_t, int>, Index> row;
  for (size_t r = 0; r < freedoms.freedoms.size(); ++r) row[{freedoms.freedoms[r].node, freedoms.freedoms[r].dof}] = Index(r);
  MatrixXd out = phi;
  for (const auto& p : nodes.nodes) {
    if (p.coordSystem == 0) continue;
    Matrix3d R = look.rotation(p.coordSystem, p.number);
    if (!toLocal) R.transposeInPlace();
    for (int base : {1, 4}) {
      Index rows[3];
      int present = 0;
      for (int k = 0; k < 3; ++k) {
        auto it = row.find({p.number, base + k});
        rows[k] = it == row.end() ? -1 : it->second;
        present += it != row.end();
      }
      if (present == 0) continue;
      if (present != 3)
        throw Error("node " + std::to_string(p.number) + " has a local coordinate system but only " + std::to_string(present) +
                    " of its three " + (base == 1 ? "translations" : "rotations") + " are freedoms");
      for (Index j = 0; j < phi.cols(); ++j) {
        const Vector3d v(phi(rows[0], j), phi(rows[1], j), phi(rows[2], j));
        const Vector3d w = R * v;
        for (int k = 0; k < 3; ++k) out(rows[k], j) = w(k);
      }
    }
  }
  return out;
}

MatrixXd gyroscopicMatrix(const std::vector<SpinningBody>& bodies, const db::Nodes& nodes, const db::Freedoms& freedoms,
                          const std::vector<db::CoordSystem>& systems) {
  if (bodies.empty()) throw Error("gyro needs at least one spinning body (node=...)");
  Lookup look(nodes, systems);
  const Index n = Index(freedoms.freedoms.size());
  MatrixXd G = MatrixXd::Zero(n, n);
  for (const SpinningBody& b : bodies) {
    const double len = b.orient.norm();
    if (!(len > 0) || !b.orient.allFinite()) throw Error("node " + std::to_string(b.node) + ": orient must be a non-zero direction");
    const db::Node& p = look.at(nodes, b.node, "gyro node=" + std::to_string(b.node));
    // The angular momentum in the node's displacement system.
    const Vector3d h = look.rotation(p.coordSystem, p.number) * (b.inertia * b.spin / len * b.orient);
    const Matrix3d g = -cross(h);
    Index rows[3];
    for (int k = 0; k < 3; ++k) {
      rows[k] = freedoms.indexOf(db::Freedom{b.node, 4 + k});
      // A rotation about the spin axis itself carries no gyroscopic moment, so a
      // model without it (a planar rotor model) is fine; any other is needed.
      if (rows[k] < 0 && (g.row(k).cwiseAbs().maxCoeff() > 1e-12 * h.norm() || g.col(k).cwiseAbs().maxCoeff() > 1e-12 * h.norm()))
        throw Error("gyro node " + std::to_string(b.node) + ": its rotation " + db::Freedom::dofName(4 + k) +
                    " is not a freedom of the model, but the spinning body acts on it");
    }
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        if (rows[i] >= 0 && rows[j] >= 0) G(rows[i], rows[j]) += g(i, j);
  }
  return G;
}

}  // namespace flaps::structures
