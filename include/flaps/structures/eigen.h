// Eigenproblems of structural dynamics (manual 3.2.1 eq. 3.14, 3.1 eq. 3.1; docs/eigen.md).
//
// - Vibration K phi = lambda M phi, lambda = omega^2, with K symmetric positive
//   semi-definite and M symmetric positive definite: dense by LAPACK dsygvd, sparse
//   by shift-invert Lanczos (Spectra) on a CHOLMOD factorization of K - sigma M.
//   A negative shift puts rigid-body modes (lambda = 0) inside the spectrum the
//   Lanczos process converges to first, so free models need nothing special.
// - Buckling (K + lambda Kg) phi = 0 (dense, dsygvd on -Kg phi = (1/lambda) K phi).
// - Polynomial s^2 M + s C + K (C = viscous damping + gyroscopic, complex or
//   unsymmetric): linearized to a 2n generalized problem and solved by QZ (zggev);
//   for large sparse real models by shift-invert Arnoldi (Spectra's GenEigsSolver
//   on the real form of the complex shift-inverted 2n pencil) for the roots nearest
//   a complex shift, each product one solve with a sparse LU of
//   P(sigma) = sigma^2 M + sigma C + K.
// - Sparse buckling by shift-invert Lanczos on K (CHOLMOD LL'), -Kg phi = mu K phi.
//
// Engines throw flaps::Error without a location; commands attach theirs.
#pragma once

#include <complex>
#include <limits>
#include <optional>
#include <string>

#include <Eigen/Dense>
#include <Eigen/Sparse>

namespace flaps::structures {

using SpMat = Eigen::SparseMatrix<double>;

struct VibrationOptions {
  // The lowest `nmodes` modes, unless a band is given.
  int nmodes = 10;
  // Band of eigenvalues lambda = omega^2 [(rad/s)^2]; both finite to select a band.
  double bandLow = std::numeric_limits<double>::quiet_NaN();
  double bandHigh = std::numeric_limits<double>::quiet_NaN();
  // Shift sigma [(rad/s)^2] for the sparse solver's factorization K - sigma M. The
  // default is -(2 pi 0.1 Hz)^2: below any rigid-body mode, so K - sigma M is
  // positive definite for a free model.
  std::optional<double> shift;
  double tolerance = 1e-12;  // Lanczos convergence (relative, on the shift-inverted values)
  int maxIterations = 2000;  // Lanczos restarts
  // Verify the lowest-N result with a Sturm count (an LDL' factorization at the
  // top of the computed spectrum): no mode may have been missed.
  bool sturmCheck = false;
  // Names of the matrices, for error messages.
  std::string massName = "mass", stifName = "stiffness";
};

struct VibrationResult {
  Eigen::VectorXd lambda;  // ascending, omega^2 (Rayleigh quotients of the vectors)
  Eigen::MatrixXd phi;     // columns mass-orthonormal: phi' M phi = I
  std::string method;      // "dense dsygvd" or "sparse shift-invert Lanczos"
  int factorizations = 0;
  int operations = 0;      // shift-inverted products (sparse)
  double shift = 0;        // the shift used (sparse)
  int sturmCount = -1;     // eigenvalues below the band top / above-N probe, when counted
  // Wall-clock seconds of the phases (sparse): input checks, factorizations, Lanczos.
  double checkSeconds = 0, factorSeconds = 0, lanczosSeconds = 0;
};

// Errors (flaps::Error) name the matrix: non-symmetric, not positive definite
// mass, singular stiffness at a zero shift, mismatched sizes.
VibrationResult vibrationDense(const Eigen::MatrixXd& K, const Eigen::MatrixXd& M, const VibrationOptions& opt);
VibrationResult vibrationSparse(const SpMat& K, const SpMat& M, const VibrationOptions& opt);

// The number of eigenvalues of K phi = lambda M phi below sigma (Sylvester's law
// of inertia on an LDL' factorization of K - sigma M; M positive definite).
int sturmCount(const SpMat& K, const SpMat& M, double sigma);

// Buckling (K + lambda Kg) phi = 0 with K positive definite: the `n` lowest positive
// load factors lambda, ascending, vectors normalized phi' K phi = 1.
struct BucklingResult {
  Eigen::VectorXd lambda;
  Eigen::MatrixXd phi;
};
BucklingResult bucklingDense(const Eigen::MatrixXd& K, const Eigen::MatrixXd& Kg, int n,
                             const std::string& stifName = "stiffness", const std::string& geomName = "geometric stiffness");

// Polynomial eigenproblem (s^2 M + s C + K) q = 0 by linearization and QZ.
// Returns the roots with Im s >= 0 (the upper half of each conjugate pair of a real
// problem; every root for a complex one with `all`), ordered by |Im s| then Re s;
// vectors scaled so their largest component is 1.
struct PolynomialResult {
  Eigen::VectorXcd s;
  Eigen::MatrixXcd q;
};
PolynomialResult quadraticDense(const Eigen::MatrixXcd& M, const Eigen::MatrixXcd& C, const Eigen::MatrixXcd& K,
                                bool all = false, const std::string& massName = "mass");

// The same for large sparse real M, C, K: the `nroots` roots with Im s >= 0 nearest
// the shift (a point of the complex s plane, e.g. i omega to find the roots near
// the frequency omega), ordered as quadraticDense orders them. Vectors are scaled
// as there. Errors: a singular P(shift) (the shift is a root), no convergence, a
// root whose residual |P(s) q| is not small.
struct QuadraticSparseOptions {
  int nroots = 10;
  std::complex<double> shift{0.0, 2 * 3.14159265358979323846 * 0.1};  // i 2 pi 0.1 Hz
  double tolerance = 1e-12;
  int maxIterations = 2000;
  std::string massName = "mass";
};
struct QuadraticSparseResult : PolynomialResult {
  double maxResidual = 0;  // largest |P(s) q| / ((|s|^2 |M| + |s| |C| + |K|) |q|)
  int operations = 0;      // shift-inverted products
};
QuadraticSparseResult quadraticSparse(const SpMat& M, const SpMat& C, const SpMat& K, const QuadraticSparseOptions& opt);

// Sparse buckling: as bucklingDense, by shift-invert Lanczos on -Kg phi = mu K phi
// (mu = 1/lambda; the largest positive mu are the lowest positive load factors);
// K is factored once (CHOLMOD LL'), so it must be positive definite.
BucklingResult bucklingSparse(const SpMat& K, const SpMat& Kg, int n, const std::string& stifName = "stiffness",
                              const std::string& geomName = "geometric stiffness");

// Generalized matrices of a basis: Phi' A Phi (eq. 3.11).
Eigen::MatrixXd project(const SpMat& A, const Eigen::MatrixXd& phi);
Eigen::MatrixXd project(const Eigen::MatrixXd& A, const Eigen::MatrixXd& phi);

}  // namespace flaps::structures
