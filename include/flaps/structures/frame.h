// Space-frame finite elements (3D Euler-Bernoulli beams, 6 freedoms per node),
// used to build test and benchmark nodal models: a grillage "wing" of beams along
// and across the span, its section properties tapering along the span so that no
// symmetry makes the spectrum degenerate.
#pragma once

#include <Eigen/Dense>

#include "flaps/database/object.h"
#include "flaps/structures/eigen.h"

namespace flaps::structures {

struct BeamSection {
  double E = 1.0e7, G = 3.8e6;                  // lbf/in^2 (aluminium)
  double A = 1.0, Iy = 0.5, Iz = 0.8, J = 0.6;  // in^2, in^4
  double rho = 2.59e-4;                         // lbf-s^2/in^4
};

// 12 x 12 element matrices in basic coordinates of a beam from a to b; `up` fixes
// the local y-z axes (local z lies in the plane of the beam and `up`).
Eigen::Matrix<double, 12, 12> beamStiffness(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& up,
                                            const BeamSection& s);
Eigen::Matrix<double, 12, 12> beamMass(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& up,
                                       const BeamSection& s, bool lumped);

struct FrameModel {
  db::Nodes nodes;
  db::Freedoms freedoms;  // 6 per node, node-major
  SpMat K, M;
};

// nx (span) by ny (chord) nodes, spacing dx by dy in the x-y plane; beams join
// neighbours in both directions; the section scales by (1 - taper * x / span).
// Free (six rigid-body modes) unless `clampRoot`, which drops the x = 0 nodes'
// freedoms. Node numbers are 1000 * (i+1) + (j+1).
FrameModel gridFrame(int nx, int ny, double dx, double dy, const BeamSection& s, double taper, bool clampRoot,
                     bool lumped = false);

}  // namespace flaps::structures
