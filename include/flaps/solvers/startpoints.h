// Start points for flutter tracking (manual 7.3, algorithms.md "Start points").
//
// Open-loop problems are quadratic eigenproblems (s^2 M + s C + K) q = 0. With s = gamma mu
// and z = [q; mu q] they become the 2n generalized eigenproblem A z = mu B z,
//   A = [0, I; -K/gamma^2, -C/gamma],  B = [I, 0; 0, M],
// solved by the complex QZ algorithm (LAPACK zggev). The scale gamma = sqrt(|K|/|M|)
// (Frobenius norms) brings the roots to order one, which keeps the blocks balanced.
// Roots with beta = 0 (singular M) are infinite and dropped.
//
// The aerodynamic terms make the real problem nonlinear in s; each linearized root is then
// corrected by Newton's method on the bordered system
//   D(s) q = 0,  c^* q - 1 = 0,   c = q0 / |q0|^2,
// in the 2n+2 real unknowns (Re q, Im q, sigma, omega) with s = sigma + i omega. Real
// unknowns are used because p-k aerodynamics (functions of Im p only) are not analytic in s,
// so D is supplied with its two real partial derivatives.
#pragma once

#include <complex>
#include <functional>
#include <vector>

#include <Eigen/Dense>

namespace flaps::solvers {

struct QuadraticRoot {
  std::complex<double> s;
  Eigen::VectorXcd q;  // unit 2-norm
};

// All finite roots of (s^2 M + s C + K) q = 0 (C may be empty: no damping). Throws
// flaps::Error when the sizes disagree or LAPACK fails.
std::vector<QuadraticRoot> quadraticRoots(const Eigen::MatrixXcd& M, const Eigen::MatrixXcd& C,
                                          const Eigen::MatrixXcd& K);

// Roots with Im s >= 0 and omegaMin <= Im s <= omegaMax (rad/s), by increasing frequency.
std::vector<QuadraticRoot> selectRoots(const std::vector<QuadraticRoot>& roots, double omegaMin,
                                       double omegaMax);

// D(s) with dD/dsigma and dD/domega.
using CharacteristicFunction = std::function<void(std::complex<double> s, Eigen::MatrixXcd& D,
                                                  Eigen::MatrixXcd& dDdsigma, Eigen::MatrixXcd& dDdomega)>;

struct RootCorrection {
  bool converged = false;
  int iterations = 0;
  std::complex<double> s;
  Eigen::VectorXcd q;        // unit 2-norm
  double relativeResidual = 0.0;  // |D q| / (|D|_F |q|)
};

RootCorrection correctRoot(const CharacteristicFunction& D, std::complex<double> s0, const Eigen::VectorXcd& q0,
                           int maxIterations = 40, double tolerance = 1e-12);

}  // namespace flaps::solvers
