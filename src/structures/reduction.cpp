// Guyan and Craig-Bampton reduction: see reduction.h.
#include "flaps/structures/reduction.h"

#include <algorithm>

#include "flaps/core/error.h"
#include "structures/cholmod_factor.h"

namespace flaps::structures {

using Eigen::Index;
using Eigen::MatrixXd;

namespace {

struct Partition {
  std::vector<Index> kept, other;  // kept in the caller's order; other ascending
};

Partition partition(Index n, const std::vector<Index>& kept, const char* what) {
  Partition p;
  std::vector<char> mark(size_t(n), 0);
  for (Index k : kept) {
    if (k < 0 || k >= n) throw Error(std::string(what) + " freedom " + std::to_string(k + 1) + " is outside the model's " + std::to_string(n));
    if (mark[size_t(k)]) throw Error(std::string(what) + " freedom " + std::to_string(k + 1) + " is listed twice");
    mark[size_t(k)] = 1;
  }
  if (kept.empty()) throw Error(std::string("no ") + what + " freedoms given");
  p.kept = kept;
  for (Index i = 0; i < n; ++i)
    if (!mark[size_t(i)]) p.other.push_back(i);
  return p;
}

// Selection matrix S (n x k): S(idx[j], j) = 1, so S' A S picks a partition.
SpMat selector(Index n, const std::vector<Index>& idx) {
  std::vector<Eigen::Triplet<double>> t;
  for (size_t j = 0; j < idx.size(); ++j) t.emplace_back(idx[j], Index(j), 1.0);
  SpMat S(n, Index(idx.size()));
  S.setFromTriplets(t.begin(), t.end());
  return S;
}

// The constraint (static) modes X = -Kee^-1 Ker, one column per kept freedom.
MatrixXd staticModes(const SpMat& K, const SpMat& Se, const SpMat& Sr, const std::string& stifName, const char* what) {
  const SpMat Kee = Se.transpose() * K * Se;
  const SpMat Ker = Se.transpose() * K * Sr;
  detail::CholmodFactor f;
  if (!f.factor(Kee, detail::CholmodFactor::Kind::LLt))
    throw Error(stifName + " restricted to the " + what + " freedoms is singular or indefinite (at its freedom " +
                std::to_string(f.failedColumn() + 1) + "): the kept freedoms do not hold the rest of the model statically");
  const MatrixXd rhs = -MatrixXd(Ker);
  MatrixXd X(rhs.rows(), rhs.cols());
  for (Index j = 0; j < rhs.cols(); ++j) f.solve(rhs.col(j).data(), X.col(j).data());
  return X;
}

void checkModel(const SpMat& K, const SpMat& M, const std::string& kName) {
  if (K.rows() != K.cols() || M.rows() != M.cols() || K.rows() != M.rows())
    throw Error(kName + " and the mass must be square and of one size (" + std::to_string(K.rows()) + " by " +
                std::to_string(K.cols()) + ", " + std::to_string(M.rows()) + " by " + std::to_string(M.cols()) + ")");
}

}  // namespace

Reduction guyan(const SpMat& K, const SpMat& M, const std::vector<Index>& kept, const std::string& stifName) {
  checkModel(K, M, stifName);
  const Index n = K.rows();
  const Partition p = partition(n, kept, "retained");
  Reduction r;
  r.T = MatrixXd::Zero(n, Index(p.kept.size()));
  for (size_t j = 0; j < p.kept.size(); ++j) r.T(p.kept[j], Index(j)) = 1;
  if (!p.other.empty()) {
    const MatrixXd X = staticModes(K, selector(n, p.other), selector(n, p.kept), stifName, "eliminated");
    for (size_t i = 0; i < p.other.size(); ++i) r.T.row(p.other[i]) = X.row(Index(i));
  }
  r.K = project(K, r.T);
  r.M = project(M, r.T);
  // Exactly symmetric (the products are symmetric to round-off only).
  r.K = 0.5 * (r.K + r.K.transpose()).eval();
  r.M = 0.5 * (r.M + r.M.transpose()).eval();
  return r;
}

Reduction craigBampton(const SpMat& K, const SpMat& M, const std::vector<Index>& boundary, int nmodes,
                       const std::string& stifName, const std::string& massName) {
  checkModel(K, M, stifName);
  const Index n = K.rows();
  const Partition p = partition(n, boundary, "boundary");
  const Index ni = Index(p.other.size()), nb = Index(p.kept.size());
  if (nmodes < 0 || nmodes > ni)
    throw Error("Craig-Bampton: " + std::to_string(nmodes) + " interior modes asked for, but there are " + std::to_string(ni) +
                " interior freedoms");
  const SpMat Si = selector(n, p.other), Sb = selector(n, p.kept);
  Reduction r;
  r.T = MatrixXd::Zero(n, nmodes + nb);
  if (nmodes > 0) {
    const SpMat Kii = Si.transpose() * K * Si, Mii = Si.transpose() * M * Si;
    VibrationOptions o;
    o.nmodes = nmodes;
    o.shift = 0;  // the interior is held by the boundary: Kii is definite
    o.stifName = stifName + " (interior)";
    o.massName = massName + " (interior)";
    const VibrationResult v = (nmodes >= ni - 1 || ni <= 200) ? vibrationDense(MatrixXd(Kii), MatrixXd(Mii), o)
                                                               : vibrationSparse(Kii, Mii, o);
    r.interiorLambda = v.lambda;
    for (Index i = 0; i < ni; ++i) r.T.row(p.other[size_t(i)]).head(nmodes) = v.phi.row(i);
  }
  const MatrixXd X = staticModes(K, Si, Sb, stifName, "interior");
  for (Index i = 0; i < ni; ++i) r.T.row(p.other[size_t(i)]).tail(nb) = X.row(i);
  for (Index j = 0; j < nb; ++j) r.T(p.kept[size_t(j)], nmodes + j) = 1;
  r.K = project(K, r.T);
  r.M = project(M, r.T);
  r.K = 0.5 * (r.K + r.K.transpose()).eval();
  r.M = 0.5 * (r.M + r.M.transpose()).eval();
  return r;
}

Reduction branchModes(const SpMat& K, const SpMat& M, const std::vector<Index>& branch, int nroot, int nbranch,
                      const std::string& stifName, const std::string& massName) {
  checkModel(K, M, stifName);
  const Index n = K.rows();
  const Partition p = partition(n, branch, "branch");  // p.kept = branch interior, p.other = root
  if (p.other.empty()) throw Error("branch modes: every freedom is in the branch; the root is empty");
  const Index nA = Index(p.other.size());
  if (nroot < 1 || nroot > nA)
    throw Error("branch modes: " + std::to_string(nroot) + " root modes asked for, but the root has " + std::to_string(nA) + " freedoms");
  // Craig-Bampton of the whole model with the root as boundary: the branch interior
  // becomes its clamped modes, the root stays physical with B's Guyan terms added (H.20, H.21).
  Reduction cb = craigBampton(K, M, p.other, nbranch, stifName, massName);
  const MatrixXd Kaa = cb.K.bottomRightCorner(nA, nA), Maa = cb.M.bottomRightCorner(nA, nA);
  VibrationOptions o;
  o.nmodes = nroot;
  o.stifName = stifName + " (root with the branch Guyan-reduced, A+)";
  o.massName = massName + " (root with the branch Guyan-reduced, A+)";
  // A+ may be free: the dense solver takes its rigid-body modes as they come.
  const VibrationResult root = vibrationDense(Kaa, Maa, o);
  // S maps (root modes, branch modes) to CB's (branch modes, root freedoms), eq. H.28.
  MatrixXd S = MatrixXd::Zero(nbranch + nA, nroot + nbranch);
  S.bottomLeftCorner(nA, nroot) = root.phi;
  S.topRightCorner(nbranch, nbranch) = MatrixXd::Identity(nbranch, nbranch);
  Reduction r;
  r.T = cb.T * S;
  r.K = S.transpose() * cb.K * S;
  r.M = S.transpose() * cb.M * S;
  r.K = 0.5 * (r.K + r.K.transpose()).eval();
  r.M = 0.5 * (r.M + r.M.transpose()).eval();
  r.interiorLambda = cb.interiorLambda;
  r.rootLambda = root.lambda;
  return r;
}

}  // namespace flaps::structures
