// Roger's rational-function approximation: exact recovery, least-squares optimality,
// analytic derivative, errors and save/restore.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "flaps/core/error.h"
#include "flaps/parameterizations/rfa.h"

using namespace flaps::parameterizations;
using Eigen::MatrixXcd;
using Eigen::MatrixXd;

namespace {
// Q(p) of eq. E.2 written out directly.
MatrixXcd roger(const std::vector<MatrixXd>& R, const std::vector<double>& beta, cplx p) {
  MatrixXcd q = R[0].cast<cplx>() + p * R[1].cast<cplx>() + p * p * R[2].cast<cplx>();
  for (size_t i = 0; i < beta.size(); ++i) q += p / (p + beta[i]) * R[3 + i].cast<cplx>();
  return q;
}
std::vector<cplx> frequencies() {
  std::vector<cplx> p;
  for (double k : {0.0, 0.02, 0.05, 0.1, 0.2, 0.35, 0.5, 0.8, 1.2}) p.emplace_back(0.0, k);
  p.emplace_back(-0.05, 0.3);  // rfr present for a few matrices
  p.emplace_back(0.1, 0.6);
  return p;
}
}  // namespace

TEST(Rfa, RecoversAKnownRationalFunction) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<double> beta{0.15, 0.6, 1.4};
  std::vector<MatrixXd> R(6);
  for (auto& m : R) m = MatrixXd::NullaryExpr(3, 4, [&] { return U(rng); });
  auto p = frequencies();
  std::vector<MatrixXcd> Q;
  for (auto z : p) Q.push_back(roger(R, beta, z));
  RationalApprox a = RationalApprox::fit(p, Q, beta);
  ASSERT_EQ(a.coefficients().size(), 6u);
  for (int j = 0; j < 6; ++j) EXPECT_LT((a.coefficients()[j] - R[j]).norm(), 1e-9) << j;
  EXPECT_LT(a.rmsError(), 1e-12);
  EXPECT_LT(a.maxError(), 1e-12);
  // Between and beyond the data as well.
  for (cplx z : {cplx(0, 0.07), cplx(0.02, 0.9), cplx(0, 2.0)})
    EXPECT_LT((a.value(z) - roger(R, beta, z)).norm(), 1e-9);
}

TEST(Rfa, DerivativeIsAnalytic) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<double> beta{0.3, 0.9};
  std::vector<MatrixXd> R(5);
  for (auto& m : R) m = MatrixXd::NullaryExpr(2, 2, [&] { return U(rng); });
  auto p = frequencies();
  std::vector<MatrixXcd> Q;
  for (auto z : p) Q.push_back(roger(R, beta, z));
  RationalApprox a = RationalApprox::fit(p, Q, beta);
  const double h = 1e-6;
  for (cplx z : {cplx(0, 0.25), cplx(-0.1, 0.7), cplx(0.3, 0.05)}) {
    MatrixXcd d = a.derivative(z);
    MatrixXcd fdRe = (a.value(z + h) - a.value(z - h)) / (2 * h);
    MatrixXcd fdIm = (a.value(z + cplx(0, h)) - a.value(z - cplx(0, h))) / cplx(0, 2 * h);
    EXPECT_LT((d - fdRe).norm(), 1e-7 * (1 + d.norm()));
    EXPECT_LT((d - fdIm).norm(), 1e-7 * (1 + d.norm()));
    EXPECT_LT((a.evaluate(z).deriv.at("p") - d).norm(), 0.0 + 1e-15);
  }
}

TEST(Rfa, FitOfOtherDataIsLeastSquares) {
  // Data not of Roger's form (a delay-like factor): the fit cannot be exact, but its
  // residual must be orthogonal to every basis function (normal equations of E.4).
  std::vector<double> beta{0.2, 0.7};
  auto p = frequencies();
  std::vector<MatrixXcd> Q;
  for (auto z : p) {
    MatrixXcd q(2, 2);
    q << std::exp(-z) * 2.0, 1.0 / (z + 0.45), z * z * z, cplx(1, 0) + std::sqrt(z + 1.0);
    Q.push_back(q);
  }
  RationalApprox a = RationalApprox::fit(p, Q, beta);
  EXPECT_GT(a.rmsError(), 1e-6);
  double num = 0, den = 0, mx = 0;
  for (size_t k = 0; k < p.size(); ++k) {
    double e = (a.value(p[k]) - Q[k]).norm();
    num += e * e;
    den += Q[k].squaredNorm();
    mx = std::max(mx, e / Q[k].norm());
  }
  EXPECT_NEAR(a.rmsError(), std::sqrt(num / den), 1e-14);
  EXPECT_NEAR(a.maxError(), mx, 1e-14);
  for (int i = 0; i < 4; ++i) {
    std::vector<cplx> basis(5);
    for (int j = 0; j < 5; ++j) {
      double s = 0, scale = 0;
      for (size_t k = 0; k < p.size(); ++k) {
        cplx z = p[k];
        cplx b = j == 0 ? cplx(1) : j == 1 ? z : j == 2 ? z * z : z / (z + beta[j - 3]);
        cplx r = a.value(z)(i) - Q[k](i);
        s += (std::conj(b) * r).real();
        scale += std::abs(b) * std::abs(Q[k](i));
      }
      EXPECT_LT(std::fabs(s), 1e-11 * scale) << "element " << i << " basis " << j;
    }
  }
}

TEST(Rfa, BadInputIsAnError) {
  auto p = frequencies();
  std::vector<MatrixXcd> Q(p.size(), MatrixXcd::Identity(2, 2));
  EXPECT_THROW(RationalApprox::fit({p[1], p[2]}, {Q[1], Q[2]}, {0.1, 0.2}), flaps::Error);
  EXPECT_THROW(RationalApprox::fit(p, Q, {0.1, 0.1}), flaps::Error);
  EXPECT_THROW(RationalApprox::fit(p, Q, {-0.1}), flaps::Error);
  EXPECT_THROW(RationalApprox::fit({p[1]}, {Q[1], Q[2]}, {}), flaps::Error);
  auto Q2 = Q;
  Q2[3] = MatrixXcd::Zero(3, 2);
  EXPECT_THROW(RationalApprox::fit(p, Q2, {0.3}), flaps::Error);
  // all p zero: R1, R2 undetermined
  std::vector<cplx> zeros(4, cplx(0));
  EXPECT_THROW(RationalApprox::fit(zeros, {Q[0], Q[0], Q[0], Q[0]}, {}), flaps::Error);
}

TEST(Rfa, SaveRestoreIsBitExact) {
  std::vector<double> beta{0.2, 0.7};
  auto p = frequencies();
  std::vector<MatrixXcd> Q;
  for (auto z : p) Q.push_back(MatrixXcd::Constant(2, 3, std::exp(-z) + z / (z + 0.4)));
  RationalApprox a = RationalApprox::fit(p, Q, beta);
  flaps::xdr::Writer w;
  a.write(w);
  flaps::xdr::Reader r(w.bytes(), "test");
  RationalApprox b = RationalApprox::read(r);
  EXPECT_TRUE(r.atEnd());
  flaps::xdr::Writer w2;
  b.write(w2);
  EXPECT_EQ(w.bytes(), w2.bytes());
  EXPECT_EQ(a.rmsError(), b.rmsError());
  cplx z(0.01, 0.33);
  EXPECT_EQ((a.value(z) - b.value(z)).cwiseAbs().maxCoeff(), 0.0);
  auto bytes = w.bytes();
  flaps::xdr::Reader cut(bytes.data(), bytes.size() - 5, "cut");
  EXPECT_THROW(RationalApprox::read(cut), flaps::Error);
}
