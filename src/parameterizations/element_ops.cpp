// bmfgc, sdgc, sdamp and element assignment on matrices with derivatives.
#include "flaps/parameterizations/element_ops.h"

#include <cmath>
#include <set>

#include "flaps/core/error.h"

namespace flaps::parameterizations {

namespace {
void checkSquare(const ParamMatrix& K, const char* what) {
  if (K.value.rows() != K.value.cols())
    throw Error(std::string(what) + ": the stiffness matrix must be square (it is " +
                std::to_string(K.value.rows()) + "x" + std::to_string(K.value.cols()) + ")");
}
void checkGc(const ParamMatrix& K, int gc, const char* what) {
  if (gc < 1 || gc > K.value.rows())
    throw Error(std::string(what) + ": generalized coordinate " + std::to_string(gc) +
                " is outside 1 to " + std::to_string(K.value.rows()));
}
// Make sure every derivative matrix has the value's shape (inputs may omit zero ones).
void checkDerivs(const ParamMatrix& A, const char* what) {
  for (const auto& [n, d] : A.deriv)
    if (d.rows() != A.value.rows() || d.cols() != A.value.cols())
      throw Error(std::string(what) + ": the derivative with respect to " + n +
                  " has the wrong shape");
}
}  // namespace

ParamMatrix branchModeFrequency(const ParamMatrix& K, const ParamMatrix& M, int gc, double omega,
                                const std::string& name) {
  checkSquare(K, "bmfgc");
  checkGc(K, gc, "bmfgc");
  checkDerivs(K, "bmfgc");
  checkDerivs(M, "bmfgc");
  if (M.value.rows() != K.value.rows() || M.value.cols() != K.value.cols())
    throw Error("bmfgc: the mass matrix is " + std::to_string(M.value.rows()) + "x" +
                std::to_string(M.value.cols()) + ", the stiffness matrix " +
                std::to_string(K.value.rows()) + "x" + std::to_string(K.value.cols()));
  if (!std::isfinite(omega)) throw Error("bmfgc: the frequency " + name + " is not finite");
  const int j = gc - 1;
  ParamMatrix out = K;
  const cplx mjj = M.value(j, j);
  out.value(j, j) = omega * omega * mjj;
  // The diagonal no longer depends on what K depended on, only on omega and on M.
  for (auto& [n, d] : out.deriv) d(j, j) = 0.0;
  for (const auto& [n, d] : M.deriv) {
    auto it = out.deriv.find(n);
    if (it == out.deriv.end())
      it = out.deriv.emplace(n, Eigen::MatrixXcd::Zero(K.value.rows(), K.value.cols())).first;
    it->second(j, j) += omega * omega * d(j, j);
  }
  auto& dw = out.deriv[name];
  if (dw.size() == 0) dw = Eigen::MatrixXcd::Zero(K.value.rows(), K.value.cols());
  dw(j, j) += 2.0 * omega * mjj;
  out.isComplex = K.isComplex || M.isComplex;
  return out;
}

ParamMatrix structuralDampingGc(const ParamMatrix& K, const std::vector<int>& gcs, double d,
                                const std::string& name) {
  checkSquare(K, "sdgc");
  checkDerivs(K, "sdgc");
  if (gcs.empty()) throw Error("sdgc: no generalized coordinates given");
  if (!std::isfinite(d)) throw Error("sdgc: the damping " + name + " is not finite");
  const Eigen::Index n = K.value.rows();
  std::vector<bool> hit(n, false);
  for (int g : gcs) {
    checkGc(K, g, "sdgc");
    hit[g - 1] = true;
  }
  const cplx f(1.0, d);
  ParamMatrix out = K;
  Eigen::MatrixXcd dd = Eigen::MatrixXcd::Zero(n, n);
  for (Eigen::Index c = 0; c < n; ++c)
    for (Eigen::Index r = 0; r < n; ++r) {
      if (!hit[r] && !hit[c]) continue;
      double re = K.value(r, c).real();
      out.value(r, c) = re * f;
      dd(r, c) = cplx(0.0, re);
      for (auto& [nm, dm] : out.deriv) dm(r, c) = K.deriv.at(nm)(r, c).real() * f;
    }
  auto it = out.deriv.find(name);
  if (it == out.deriv.end())
    out.deriv.emplace(name, dd);
  else  // the same parameter also acted earlier: product rule
    it->second += dd;
  out.isComplex = true;
  return out;
}

ParamMatrix uniformStructuralDamping(const ParamMatrix& K, double d, const std::string& name) {
  checkDerivs(K, "sdamp");
  if (!std::isfinite(d)) throw Error("sdamp: the damping is not finite");
  const cplx f(1.0, d);
  ParamMatrix out = K;
  out.value = K.value * f;
  for (auto& [n, dm] : out.deriv) dm *= f;
  // out.deriv already holds f dK/d(name) when K depended on it; add K d f/d(name) = i K.
  auto it = out.deriv.find(name);
  if (it == out.deriv.end())
    out.deriv.emplace(name, K.value * cplx(0.0, 1.0));
  else
    it->second += K.value * cplx(0.0, 1.0);
  out.isComplex = true;
  return out;
}

ParamMatrix setElement(const ParamMatrix& A, int row, int col, cplx value,
                       const std::map<std::string, cplx>& dvalue) {
  checkDerivs(A, "element equation");
  if (row < 1 || row > A.value.rows() || col < 1 || col > A.value.cols())
    throw Error("element [" + std::to_string(row) + "," + std::to_string(col) +
                "] is outside the " + std::to_string(A.value.rows()) + "x" +
                std::to_string(A.value.cols()) + " matrix");
  ParamMatrix out = A;
  out.value(row - 1, col - 1) = value;
  for (auto& [n, d] : out.deriv) d(row - 1, col - 1) = 0.0;
  for (const auto& [n, dv] : dvalue) {
    auto it = out.deriv.find(n);
    if (it == out.deriv.end())
      it = out.deriv.emplace(n, Eigen::MatrixXcd::Zero(A.value.rows(), A.value.cols())).first;
    it->second(row - 1, col - 1) = dv;
  }
  if (value.imag() != 0.0) out.isComplex = true;
  return out;
}

bool hasCoupling(const Eigen::MatrixXcd& K, int gc, double tol) {
  if (gc < 1 || gc > K.rows() || K.rows() != K.cols()) return false;
  const int j = gc - 1;
  double ref = std::abs(K(j, j));
  for (Eigen::Index i = 0; i < K.rows(); ++i) {
    if (i == j) continue;
    if (std::abs(K(i, j)) > tol * ref || std::abs(K(j, i)) > tol * ref) return true;
  }
  return false;
}

}  // namespace flaps::parameterizations
