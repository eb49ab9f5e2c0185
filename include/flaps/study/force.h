// Force vectors for fresp and tresp (manual 4.5; decisions.md "force").
//
// A force vector is one column, complex: f_j = mag_j exp(i phase_j) on the
// generalized coordinates named, or f = Phi^T F for nodal forces F (rows
// of the modes matrix Phi, one column per mode), so that the work f^T q of a
// generalized force equals the work F^T (Phi q) of the nodal one.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Dense>

namespace flaps::study {

// Magnitudes and phases (degrees) at 1-based indices of a vector of `order`
// entries; one magnitude or phase applies to every index. Repeated indices add.
// Throws flaps::Error naming the offending entry.
Eigen::VectorXcd pointForces(int order, const std::vector<int64_t>& indices, const std::vector<double>& mags,
                             const std::vector<double>& phases);

// Generalized forces Phi^T F of nodal forces F (one column each).
Eigen::MatrixXcd generalizedForces(const Eigen::MatrixXcd& modes, const Eigen::MatrixXcd& nodal);

}  // namespace flaps::study
