#include "structures/cholmod_factor.h"

#include <cstring>

#include "flaps/core/error.h"

namespace flaps::structures::detail {

CholmodFactor::CholmodFactor() {
  cholmod_start(&c_);
  c_.print = 0;
  c_.error_handler = nullptr;  // failures are reported through c_.status
}

CholmodFactor::~CholmodFactor() {
  if (L_) cholmod_free_factor(&L_, &c_);
  if (x_) cholmod_free_dense(&x_, &c_);
  if (y_) cholmod_free_dense(&y_, &c_);
  if (e_) cholmod_free_dense(&e_, &c_);
  cholmod_finish(&c_);
}

bool CholmodFactor::factor(const Eigen::SparseMatrix<double>& A, Kind kind) {
  if (L_) cholmod_free_factor(&L_, &c_);
  n_ = A.rows();
  failed_ = -1;
  lower_ = A.triangularView<Eigen::Lower>();
  lower_.makeCompressed();
  cholmod_sparse s{};
  s.nrow = s.ncol = static_cast<size_t>(n_);
  s.nzmax = static_cast<size_t>(lower_.nonZeros());
  s.p = lower_.outerIndexPtr();
  s.i = lower_.innerIndexPtr();
  s.x = lower_.valuePtr();
  s.stype = -1;  // symmetric, lower triangle stored
  s.itype = CHOLMOD_INT;
  s.xtype = CHOLMOD_REAL;
  s.dtype = CHOLMOD_DOUBLE;
  s.sorted = 1;
  s.packed = 1;
  if (kind == Kind::LLt) {
    c_.supernodal = CHOLMOD_AUTO;
    c_.final_ll = 1;
  } else {
    // Supernodal factors are LL' only; the inertia needs D, so stay simplicial.
    c_.supernodal = CHOLMOD_SIMPLICIAL;
    c_.final_ll = 0;
  }
  L_ = cholmod_analyze(&s, &c_);
  if (!L_) throw Error("CHOLMOD could not analyze a " + std::to_string(n_) + " by " + std::to_string(n_) + " matrix (out of memory?)");
  cholmod_factorize(&s, L_, &c_);
  if (c_.status == CHOLMOD_NOT_POSDEF || L_->minor < L_->n) {
    const size_t k = L_->minor;
    // L_->minor is a position in the fill-reducing order; report the original column.
    failed_ = (k < L_->n && L_->Perm) ? static_cast<const int*>(L_->Perm)[k] : static_cast<int>(k);
    return false;
  }
  if (c_.status < CHOLMOD_OK) throw Error("CHOLMOD factorization failed (status " + std::to_string(c_.status) + ")");
  return true;
}

void CholmodFactor::solve(const double* b, double* x) {
  cholmod_dense bd{};
  bd.nrow = static_cast<size_t>(n_);
  bd.ncol = 1;
  bd.nzmax = bd.nrow;
  bd.d = bd.nrow;
  bd.x = const_cast<double*>(b);
  bd.xtype = CHOLMOD_REAL;
  bd.dtype = CHOLMOD_DOUBLE;
  if (!cholmod_solve2(CHOLMOD_A, L_, &bd, nullptr, &x_, nullptr, &y_, &e_, &c_))
    throw Error("CHOLMOD solve failed (status " + std::to_string(c_.status) + ")");
  std::memcpy(x, x_->x, sizeof(double) * static_cast<size_t>(n_));
}

int CholmodFactor::negativePivots() const {
  if (!L_ || L_->is_ll || L_->is_super) return -1;
  const int* p = static_cast<const int*>(L_->p);
  const double* v = static_cast<const double*>(L_->x);
  int neg = 0;
  // Simplicial LDL': D(j,j) is the first entry of column j.
  for (size_t j = 0; j < L_->n; ++j)
    if (v[p[j]] < 0) ++neg;
  return neg;
}

}  // namespace flaps::structures::detail
