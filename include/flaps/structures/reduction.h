// Model reduction (manual 3.1.1 eqs. 3.2-3.7; appendix H.2.1 eqs. H.4-H.14).
//
// Both reductions return the basis T (n x m, rows in the model's freedom order)
// and the reduced K^ = T' K T, M^ = T' M T.
// - Guyan (static condensation applied to the mass): T = [I; -Kee^-1 Ker] on the
//   retained (r) and eliminated (e) freedoms; K^ equals the exact static
//   condensation Krr - Kre Kee^-1 Ker.
// - Craig-Bampton: the boundary (b) freedoms stay physical, the interior (i) ones
//   become `nmodes` fixed-interface modes Phi_ik of (Kii, Mii) plus the constraint
//   modes Phi_ib = -Kii^-1 Kib: T = [Phi_ik Phi_ib; 0 I], coordinates ordered
//   (modal, boundary). K^ is block diagonal: diag(Lambda, Guyan K of the boundary).
#pragma once

#include <string>
#include <vector>

#include "flaps/structures/eigen.h"

namespace flaps::structures {

struct Reduction {
  Eigen::MatrixXd T;
  Eigen::MatrixXd K, M;
  Eigen::VectorXd interiorLambda;  // Craig-Bampton, branch modes: fixed-interface eigenvalues
  Eigen::VectorXd rootLambda;      // branch modes: eigenvalues of the root with the branch Guyan-reduced onto it
};

// `kept`: 0-based indices of the retained (Guyan) or boundary (Craig-Bampton)
// freedoms, in the order the reduced coordinates take. Errors: indices out of
// range or repeated, an eliminated/interior stiffness that is singular (the
// retained set does not support the model).
Reduction guyan(const SpMat& K, const SpMat& M, const std::vector<Eigen::Index>& kept,
                const std::string& stifName = "stiffness");
// Branch modes (appendix H.2.2, eqs. H.20-H.29): `branch` are the interior freedoms of
// the branch substructure B; every other freedom (the root A with the A-B interface)
// is the root. B is Craig-Bampton reduced to its `nbranch` clamped modes on the
// root's freedoms; the root with B Guyan-reduced onto it (A+, H.22-H.24) gives
// `nroot` modes. T = [Phi_A+ (B following through its constraint modes), clamped
// B modes], coordinates ordered root modes first: K^ is diagonal (the branch-mode
// property: no stiffness coupling), M^ couples the two sets only (H.29).
// interiorLambda holds the branch's clamped eigenvalues, rootLambda the A+ ones.
Reduction branchModes(const SpMat& K, const SpMat& M, const std::vector<Eigen::Index>& branch, int nroot, int nbranch,
                      const std::string& stifName = "stiffness", const std::string& massName = "mass");

Reduction craigBampton(const SpMat& K, const SpMat& M, const std::vector<Eigen::Index>& boundary, int nmodes,
                       const std::string& stifName = "stiffness", const std::string& massName = "mass");

}  // namespace flaps::structures
