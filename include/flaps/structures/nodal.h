// Nodal-model matrices built from node geometry (manual 3.2.1 assumed modes, 4.4):
// rigid-body modes about a reference point, the change of a modes matrix between
// the basic and the nodes' local coordinate systems, and gyroscopic matrices of
// spinning rigid bodies (eq. 4.5).
//
// A freedom is (node, dof) with dof 1-3 translations and 4-6 rotations, expressed
// in the node's displacement coordinate system (0 = basic). A system's axes are
// the rows of a 3x3 matrix in basic coordinates (database CoordSystem).
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Dense>

#include "flaps/database/object.h"

namespace flaps::structures {

// The six rigid-body modes about `ref` (basic coordinates): columns are unit
// translations along x, y, z and unit rotations about x, y, z through ref, so
// that u = t + theta x (p - ref) at a node p. Errors name unknown nodes and
// coordinate systems.
Eigen::MatrixXd rigidBodyModes(const db::Nodes& nodes, const db::Freedoms& freedoms,
                               const std::vector<db::CoordSystem>& systems, const Eigen::Vector3d& ref);

// Rows of `phi` (one per freedom) from basic to each node's displacement system
// (toLocal) or back. A node's translations (and its rotations) must be present as
// complete triples when its system is not basic, since a rotation mixes them.
Eigen::MatrixXd transformModes(const Eigen::MatrixXd& phi, const db::Nodes& nodes, const db::Freedoms& freedoms,
                               const std::vector<db::CoordSystem>& systems, bool toLocal);

// One spinning rigid body at a node (manual 10.11.2 node={...}).
struct SpinningBody {
  int64_t node = 0;
  Eigen::Vector3d orient = Eigen::Vector3d::Zero();  // spin axis (basic), right-hand rule
  double spin = 1.0;     // rad/s; negative reverses the direction
  double inertia = 1.0;  // polar moment about the spin axis, lbf-in-s^2
};

// Nodal gyroscopic matrix G (n x n over `freedoms`) of M x'' + G x' + K x = f:
// the moment x' x h of eq. 4.4 moved to the left side, G = -[h x] on the node's
// three rotations, h = inertia * spin * orient/|orient| expressed in the node's
// displacement system. Skew-symmetric. The node's three rotations must be freedoms.
Eigen::MatrixXd gyroscopicMatrix(const std::vector<SpinningBody>& bodies, const db::Nodes& nodes,
                                 const db::Freedoms& freedoms, const std::vector<db::CoordSystem>& systems);

}  // namespace flaps::structures
