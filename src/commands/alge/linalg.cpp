// Inverse, pseudo-inverse and MAC for alge (manual 4.1, 10.5).
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/LU>
#include <Eigen/QR>

#include "flaps/commands/alge_expression.h"

namespace flaps::commands::alge {

Dense Dense::real(Eigen::MatrixXd m) {
  Dense d;
  d.re = std::move(m);
  return d;
}
Dense Dense::cplx(Eigen::MatrixXcd m) {
  Dense d;
  d.complex = true;
  d.cx = std::move(m);
  return d;
}
Eigen::MatrixXcd Dense::asComplex() const { return complex ? cx : re.cast<Complex>(); }
Complex Dense::at(Eigen::Index i, Eigen::Index j) const { return complex ? cx(i, j) : Complex(re(i, j), 0.0); }

namespace {

// Singular when the reciprocal condition number (1-norm estimate from the
// LU factors) is below n*epsilon: the inverse would have no correct digits.
template <class M>
M invertChecked(const M& a) {
  const double eps = std::numeric_limits<double>::epsilon();
  Eigen::PartialPivLU<M> lu(a);
  double rc = lu.rcond();
  if (!(rc > static_cast<double>(a.rows()) * eps)) {
    std::ostringstream msg;
    msg << "the " << a.rows() << " by " << a.cols()
        << " matrix is singular to working precision (reciprocal condition number " << rc << ")";
    throw Error(msg.str());
  }
  return lu.inverse();
}

}  // namespace

Dense inverse(const Dense& a) {
  if (a.rows() != a.cols()) throw Error("inverse of a non-square matrix (use the pseudo-inverse)");
  if (a.rows() == 0) return a;
  if (a.complex) return Dense::cplx(invertChecked(a.cx));
  return Dense::real(invertChecked(a.re));
}

Dense pseudoInverse(const Dense& a) {
  if (a.rows() == 0 || a.cols() == 0) {
    Dense r = a;
    if (a.complex) r.cx.resize(a.cols(), a.rows());
    else r.re.resize(a.cols(), a.rows());
    return r;
  }
  if (a.complex) {
    Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXcd> cod(a.cx);
    return Dense::cplx(cod.pseudoInverse());
  }
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(a.re);
  return Dense::real(cod.pseudoInverse());
}

Eigen::MatrixXd mac(const Dense& a, const Dense& b) {
  if (a.rows() != b.rows()) {
    std::ostringstream msg;
    msg << "MAC needs vectors of the same length: the first argument has " << a.rows()
        << " rows, the second " << b.rows();
    throw Error(msg.str());
  }
  Eigen::MatrixXcd ac = a.asComplex(), bc = b.asComplex();
  Eigen::MatrixXcd cross = ac.adjoint() * bc;
  Eigen::VectorXd na = ac.colwise().squaredNorm().transpose();
  Eigen::VectorXd nb = bc.colwise().squaredNorm().transpose();
  for (Eigen::Index i = 0; i < na.size(); ++i)
    if (na(i) == 0.0) throw Error("MAC: column " + std::to_string(i + 1) + " of the first argument is zero");
  for (Eigen::Index j = 0; j < nb.size(); ++j)
    if (nb(j) == 0.0) throw Error("MAC: column " + std::to_string(j + 1) + " of the second argument is zero");
  Eigen::MatrixXd out(ac.cols(), bc.cols());
  for (Eigen::Index i = 0; i < out.rows(); ++i)
    for (Eigen::Index j = 0; j < out.cols(); ++j) out(i, j) = std::norm(cross(i, j)) / (na(i) * nb(j));
  return out;
}

}  // namespace flaps::commands::alge
