// A CHOLMOD factorization of a sparse symmetric matrix, owned (RAII).
// Internal to the structures library.
//
// Supernodal LL' for positive definite matrices (the shift-invert operator below
// the spectrum, static condensation); simplicial LDL' for indefinite ones, whose
// negative pivots count the eigenvalues below a shift (Sturm count).
#pragma once

#include <vector>

#include <cholmod.h>
#include <Eigen/Sparse>

namespace flaps::structures::detail {

class CholmodFactor {
 public:
  enum class Kind { LLt, LDLt };
  CholmodFactor();
  ~CholmodFactor();
  CholmodFactor(const CholmodFactor&) = delete;
  CholmodFactor& operator=(const CholmodFactor&) = delete;

  // Factors A (only its lower triangle is read). Returns false when A is not
  // positive definite (LLt) or has a zero pivot (LDLt); failedColumn() then
  // tells the (0-based) column of the original ordering where it failed.
  bool factor(const Eigen::SparseMatrix<double>& A, Kind kind);
  int failedColumn() const { return failed_; }
  // x = A^-1 b for n-vectors; reuses workspace between calls.
  void solve(const double* b, double* x);
  // LDLt only: number of negative pivots (= negative eigenvalues of A).
  int negativePivots() const;
  Eigen::Index size() const { return n_; }

 private:
  cholmod_common c_;
  cholmod_factor* L_ = nullptr;
  cholmod_dense* y_ = nullptr;  // solve2 workspaces
  cholmod_dense* e_ = nullptr;
  cholmod_dense* x_ = nullptr;
  Eigen::SparseMatrix<double> lower_;
  Eigen::Index n_ = 0;
  int failed_ = -1;
};

}  // namespace flaps::structures::detail
