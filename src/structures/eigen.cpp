// Eigenproblems: see include/flaps/structures/eigen.h.
#include "flaps/structures/eigen.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <vector>

#include <Eigen/SparseLU>
#include <Spectra/GenEigsSolver.h>
#include <Spectra/SymGEigsShiftSolver.h>
#include <Spectra/SymGEigsSolver.h>

#include "flaps/core/error.h"
#include "flaps/solvers/lapack.h"
#include "structures/cholmod_factor.h"

extern "C" {
// Symmetric-definite generalized eigenproblem A x = lambda B x (divide and conquer).
void dsygvd_(const int* itype, const char* jobz, const char* uplo, const int* n, double* a, const int* lda, double* b,
             const int* ldb, double* w, double* work, const int* lwork, int* iwork, const int* liwork, int* info,
             std::size_t, std::size_t);
}

namespace flaps::structures {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

constexpr double kDefaultShiftHz = 0.1;

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

template <class Mat>
void checkSquare(const Mat& A, const std::string& name) {
  if (A.rows() != A.cols())
    throw Error(name + " is " + std::to_string(A.rows()) + " by " + std::to_string(A.cols()) + ", not square");
  if (A.rows() == 0) throw Error(name + " is empty");
}

template <class Mat>
void checkPair(const Mat& K, const Mat& M, const std::string& kName, const std::string& mName) {
  checkSquare(K, kName);
  checkSquare(M, mName);
  if (K.rows() != M.rows())
    throw Error(kName + " has " + std::to_string(K.rows()) + " freedoms but " + mName + " has " +
                std::to_string(M.rows()) + ": the matrices belong to different models");
}

void checkSymmetric(const MatrixXd& A, const std::string& name) {
  if (!A.allFinite()) throw Error(name + " has non-finite elements");
  const double scale = A.cwiseAbs().maxCoeff();
  const double asym = (A - A.transpose()).cwiseAbs().maxCoeff();
  if (asym > 1e-10 * scale)
    throw Error(name + " is not symmetric (largest |A(i,j) - A(j,i)| = " + num(asym) + ", largest element " + num(scale) +
                "); vibration modes need symmetric mass and stiffness");
}

void checkSymmetric(const SpMat& A, const std::string& name) {
  double scale = 0;
  for (Index k = 0; k < A.outerSize(); ++k)
    for (SpMat::InnerIterator it(A, k); it; ++it) {
      if (!std::isfinite(it.value())) throw Error(name + " has non-finite elements");
      scale = std::max(scale, std::fabs(it.value()));
    }
  const SpMat d = A - SpMat(A.transpose());
  double asym = 0;
  for (Index k = 0; k < d.outerSize(); ++k)
    for (SpMat::InnerIterator it(d, k); it; ++it) asym = std::max(asym, std::fabs(it.value()));
  if (asym > 1e-10 * scale)
    throw Error(name + " is not symmetric (largest |A(i,j) - A(j,i)| = " + num(asym) + ", largest element " + num(scale) +
                "); vibration modes need symmetric mass and stiffness");
}

bool hasBand(const VibrationOptions& o) { return std::isfinite(o.bandLow) && std::isfinite(o.bandHigh); }

// Rayleigh quotients and mass normalization of computed vectors: the quotient is
// accurate to the square of the vector's error, and a rigid-body vector's is
// zero to round-off.
template <class Mat>
void finish(const Mat& K, const Mat& M, VibrationResult& r, const std::string& mName) {
  for (Index j = 0; j < r.phi.cols(); ++j) {
    const VectorXd Mv = M * r.phi.col(j);
    const double m = r.phi.col(j).dot(Mv);
    if (!(m > 0)) throw Error(mName + " is not positive definite: a mode has generalized mass " + num(m));
    r.phi.col(j) /= std::sqrt(m);
    const VectorXd Kv = K * r.phi.col(j);
    r.lambda(j) = r.phi.col(j).dot(Kv);
  }
  // Sort ascending (the quotients keep the solver's order up to round-off).
  std::vector<Index> order(static_cast<size_t>(r.lambda.size()));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](Index a, Index b) { return r.lambda(a) < r.lambda(b); });
  VectorXd l(r.lambda.size());
  MatrixXd p(r.phi.rows(), r.phi.cols());
  for (size_t k = 0; k < order.size(); ++k) {
    l(Index(k)) = r.lambda(order[k]);
    p.col(Index(k)) = r.phi.col(order[k]);
  }
  r.lambda = l;
  r.phi = p;
}

// y = (K - sigma M)^-1 x through a factorization made once for the fixed shift.
class ShiftInvertOp {
 public:
  using Scalar = double;
  explicit ShiftInvertOp(detail::CholmodFactor& f) : f_(f) {}
  Index rows() const { return f_.size(); }
  Index cols() const { return f_.size(); }
  void set_shift(double) {}  // the factor was made at the solver's shift
  void perform_op(const double* x, double* y) const {
    ++count;
    f_.solve(x, y);
  }
  mutable int count = 0;

 private:
  detail::CholmodFactor& f_;
};

class MassOp {
 public:
  using Scalar = double;
  explicit MassOp(const SpMat& M) : M_(M) {}
  Index rows() const { return M_.rows(); }
  Index cols() const { return M_.cols(); }
  void perform_op(const double* x, double* y) const {
    Eigen::Map<const VectorXd> xv(x, M_.cols());
    Eigen::Map<VectorXd> yv(y, M_.rows());
    yv.noalias() = M_ * xv;
  }
  MatrixXd operator*(const Eigen::Ref<const MatrixXd>& X) const { return M_ * X; }

 private:
  const SpMat& M_;
};

// Factors M to prove it positive definite (the Lanczos inner product is x' M y).
void checkMassDefinite(const SpMat& M, const std::string& mName) {
  bool diagonal = true;
  for (Index k = 0; k < M.outerSize() && diagonal; ++k)
    for (SpMat::InnerIterator it(M, k); it; ++it)
      if (it.row() != it.col() && it.value() != 0) {
        diagonal = false;
        break;
      }
  if (diagonal) {
    const VectorXd d = M.diagonal();
    for (Index i = 0; i < d.size(); ++i)
      if (!(d(i) > 0))
        throw Error(mName + " is not positive definite: diagonal element " + std::to_string(i + 1) + " is " + num(d(i)) +
                    (d(i) == 0 ? " (a massless freedom: condense it out first, e.g. reduce{method=guyan})" : ""));
    return;
  }
  detail::CholmodFactor f;
  if (!f.factor(M, detail::CholmodFactor::Kind::LLt))
    throw Error(mName + " is not positive definite (the Cholesky factorization fails at freedom " +
                std::to_string(f.failedColumn() + 1) + ")");
}

SpMat shifted(const SpMat& K, const SpMat& M, double sigma) {
  SpMat A = K - sigma * M;
  A.makeCompressed();
  return A;
}

// A phi = w B phi with B positive definite (LAPACK dsygvd, workspace queried first):
// a's columns become the B-orthonormal eigenvectors, w the eigenvalues ascending.
// Returns dsygvd's info (> n: B's leading minor of order info - n is not positive).
int symmetricDefinite(MatrixXd& a, MatrixXd& b, VectorXd& w) {
  const int n = static_cast<int>(a.rows());
  const int itype = 1;
  int info = 0, lwork = -1, liwork = -1, iw = 0;
  double wq = 0;
  dsygvd_(&itype, "V", "L", &n, a.data(), &n, b.data(), &n, w.data(), &wq, &lwork, &iw, &liwork, &info, 1, 1);
  lwork = static_cast<int>(wq);
  liwork = iw;
  std::vector<double> work(static_cast<size_t>(std::max(1, lwork)));
  std::vector<int> iwork(static_cast<size_t>(std::max(1, liwork)));
  dsygvd_(&itype, "V", "L", &n, a.data(), &n, b.data(), &n, w.data(), work.data(), &lwork, iwork.data(), &liwork, &info,
          1, 1);
  return info;
}

}  // namespace

VibrationResult vibrationDense(const MatrixXd& K, const MatrixXd& M, const VibrationOptions& opt) {
  checkPair(K, M, opt.stifName, opt.massName);
  checkSymmetric(K, opt.stifName);
  checkSymmetric(M, opt.massName);
  const int n = static_cast<int>(K.rows());
  MatrixXd a = K, b = M;
  VectorXd w(n);
  const int info = symmetricDefinite(a, b, w);
  if (info > n)
    throw Error(opt.massName + " is not positive definite (its leading minor of order " + std::to_string(info - n) +
                " is not positive)");
  if (info != 0) throw Error("dsygvd did not converge (info " + std::to_string(info) + ") for " + opt.stifName);
  VibrationResult r;
  r.method = "dense dsygvd";
  std::vector<Index> keep;
  for (Index j = 0; j < n; ++j) {
    if (hasBand(opt) ? (w(j) >= opt.bandLow && w(j) <= opt.bandHigh) : j < opt.nmodes) keep.push_back(j);
  }
  r.lambda.resize(Index(keep.size()));
  r.phi.resize(n, Index(keep.size()));
  for (size_t k = 0; k < keep.size(); ++k) {
    r.lambda(Index(k)) = w(keep[k]);
    r.phi.col(Index(k)) = a.col(keep[k]);
  }
  finish(K, M, r, opt.massName);
  return r;
}

int sturmCount(const SpMat& K, const SpMat& M, double sigma) {
  detail::CholmodFactor f;
  double s = sigma;
  // An exact eigenvalue at the shift gives a zero pivot: move off it slightly.
  for (int tries = 0; tries < 4; ++tries) {
    if (f.factor(shifted(K, M, s), detail::CholmodFactor::Kind::LDLt)) return f.negativePivots();
    s = sigma - (1e-9 * (1 + std::fabs(sigma))) * std::pow(10.0, tries);
  }
  throw Error("the Sturm count at " + num(sigma) + " (rad/s)^2 hit zero pivots repeatedly");
}

VibrationResult vibrationSparse(const SpMat& K, const SpMat& M, const VibrationOptions& opt) {
  using Clock = std::chrono::steady_clock;
  auto seconds = [](Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); };
  auto t0 = Clock::now();
  checkPair(K, M, opt.stifName, opt.massName);
  checkSymmetric(K, opt.stifName);
  checkSymmetric(M, opt.massName);
  checkMassDefinite(M, opt.massName);
  const Index n = K.rows();
  VibrationResult r;
  r.checkSeconds = seconds(t0);
  t0 = Clock::now();
  r.method = "sparse shift-invert Lanczos";
  r.factorizations = 1;

  double sigma = opt.shift ? *opt.shift : -std::pow(2 * M_PI * kDefaultShiftHz, 2);
  Index nev = opt.nmodes;
  detail::CholmodFactor f;
  if (hasBand(opt)) {
    if (!(opt.bandHigh > opt.bandLow)) throw Error("the frequency band is empty (its top is not above its bottom)");
    // Sylvester's law of inertia: the number of eigenvalues in the band, exactly.
    const double low = opt.bandLow > 0 ? opt.bandLow : sigma;
    const int below = opt.bandLow > 0 ? sturmCount(K, M, low) : 0;
    const int top = sturmCount(K, M, opt.bandHigh);
    r.factorizations += opt.bandLow > 0 ? 2 : 1;
    r.sturmCount = top - below;
    nev = top - below;
    // Shifted to the middle of the band, the band's eigenvalues are exactly the
    // nev closest to the shift.
    if (opt.bandLow > 0) sigma = 0.5 * (opt.bandLow + opt.bandHigh);
    if (nev == 0) {
      r.lambda.resize(0);
      r.phi.resize(n, 0);
      r.shift = sigma;
      return r;
    }
    if (!f.factor(shifted(K, M, sigma), opt.bandLow > 0 ? detail::CholmodFactor::Kind::LDLt : detail::CholmodFactor::Kind::LLt)) {
      sigma *= 1 + 1e-7;
      if (!f.factor(shifted(K, M, sigma), detail::CholmodFactor::Kind::LDLt))
        throw Error("K - sigma M is singular at the band's centre " + num(sigma) + " (rad/s)^2");
    }
  } else {
    if (nev < 1) throw Error("the number of modes must be at least 1");
    if (!f.factor(shifted(K, M, sigma), detail::CholmodFactor::Kind::LLt)) {
      const std::string at = " (at freedom " + std::to_string(f.failedColumn() + 1) + ")";
      if (sigma == 0)
        throw Error(opt.stifName + " is singular or not positive definite" + at +
                    ": the model has rigid-body or mechanism modes, or is not supported; use a negative shift "
                    "(shift=-0.1 Hz, the default) to find them");
      if (sigma < 0)
        throw Error(opt.stifName + " is not positive semi-definite" + at + ": K - sigma M is indefinite at shift " +
                    num(sigma) + " (rad/s)^2, so the model has modes with negative eigenvalues");
      // A positive shift inside the spectrum: fall back to LDL'.
      if (!f.factor(shifted(K, M, sigma), detail::CholmodFactor::Kind::LDLt))
        throw Error("K - sigma M is singular at the shift " + num(sigma) + " (rad/s)^2: the shift is an eigenvalue");
    }
  }
  if (nev >= n) throw Error("asked for " + std::to_string(nev) + " modes of a " + std::to_string(n) +
                            "-freedom model: the sparse solver finds at most n-1 (use method=dense)");
  r.factorSeconds = seconds(t0);
  t0 = Clock::now();
  const Index ncv = std::min<Index>(n, std::max<Index>(2 * nev + 1, nev + 20));
  ShiftInvertOp op(f);
  MassOp bop(M);
  Spectra::SymGEigsShiftSolver<ShiftInvertOp, MassOp, Spectra::GEigsMode::ShiftInvert> eigs(op, bop, nev, ncv, sigma);
  eigs.init();
  eigs.compute(Spectra::SortRule::LargestMagn, opt.maxIterations, opt.tolerance, Spectra::SortRule::SmallestAlge);
  if (eigs.info() != Spectra::CompInfo::Successful)
    throw Error("the Lanczos iteration did not converge for " + std::to_string(nev) + " modes in " +
                std::to_string(opt.maxIterations) + " restarts (" + std::to_string(eigs.num_iterations()) +
                " done); try another shift or fewer modes");
  r.lambda = eigs.eigenvalues();
  r.phi = eigs.eigenvectors();
  r.operations = op.count;
  r.shift = sigma;
  finish(K, M, r, opt.massName);
  r.lanczosSeconds = seconds(t0);
  if (hasBand(opt)) {
    // Round-off at the band edges: keep what the Sturm count says is inside.
    std::vector<Index> keep;
    for (Index j = 0; j < r.lambda.size(); ++j)
      if (r.lambda(j) >= opt.bandLow * (1 - 1e-12) - 1e-300 && r.lambda(j) <= opt.bandHigh * (1 + 1e-12)) keep.push_back(j);
    if (Index(keep.size()) != r.lambda.size()) {
      VectorXd l(Index(keep.size()));
      MatrixXd p(n, Index(keep.size()));
      for (size_t k = 0; k < keep.size(); ++k) {
        l(Index(k)) = r.lambda(keep[k]);
        p.col(Index(k)) = r.phi.col(keep[k]);
      }
      r.lambda = l;
      r.phi = p;
    }
  } else if (opt.sturmCheck) {
    // Just above the highest computed eigenvalue (below the next one, if the
    // spectrum is not degenerate there) there must be exactly nev eigenvalues.
    const double top = r.lambda(nev - 1);
    const double probe = top + 1e-6 * std::max(std::fabs(top), 1.0);
    r.sturmCount = sturmCount(K, M, probe);
    ++r.factorizations;
    if (r.sturmCount < nev)
      throw Error("Sturm check failed: only " + std::to_string(r.sturmCount) + " eigenvalues below " + num(probe) +
                  " but " + std::to_string(nev) + " computed");
    if (r.sturmCount > nev)
      throw Error("Sturm check failed: " + std::to_string(r.sturmCount) + " eigenvalues below " + num(probe) +
                  " but only " + std::to_string(nev) + " computed (a mode was missed; try a shift nearer the spectrum)");
  }
  return r;
}

BucklingResult bucklingDense(const MatrixXd& K, const MatrixXd& Kg, int nwant, const std::string& kName,
                             const std::string& gName) {
  checkPair(K, Kg, kName, gName);
  checkSymmetric(K, kName);
  checkSymmetric(Kg, gName);
  // (K + lambda Kg) phi = 0  <=>  -Kg phi = mu K phi with mu = 1/lambda; K must be definite.
  const int n = static_cast<int>(K.rows());
  MatrixXd a = -Kg, b = K;
  VectorXd w(n);
  const int info = symmetricDefinite(a, b, w);
  if (info > n)
    throw Error(kName + " is not positive definite (leading minor of order " + std::to_string(info - n) +
                "); buckling needs a supported structure");
  if (info != 0) throw Error("dsygvd did not converge (info " + std::to_string(info) + ") for " + gName);
  BucklingResult r;
  // The largest positive mu are the smallest positive load factors.
  std::vector<Index> pos;
  for (Index j = n - 1; j >= 0; --j)
    if (w(j) > 1e-14 * w.cwiseAbs().maxCoeff()) pos.push_back(j);
  const size_t m = std::min<size_t>(pos.size(), static_cast<size_t>(std::max(0, nwant)));
  r.lambda.resize(Index(m));
  r.phi.resize(n, Index(m));
  for (size_t k = 0; k < m; ++k) {
    r.lambda(Index(k)) = 1 / w(pos[k]);
    r.phi.col(Index(k)) = a.col(pos[k]) / std::sqrt(a.col(pos[k]).dot(K * a.col(pos[k])));
  }
  return r;
}

PolynomialResult quadraticDense(const Eigen::MatrixXcd& M, const Eigen::MatrixXcd& C, const Eigen::MatrixXcd& K, bool all,
                                const std::string& massName) {
  using Eigen::MatrixXcd;
  const Index n = M.rows();
  if (M.cols() != n || C.rows() != n || C.cols() != n || K.rows() != n || K.cols() != n)
    throw Error("the mass, damping/gyroscopic and stiffness matrices must be square and of one size");
  // A z = s B z with z = [q; w], w = s q / gamma: the first rows say s q = gamma w,
  // the last (divided by gamma) s M w = -K q / gamma - C w. gamma = sqrt(|K|/|M|)
  // balances the blocks, which QZ's accuracy depends on.
  const double nk = K.norm(), nm = M.norm();
  const double gamma = (nk > 0 && nm > 0) ? std::sqrt(nk / nm) : 1.0;
  MatrixXcd A = MatrixXcd::Zero(2 * n, 2 * n), B = MatrixXcd::Zero(2 * n, 2 * n);
  A.topRightCorner(n, n) = gamma * MatrixXcd::Identity(n, n);
  A.bottomLeftCorner(n, n) = -K / gamma;
  A.bottomRightCorner(n, n) = -C;
  B.topLeftCorner(n, n) = MatrixXcd::Identity(n, n);
  B.bottomRightCorner(n, n) = M;
  const int N = static_cast<int>(2 * n);
  Eigen::VectorXcd alpha(N), beta(N);
  MatrixXcd vr(N, N);
  std::complex<double> vl1;
  const int one = 1;
  int info = 0, lwork = -1;
  std::complex<double> wq;
  std::vector<double> rwork(static_cast<size_t>(8 * N));
  zggev_("N", "V", &N, A.data(), &N, B.data(), &N, alpha.data(), beta.data(), &vl1, &one, vr.data(), &N, &wq, &lwork,
         rwork.data(), &info, 1, 1);
  lwork = static_cast<int>(wq.real());
  std::vector<std::complex<double>> work(static_cast<size_t>(std::max(1, lwork)));
  zggev_("N", "V", &N, A.data(), &N, B.data(), &N, alpha.data(), beta.data(), &vl1, &one, vr.data(), &N, work.data(),
         &lwork, rwork.data(), &info, 1, 1);
  if (info != 0) throw Error("zggev failed (info " + std::to_string(info) + ")");
  struct Root {
    std::complex<double> s;
    Eigen::VectorXcd q;
  };
  std::vector<Root> roots;
  int infinite = 0;
  for (int j = 0; j < N; ++j) {
    if (std::abs(beta(j)) <= 1e-13 * std::abs(alpha(j))) {
      ++infinite;
      continue;
    }
    const std::complex<double> s = alpha(j) / beta(j);
    if (!all && s.imag() < -1e-12 * std::abs(s)) continue;
    Eigen::VectorXcd q = vr.col(j).head(n);
    Index k = 0;
    q.cwiseAbs().maxCoeff(&k);
    if (std::abs(q(k)) == 0) continue;
    q /= q(k);
    roots.push_back({s, q});
  }
  if (infinite > 0) throw Error(massName + " is singular: the polynomial eigenproblem has " + std::to_string(infinite) + " infinite roots");
  std::stable_sort(roots.begin(), roots.end(), [](const Root& a, const Root& b) {
    const double fa = std::fabs(a.s.imag()), fb = std::fabs(b.s.imag());
    if (std::fabs(fa - fb) > 1e-12 * std::max(fa, fb)) return fa < fb;
    return a.s.real() < b.s.real();
  });
  PolynomialResult r;
  r.s.resize(Index(roots.size()));
  r.q.resize(n, Index(roots.size()));
  for (size_t k = 0; k < roots.size(); ++k) {
    r.s(Index(k)) = roots[k].s;
    r.q.col(Index(k)) = roots[k].q;
  }
  return r;
}

namespace {

using CSpMat = Eigen::SparseMatrix<std::complex<double>>;

// The shift-inverted linearized pencil T = (A - sigma B)^-1 B with z = [q; w],
// w = s q / gamma,  A = [0, gamma I; -K/gamma, -C],  B = [I, 0; 0, M].
// The block rows give, for (A - sigma B) [u; v] = B x:
//   P(sigma) u = -(C + sigma M) x1 - gamma M x2,  v = (x1 + sigma u) / gamma,
// so each product is one solve with the n x n sparse LU of P(sigma) =
// sigma^2 M + sigma C + K, never a 2n factorization.
//
// For a complex sigma, T is complex and Spectra's Arnoldi is real: it runs on the
// real 4n operator R = [Re T, -Im T; Im T, Re T], i.e. T applied to x_r + i x_i.
// R's eigenvalues are those of T, 1/(lambda - sigma), and of conj(T), 1/(lambda -
// conj sigma), so the largest in magnitude are exactly the roots nearest sigma (or
// its mirror image); an eigenvector [z; -i z] belongs to T, [z; i z] to conj(T).
// (Spectra's own complex-shift mode uses Re T, whose eigenvalue magnitudes do
// not order the roots by distance from the shift.)
class QuadraticShiftInvertOp {
 public:
  using Scalar = double;
  QuadraticShiftInvertOp(const SpMat& M, const SpMat& C, const SpMat& K, double gamma, std::complex<double> sigma)
      : M_(M), C_(C), K_(K), gamma_(gamma), n_(K.rows()), sigma_(sigma) {
    // A shift on the real axis to round-off makes T and conj(T) one operator, whose
    // doubled eigenvalues the 4n Arnoldi cannot tell apart: treat it as real.
    if (std::fabs(sigma_.imag()) <= 1e-8 * std::max(std::fabs(sigma_.real()), gamma_)) sigma_.imag(0);
    complex_ = sigma_.imag() != 0;
    const CSpMat P = (sigma_ * sigma_) * M_.cast<std::complex<double>>() + sigma_ * C_.cast<std::complex<double>>() +
                     K_.cast<std::complex<double>>();
    lu_.analyzePattern(P);
    lu_.factorize(P);
    if (lu_.info() != Eigen::Success)
      throw Error("P(s) = s^2 M + s C + K is singular at the shift s = " + num(sigma.real()) + (sigma.imag() < 0 ? " - " : " + ") +
                  num(std::fabs(sigma.imag())) + " i: the shift is a root; move it");
  }
  bool complexShift() const { return complex_; }
  std::complex<double> shift() const { return sigma_; }
  Index rows() const { return (complex_ ? 4 : 2) * n_; }
  Index cols() const { return rows(); }
  // z = T x for a complex 2n-vector.
  Eigen::VectorXcd apply(const Eigen::VectorXcd& x) const {
    using Eigen::VectorXcd;
    const VectorXcd x1 = x.head(n_), x2 = x.tail(n_);
    const CSpMat& Mc = Mc_();
    const VectorXcd rhs = -(C_.cast<std::complex<double>>() * x1 + sigma_ * (Mc * x1)) - gamma_ * (Mc * x2);
    const VectorXcd u = lu_.solve(rhs);
    VectorXcd z(2 * n_);
    z.head(n_) = u;
    z.tail(n_) = (x1 + sigma_ * u) / gamma_;
    return z;
  }
  void perform_op(const double* x, double* y) const {
    ++count;
    const Index N = 2 * n_;
    Eigen::VectorXcd xc(N);
    for (Index i = 0; i < N; ++i) xc(i) = {x[i], complex_ ? x[N + i] : 0.0};
    const Eigen::VectorXcd z = apply(xc);
    for (Index i = 0; i < N; ++i) {
      y[i] = z(i).real();
      if (complex_) y[N + i] = z(i).imag();
    }
  }
  mutable int count = 0;

 private:
  const CSpMat& Mc_() const {
    if (Mc.size() == 0) Mc = M_.cast<std::complex<double>>();
    return Mc;
  }
  const SpMat &M_, &C_, &K_;
  double gamma_;
  Index n_;
  std::complex<double> sigma_;
  bool complex_ = false;
  mutable CSpMat Mc;
  Eigen::SparseLU<CSpMat, Eigen::COLAMDOrdering<int>> lu_;
};

// K for the Lanczos inner product of sparse buckling: products K x and solves K^-1 x.
class StiffnessInverseOp {
 public:
  using Scalar = double;
  StiffnessInverseOp(const SpMat& K, detail::CholmodFactor& f) : K_(K), f_(f) {}
  Index rows() const { return K_.rows(); }
  Index cols() const { return K_.cols(); }
  void solve(const double* x, double* y) const {
    ++count;
    f_.solve(x, y);
  }
  void perform_op(const double* x, double* y) const {
    Eigen::Map<VectorXd>(y, K_.rows()).noalias() = K_ * Eigen::Map<const VectorXd>(x, K_.cols());
  }
  MatrixXd operator*(const Eigen::Ref<const MatrixXd>& X) const { return K_ * X; }
  mutable int count = 0;

 private:
  const SpMat& K_;
  detail::CholmodFactor& f_;
};

class NegatedOp {
 public:
  using Scalar = double;
  explicit NegatedOp(const SpMat& A) : A_(A) {}
  Index rows() const { return A_.rows(); }
  Index cols() const { return A_.cols(); }
  void perform_op(const double* x, double* y) const {
    Eigen::Map<VectorXd>(y, A_.rows()).noalias() = -(A_ * Eigen::Map<const VectorXd>(x, A_.cols()));
  }

 private:
  const SpMat& A_;
};

}  // namespace

QuadraticSparseResult quadraticSparse(const SpMat& M, const SpMat& C, const SpMat& K, const QuadraticSparseOptions& opt) {
  const Index n = K.rows();
  if (M.rows() != n || M.cols() != n || C.rows() != n || C.cols() != n || K.cols() != n)
    throw Error("the mass, damping/gyroscopic and stiffness matrices must be square and of one size");
  if (opt.nroots < 1) throw Error("the number of roots must be at least 1");
  // Each root with Im s > 0 comes with its conjugate: ask for both.
  const Index nev = 2 * Index(opt.nroots);
  if (nev > 2 * n - 2)
    throw Error("asked for " + std::to_string(opt.nroots) + " roots of a " + std::to_string(n) +
                "-freedom model: the sparse solver finds at most n-1 (use method=dense)");
  const double nk = K.norm(), nm = M.norm(), nc = C.norm();
  if (!(nm > 0)) throw Error(opt.massName + " is zero");
  const double gamma = nk > 0 ? std::sqrt(nk / nm) : 1.0;
  QuadraticShiftInvertOp op(M, C, K, gamma, opt.shift);
  const Index N = op.rows();
  struct Root {
    std::complex<double> s;
    Eigen::VectorXcd q;
  };
  std::vector<Root> roots;
  QuadraticSparseResult r;
  const CSpMat Mc = M.cast<std::complex<double>>(), Cc = C.cast<std::complex<double>>(), Kc = K.cast<std::complex<double>>();
  // Each wanted root appears twice among R's (or, for a real shift, T's) largest
  // eigenvalues; when the shift lies near the real axis the lower roots compete,
  // and the Krylov space is enlarged until nroots upper ones are found.
  // A margin of extra roots: Arnoldi converges to the largest |nu| as a group, and
  // the ones at the edge of that group may be missed; the nearest nroots of the
  // larger set are kept.
  for (Index want = std::min(N - 2, nev + 2 * std::max<Index>(5, opt.nroots / 2));; want = std::min(N - 2, 2 * want)) {
    roots.clear();
    r.maxResidual = 0;
    const Index ncv = std::min<Index>(N, std::max<Index>(2 * want + 1, want + 20));
    Spectra::GenEigsSolver<QuadraticShiftInvertOp> eigs(op, want, ncv);
    eigs.init();
    eigs.compute(Spectra::SortRule::LargestMagn, opt.maxIterations, opt.tolerance);
    if (eigs.info() != Spectra::CompInfo::Successful)
      throw Error("the Arnoldi iteration did not converge for " + std::to_string(opt.nroots) + " roots in " +
                  std::to_string(opt.maxIterations) + " restarts; try another shift or fewer roots");
    const Eigen::VectorXcd nu = eigs.eigenvalues();
    const Eigen::MatrixXcd W = eigs.eigenvectors();
    for (Index j = 0; j < nu.size(); ++j) {
      if (std::abs(nu(j)) == 0) continue;
      // T's eigenvalue nu = 1/(s - sigma) with vector z; or conj(T)'s, nu = 1/(s' -
      // conj sigma) for the lower root s' whose conjugate s = sigma + 1/conj(nu) has
      // the vector conj(z). The residual of the quadratic tells which (the vector
      // test [z; -/+ i z] is ambiguous when Ritz vectors of close roots mix).
      const Eigen::VectorXcd z = W.col(j).head(n);
      auto candidate = [&](std::complex<double> s, Eigen::VectorXcd q, double& res) {
        Index k = 0;
        q.cwiseAbs().maxCoeff(&k);
        q /= q(k);
        const Eigen::VectorXcd rv = s * s * (Mc * q) + s * (Cc * q) + Kc * q;
        res = rv.norm() / ((std::norm(s) * nm + std::abs(s) * nc + nk) * q.norm());
        return Root{s, q};
      };
      if (z.cwiseAbs().maxCoeff() == 0) continue;
      double resA = 0, resB = 1e300;
      Root root = candidate(op.shift() + 1.0 / nu(j), z, resA);
      if (op.complexShift()) {
        const Root b = candidate(op.shift() + 1.0 / std::conj(nu(j)), z.conjugate(), resB);
        if (resB < resA) root = b, resA = resB;
      }
      const std::complex<double> s = root.s;
      const Eigen::VectorXcd& q = root.q;
      if (s.imag() < -1e-12 * std::abs(s)) continue;
      r.maxResidual = std::max(r.maxResidual, resA);
      // The same root twice (T's copy not told from conj(T)'s when the Ritz
      // vectors of a close pair mix): keep one. A double root with two
      // independent vectors stays.
      const bool dup = std::any_of(roots.begin(), roots.end(), [&](const Root& o) {
        return std::abs(o.s - s) <= 1e-9 * std::abs(s) && (o.q - q).cwiseAbs().maxCoeff() < 1e-6;
      });
      if (!dup) roots.push_back({s, q});
    }
    if (Index(roots.size()) >= opt.nroots || want >= N - 2) break;
  }
  // A real root (Im s = 0) has no conjugate partner: more than nroots may be left.
  std::stable_sort(roots.begin(), roots.end(), [&](const Root& a, const Root& b) {
    return std::abs(a.s - opt.shift) < std::abs(b.s - opt.shift);
  });
  if (roots.size() > size_t(opt.nroots)) roots.resize(size_t(opt.nroots));
  if (r.maxResidual > 1e-8)
    throw Error("a root's residual |P(s) q| is " + num(r.maxResidual) + " relative: the Arnoldi result is not accurate (" +
                opt.massName + " may be singular)");
  std::stable_sort(roots.begin(), roots.end(), [](const Root& a, const Root& b) {
    const double fa = std::fabs(a.s.imag()), fb = std::fabs(b.s.imag());
    if (std::fabs(fa - fb) > 1e-12 * std::max(fa, fb)) return fa < fb;
    return a.s.real() < b.s.real();
  });
  r.s.resize(Index(roots.size()));
  r.q.resize(n, Index(roots.size()));
  for (size_t k = 0; k < roots.size(); ++k) {
    r.s(Index(k)) = roots[k].s;
    r.q.col(Index(k)) = roots[k].q;
  }
  r.operations = op.count;
  return r;
}

BucklingResult bucklingSparse(const SpMat& K, const SpMat& Kg, int nwant, const std::string& kName, const std::string& gName) {
  checkPair(K, Kg, kName, gName);
  checkSymmetric(K, kName);
  checkSymmetric(Kg, gName);
  const Index n = K.rows();
  if (nwant < 1) throw Error("the number of load factors must be at least 1");
  if (nwant >= n) throw Error("asked for " + std::to_string(nwant) + " load factors of a " + std::to_string(n) +
                              "-freedom model: the sparse solver finds at most n-1 (use method=dense)");
  detail::CholmodFactor f;
  if (!f.factor(K, detail::CholmodFactor::Kind::LLt))
    throw Error(kName + " is not positive definite (the Cholesky factorization fails at freedom " +
                std::to_string(f.failedColumn() + 1) + "); buckling needs a supported structure");
  // -Kg phi = mu K phi with the K inner product: the operator K^-1 (-Kg) is the
  // shift-invert operator of the buckling problem at zero load, whose largest
  // eigenvalues mu = 1/lambda are the lowest load factors and converge first.
  NegatedOp op(Kg);
  StiffnessInverseOp bop(K, f);
  const Index ncv = std::min<Index>(n, std::max<Index>(2 * nwant + 1, nwant + 20));
  Spectra::SymGEigsSolver<NegatedOp, StiffnessInverseOp, Spectra::GEigsMode::RegularInverse> eigs(op, bop, nwant, ncv);
  eigs.init();
  eigs.compute(Spectra::SortRule::LargestAlge, 2000, 1e-12, Spectra::SortRule::LargestAlge);
  if (eigs.info() != Spectra::CompInfo::Successful)
    throw Error("the Lanczos iteration did not converge for " + std::to_string(nwant) + " load factors");
  const VectorXd mu = eigs.eigenvalues();
  const MatrixXd V = eigs.eigenvectors();
  BucklingResult r;
  std::vector<Index> pos;
  for (Index j = 0; j < mu.size(); ++j)
    if (mu(j) > 1e-14 * mu.cwiseAbs().maxCoeff()) pos.push_back(j);
  r.lambda.resize(Index(pos.size()));
  r.phi.resize(n, Index(pos.size()));
  for (size_t k = 0; k < pos.size(); ++k) {
    const VectorXd v = V.col(pos[k]);
    const VectorXd Kv = K * v;
    const double kk = v.dot(Kv);
    // The Rayleigh quotient: the load factor to the square of the vector's error.
    r.lambda(Index(k)) = kk / v.dot(-(Kg * v));
    r.phi.col(Index(k)) = v / std::sqrt(kk);
  }
  return r;
}

MatrixXd project(const SpMat& A, const MatrixXd& phi) { return phi.transpose() * (A * phi); }
MatrixXd project(const MatrixXd& A, const MatrixXd& phi) { return phi.transpose() * A * phi; }

}  // namespace flaps::structures
