// Rational-function approximation of unsteady aerodynamics (manual 6.1.3, appendix E).
//
// Roger's form, eq. E.2, in the complex reduced frequency p = rfr + i rfi (= s / vtas with the
// project's unit reference length):
//     Q(p) ~ R_0 + p R_1 + p^2 R_2 + sum_{i=1..l} p / (p + beta_i) R_{i+2},
// with real matrices R and real lags beta_i > 0. Given Q_k = Q(p_k), k = 1..m, the R are the
// least-squares solution of the real system E.4 (real and imaginary parts of each p_k as two
// rows), solved by column-pivoted QR with the columns scaled to unit length so that p^2 and
// p/(p+beta) columns of very different size do not spoil the solution. The fit needs
// 2m >= l + 3 independent rows; a rank-deficient system is an error (too few matrices, or a
// lag repeated).
//
// The fit error is reported as relative Frobenius norms:
//     rms = sqrt( sum_k |Q(p_k) - Q_k|^2 / sum_k |Q_k|^2 ),  max = max_k |Q(p_k) - Q_k| / |Q_k|.
#pragma once

#include <vector>

#include <Eigen/Dense>

#include "flaps/core/xdr.h"
#include "flaps/parameterizations/param_matrix.h"

namespace flaps::parameterizations {

class RationalApprox {
 public:
  RationalApprox() = default;
  // Fit matrices Q[k] given at p[k] (= rfr_k + i rfi_k).
  static RationalApprox fit(const std::vector<cplx>& p, const std::vector<Eigen::MatrixXcd>& Q,
                            const std::vector<double>& beta);

  const std::vector<double>& beta() const { return beta_; }
  // R_0, R_1, R_2, R_3 ... R_{l+2}
  const std::vector<Eigen::MatrixXd>& coefficients() const { return R_; }
  Eigen::Index rows() const { return R_.empty() ? 0 : R_[0].rows(); }
  Eigen::Index cols() const { return R_.empty() ? 0 : R_[0].cols(); }

  Eigen::MatrixXcd value(cplx p) const;
  Eigen::MatrixXcd derivative(cplx p) const;  // dQ/dp, Q analytic in p
  // Value and dQ/dp keyed as "p" (the caller chains p = s/vtas).
  ParamMatrix evaluate(cplx p) const;

  double rmsError() const { return rms_; }
  double maxError() const { return max_; }
  const std::vector<double>& pointErrors() const { return pointErr_; }  // per data matrix
  const std::vector<cplx>& points() const { return p_; }

  // The recipe: lags, data points, coefficients and the fit errors.
  void write(xdr::Writer& w) const;
  static RationalApprox read(xdr::Reader& r);

 private:
  std::vector<double> beta_;
  std::vector<cplx> p_;
  std::vector<Eigen::MatrixXd> R_;
  double rms_ = 0, max_ = 0;
  std::vector<double> pointErr_;
};

}  // namespace flaps::parameterizations
