// Force vectors: see flaps/study/force.h.
#include "flaps/study/force.h"

#include <cmath>
#include <string>

#include "flaps/core/error.h"

namespace flaps::study {

Eigen::VectorXcd pointForces(int order, const std::vector<int64_t>& indices, const std::vector<double>& mags,
                             const std::vector<double>& phases) {
  if (indices.empty()) throw Error("force: no coordinates given");
  auto pick = [&](const std::vector<double>& v, size_t k, double dflt, const char* what) {
    if (v.empty()) return dflt;
    if (v.size() == 1) return v[0];
    if (v.size() != indices.size())
      throw Error(std::string("force: ") + std::to_string(v.size()) + " " + what + " values for " +
                  std::to_string(indices.size()) + " coordinates (give one, or one per coordinate)");
    return v[k];
  };
  Eigen::VectorXcd f = Eigen::VectorXcd::Zero(order);
  for (size_t k = 0; k < indices.size(); ++k) {
    const int64_t i = indices[k];
    if (i < 1 || i > order)
      throw Error("force: coordinate " + std::to_string(i) + " is outside 1.." + std::to_string(order));
    const double m = pick(mags, k, 1.0, "magnitude"), ph = pick(phases, k, 0.0, "phase");
    if (!std::isfinite(m) || !std::isfinite(ph)) throw Error("force: magnitudes and phases must be finite");
    f(i - 1) += std::polar(m, ph * M_PI / 180.0);
  }
  return f;
}

Eigen::MatrixXcd generalizedForces(const Eigen::MatrixXcd& modes, const Eigen::MatrixXcd& nodal) {
  if (nodal.rows() != modes.rows())
    throw Error("force: the nodal forces have " + std::to_string(nodal.rows()) + " rows; the modes matrix has " +
                std::to_string(modes.rows()) + " (one per nodal freedom)");
  return modes.transpose() * nodal;
}

}  // namespace flaps::study
