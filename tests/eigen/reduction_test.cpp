// Guyan reduction against an independent static condensation, Craig-Bampton
// convergence to the full model's frequencies.
#include <gtest/gtest.h>

#include <cmath>

#include "flaps/core/error.h"
#include "flaps/structures/frame.h"
#include "flaps/structures/reduction.h"

namespace fs = flaps::structures;
using Eigen::Index;
using Eigen::MatrixXd;

namespace {

fs::FrameModel wing() { return fs::gridFrame(9, 4, 10.0, 7.0, fs::BeamSection{}, 0.4, true); }

std::vector<Index> freedomsOf(const fs::FrameModel& f, int dof) {
  std::vector<Index> out;
  for (size_t r = 0; r < f.freedoms.freedoms.size(); ++r)
    if (f.freedoms.freedoms[r].dof == dof) out.push_back(Index(r));
  return out;
}

}  // namespace

TEST(Reduction, GuyanIsTheExactStaticCondensation) {
  const auto f = wing();
  const auto kept = freedomsOf(f, 3);  // the vertical translations
  const auto g = fs::guyan(f.K, f.M, kept);
  ASSERT_EQ(g.K.rows(), Index(kept.size()));
  // Independent: dense partitions, Krr - Kre Kee^-1 Ker (eq. 3.4) by Eigen's LDLT.
  const MatrixXd K(f.K), M(f.M);
  std::vector<Index> other;
  for (Index i = 0; i < K.rows(); ++i)
    if (std::find(kept.begin(), kept.end(), i) == kept.end()) other.push_back(i);
  auto part = [](const MatrixXd& A, const std::vector<Index>& r, const std::vector<Index>& c) {
    MatrixXd out(Index(r.size()), Index(c.size()));
    for (size_t i = 0; i < r.size(); ++i)
      for (size_t j = 0; j < c.size(); ++j) out(Index(i), Index(j)) = A(r[i], c[j]);
    return out;
  };
  const MatrixXd Krr = part(K, kept, kept), Kre = part(K, kept, other), Kee = part(K, other, other);
  const MatrixXd X = Kee.ldlt().solve(Kre.transpose());
  const MatrixXd Kc = Krr - Kre * X;
  EXPECT_LT((g.K - Kc).cwiseAbs().maxCoeff(), 1e-9 * Kc.cwiseAbs().maxCoeff());
  // Eq. 3.7's mass: Mrr - (Mre X + X' Mer) + X' Mee X.
  const MatrixXd Mrr = part(M, kept, kept), Mre = part(M, kept, other), Mee = part(M, other, other);
  const MatrixXd Mc = Mrr - Mre * X - (Mre * X).transpose() + X.transpose() * Mee * X;
  EXPECT_LT((g.M - Mc).cwiseAbs().maxCoeff(), 1e-9 * Mc.cwiseAbs().maxCoeff());
  // Static response to loads on the retained freedoms is exact.
  Eigen::VectorXd fr = Eigen::VectorXd::LinSpaced(Index(kept.size()), 1.0, 3.0);
  Eigen::VectorXd full = Eigen::VectorXd::Zero(K.rows());
  for (size_t i = 0; i < kept.size(); ++i) full(kept[i]) = fr(Index(i));
  const Eigen::VectorXd x = K.ldlt().solve(full);
  const Eigen::VectorXd xr = g.K.ldlt().solve(fr);
  EXPECT_LT((g.T * xr - x).cwiseAbs().maxCoeff(), 1e-9 * x.cwiseAbs().maxCoeff());
}

TEST(Reduction, CraigBamptonConvergesToTheFullModel) {
  const auto f = wing();
  // Boundary: every freedom of the four nodes at x = 40 (mid span).
  std::vector<Index> boundary;
  for (size_t r = 0; r < f.freedoms.freedoms.size(); ++r)
    if (f.freedoms.freedoms[r].node / 1000 == 5) boundary.push_back(Index(r));
  ASSERT_EQ(boundary.size(), 24u);
  fs::VibrationOptions o;
  o.nmodes = 6;
  const auto full = fs::vibrationDense(MatrixXd(f.K), MatrixXd(f.M), o);
  const Index ni = f.K.rows() - Index(boundary.size());
  double previous = 1e300;
  for (int nk : {0, 4, 10, 20, 40, 80, int(ni)}) {
    const auto cb = fs::craigBampton(f.K, f.M, boundary, nk);
    ASSERT_EQ(cb.K.rows(), nk + 24);
    // No stiffness coupling between modal and boundary coordinates; the modal block is Lambda.
    const double ks = cb.K.cwiseAbs().maxCoeff();
    if (nk > 0) {
      EXPECT_LT(cb.K.bottomLeftCorner(24, nk).cwiseAbs().maxCoeff(), 1e-9 * ks) << nk;
      MatrixXd lam = cb.interiorLambda.asDiagonal();
      EXPECT_LT((cb.K.topLeftCorner(nk, nk) - lam).cwiseAbs().maxCoeff(), 1e-9 * ks) << nk;
    }
    const auto red = fs::vibrationDense(cb.K, cb.M, o);
    double err = 0;
    for (int j = 0; j < 6; ++j) {
      // Rayleigh-Ritz: never below the full model's.
      EXPECT_GE(red.lambda(j), full.lambda(j) * (1 - 1e-10)) << nk << " mode " << j;
      err = std::max(err, red.lambda(j) / full.lambda(j) - 1);
    }
    EXPECT_LE(err, previous * (1 + 1e-9) + 1e-12) << nk;
    previous = err;
    if (nk == ni) {
      EXPECT_LT(err, 1e-9);
    }
    if (nk == 20) {
      EXPECT_LT(err, 1e-2);
    }
  }
}

TEST(Reduction, BadRetainedSets) {
  const auto f = wing();
  EXPECT_THROW(fs::guyan(f.K, f.M, {}), flaps::Error);
  EXPECT_THROW(fs::guyan(f.K, f.M, {0, 0}), flaps::Error);
  EXPECT_THROW(fs::guyan(f.K, f.M, {Index(f.K.rows())}), flaps::Error);
  // A free model condensed to one freedom: the eliminated part is a mechanism.
  const auto free = fs::gridFrame(4, 2, 10.0, 7.0, fs::BeamSection{}, 0.0, false);
  try {
    fs::guyan(free.K, free.M, {0}, "stiffness 'K'");
    FAIL();
  } catch (const flaps::Error& e) {
    EXPECT_NE(std::string(e.what()).find("stiffness 'K' restricted to the eliminated freedoms is singular"), std::string::npos)
        << e.what();
  }
}

TEST(Reduction, BranchModesHaveNoStiffnessCouplingAndConverge) {
  const auto f = wing();
  // The branch: the outboard part of the wing (span stations 7-9, beyond the interface at 6).
  std::vector<Index> branch;
  for (size_t r = 0; r < f.freedoms.freedoms.size(); ++r)
    if (f.freedoms.freedoms[r].node / 1000 >= 7) branch.push_back(Index(r));
  const Index nb = Index(branch.size()), nA = f.K.rows() - nb;
  fs::VibrationOptions o;
  o.nmodes = 6;
  const auto full = fs::vibrationDense(MatrixXd(f.K), MatrixXd(f.M), o);
  double previous = 1e300;
  for (int k : {2, 6, 12, int(nb)}) {
    const auto b = fs::branchModes(f.K, f.M, branch, int(nA), k);
    ASSERT_EQ(b.K.rows(), nA + k);
    // The branch-mode property: K^ diagonal, its last k entries the clamped branch eigenvalues.
    const double ks = b.K.cwiseAbs().maxCoeff();
    MatrixXd off = b.K;
    off.diagonal().setZero();
    EXPECT_LT(off.cwiseAbs().maxCoeff(), 1e-9 * ks) << k;
    for (int j = 0; j < k; ++j) EXPECT_NEAR(b.K(nA + j, nA + j) / b.interiorLambda(j), 1.0, 1e-9) << k;
    // Mass: identity blocks, coupled only between the two sets.
    EXPECT_LT((b.M.topLeftCorner(nA, nA) - MatrixXd::Identity(nA, nA)).cwiseAbs().maxCoeff(), 1e-9) << k;
    EXPECT_LT((b.M.bottomRightCorner(k, k) - MatrixXd::Identity(k, k)).cwiseAbs().maxCoeff(), 1e-9) << k;
    // The branch's clamped modes move the branch only.
    for (int j = 0; j < k; ++j)
      for (Index i = 0; i < f.K.rows(); ++i)
        if (std::find(branch.begin(), branch.end(), i) == branch.end()) {
          EXPECT_EQ(b.T(i, nA + j), 0.0);
        }
    const auto red = fs::vibrationDense(b.K, b.M, o);
    double err = 0;
    for (int j = 0; j < 6; ++j) {
      EXPECT_GE(red.lambda(j), full.lambda(j) * (1 - 1e-10)) << k;
      err = std::max(err, red.lambda(j) / full.lambda(j) - 1);
    }
    EXPECT_LE(err, previous * (1 + 1e-9) + 1e-12) << k;
    previous = err;
    if (k == nb) {
      EXPECT_LT(err, 1e-9);
    }
  }
  // Fewer root modes: still upper bounds of the full model's frequencies.
  const auto b = fs::branchModes(f.K, f.M, branch, 10, 6);
  EXPECT_EQ(b.K.rows(), 16);
  const auto red = fs::vibrationDense(b.K, b.M, o);
  for (int j = 0; j < 6; ++j) EXPECT_GE(red.lambda(j), full.lambda(j) * (1 - 1e-10)) << j;
  EXPECT_LT(red.lambda(0) / full.lambda(0) - 1, 1e-3);
  EXPECT_THROW(fs::branchModes(f.K, f.M, branch, 0, 6), flaps::Error);
}
