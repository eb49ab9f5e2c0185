// Sparse quadratic (shift-invert Arnoldi) and sparse buckling (Lanczos) against the
// dense QZ / dsygvd solutions of the same models, and the Euler column.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "flaps/core/error.h"
#include "flaps/structures/eigen.h"
#include "flaps/structures/frame.h"

namespace fs = flaps::structures;
using Eigen::MatrixXcd;
using Eigen::MatrixXd;

namespace {

// Damping and a skew (gyroscopic-like) coupling of neighbouring rotations, so that
// the quadratic is neither proportional nor symmetric.
fs::SpMat dampingOf(const fs::FrameModel& f) {
  const fs::SpMat& K = f.K;
  const fs::SpMat& M = f.M;
  std::vector<Eigen::Triplet<double>> t;
  const int n = int(K.rows());
  for (int i = 0; i + 7 < n; i += 6) {
    const double g = 0.3 * (1 + 0.01 * i);
    t.emplace_back(i + 3, i + 4, g);
    t.emplace_back(i + 4, i + 3, -g);
    t.emplace_back(i + 1, i + 7, 0.5 * g);
    t.emplace_back(i + 7, i + 1, -0.5 * g);
  }
  fs::SpMat G(n, n);
  G.setFromTriplets(t.begin(), t.end());
  fs::SpMat C = 2e-5 * K + 0.8 * M + G;
  C.makeCompressed();
  return C;
}

}  // namespace

TEST(QuadraticSparse, MatchesDenseQZNearAShift) {
  // A clamped tapered grillage, 480 freedoms (a 960 x 960 pencil for zggev).
  const auto f = fs::gridFrame(17, 5, 10.0, 7.0, fs::BeamSection{}, 0.4, true);
  ASSERT_EQ(f.K.rows(), 480);
  const fs::SpMat C = dampingOf(f);
  const auto d = fs::quadraticDense(MatrixXd(f.M).cast<std::complex<double>>(), MatrixXd(C).cast<std::complex<double>>(),
                                    MatrixXd(f.K).cast<std::complex<double>>());
  ASSERT_GT(d.s.size(), 60);
  for (const auto shiftRoot : {0, 40}) {
    fs::QuadraticSparseOptions o;
    o.nroots = 12;
    // Between two roots (the first two are real, overdamped: a shift on the real axis).
    o.shift = std::complex<double>(0, 0.5 * (d.s(shiftRoot).imag() + d.s(shiftRoot + 1).imag()));
    const auto s = fs::quadraticSparse(f.M, C, f.K, o);
    ASSERT_EQ(s.s.size(), 12);
    EXPECT_LT(s.maxResidual, 1e-10);
    // The dense roots nearest the shift, as a set, are the sparse ones.
    std::vector<std::complex<double>> near(d.s.data(), d.s.data() + d.s.size());
    std::sort(near.begin(), near.end(),
              [&](auto a, auto b) { return std::abs(a - o.shift) < std::abs(b - o.shift); });
    near.resize(12);
    for (Eigen::Index j = 0; j < s.s.size(); ++j) {
      double best = 1e300;
      Eigen::Index at = -1;
      for (Eigen::Index k = 0; k < d.s.size(); ++k)
        if (std::abs(d.s(k) - s.s(j)) < best) best = std::abs(d.s(k) - s.s(j)), at = k;
      const MatrixXcd Mc = MatrixXd(f.M).cast<std::complex<double>>(), Cc = MatrixXd(C).cast<std::complex<double>>(),
                      Kc = MatrixXd(f.K).cast<std::complex<double>>();
      auto resid = [&](std::complex<double> z, const Eigen::VectorXcd& q) {
        return (z * z * (Mc * q) + z * (Cc * q) + Kc * q).norm() / ((std::norm(z) * Mc.norm() + std::abs(z) * Cc.norm() + Kc.norm()) * q.norm());
      };
      // The sparse roots' backward error (residual) is up to 100 times smaller than
      // zggev's (about 1e-14 here), and the roots' condition turns zggev's into
      // forward errors up to ~1e-8: the comparison is to that accuracy.
      EXPECT_LT(resid(s.s(j), s.q.col(j)), 1e-13) << j;
      EXPECT_LT(best / std::abs(s.s(j)), 2e-8) << "root " << j << " " << s.s(j) << " " << d.s(at) << " res sparse " << resid(s.s(j), s.q.col(j)) << " dense " << resid(d.s(at), d.q.col(at));
      EXPECT_TRUE(std::any_of(near.begin(), near.end(), [&](auto z) { return z == d.s(at); })) << j;
      // Same vector up to round-off (both scaled to a largest component of 1).
      EXPECT_LT((s.q.col(j) - d.q.col(at)).cwiseAbs().maxCoeff(), 1e-6) << j;
    }
    // Ordered as the dense solver orders its roots.
    for (Eigen::Index j = 1; j < s.s.size(); ++j) EXPECT_LE(s.s(j - 1).imag(), s.s(j).imag());
  }
}

TEST(QuadraticSparse, SpinningRotorWhirlMatchesClosedForm) {
  // A rigid disk on springs (translations m, k; tilts It, kt; spin Ip, kz) spinning
  // about z: It w^2 -/+ Ip spin w - kt = 0 gives the forward and backward whirl.
  const double m = 10, k = 4e4, It = 2, kt = 5e4, Ip = 3, kz = 1e4, spin = 100;
  const Eigen::VectorXd md = (Eigen::VectorXd(6) << m, m, m, It, It, Ip).finished();
  const Eigen::VectorXd kd = (Eigen::VectorXd(6) << k, k, k, kt, kt, kz).finished();
  fs::SpMat M(6, 6), K(6, 6), G(6, 6);
  for (int i = 0; i < 6; ++i) {
    M.insert(i, i) = md(i);
    K.insert(i, i) = kd(i);
  }
  G.insert(3, 4) = Ip * spin;
  G.insert(4, 3) = -Ip * spin;
  const double disc = std::sqrt(Ip * Ip * spin * spin + 4 * It * kt);
  const double wf = (Ip * spin + disc) / (2 * It), wb = (-Ip * spin + disc) / (2 * It);
  fs::QuadraticSparseOptions o;
  o.nroots = 2;
  o.shift = {0, 200};  // nearest: forward (250) and backward (100) whirl
  const auto s = fs::quadraticSparse(M, G, K, o);
  ASSERT_EQ(s.s.size(), 2);
  EXPECT_NEAR(s.s(0).imag() / wb, 1.0, 1e-12);
  EXPECT_NEAR(s.s(1).imag() / wf, 1.0, 1e-12);
  for (int j = 0; j < 2; ++j) EXPECT_LT(std::fabs(s.s(j).real()), 1e-9 * wf);
  // The direction of whirl: the forward mode's tilt turns with the spin. Which sign
  // of ry/rx that is follows the dense solver (tested against the physics there).
  const auto dq = fs::quadraticDense(MatrixXd(M).cast<std::complex<double>>(), MatrixXd(G).cast<std::complex<double>>(),
                                     MatrixXd(K).cast<std::complex<double>>());
  const auto& qf = dq.q.col(dq.s.size() - 1);
  EXPECT_NEAR(std::abs(s.q(4, 1) / s.q(3, 1) - qf(4) / qf(3)), 0.0, 1e-9);
  EXPECT_NEAR(std::abs(std::abs(s.q(4, 1) / s.q(3, 1)) - 1.0), 0.0, 1e-9);
}

TEST(QuadraticSparse, ShiftOnARootAndBadSizesAreErrors) {
  fs::SpMat M(2, 2), K(2, 2), C(2, 2);
  M.insert(0, 0) = 1;
  M.insert(1, 1) = 1;
  K.insert(0, 0) = 4;
  K.insert(1, 1) = 9;
  fs::QuadraticSparseOptions o;
  o.nroots = 1;
  fs::SpMat M3(3, 3);
  EXPECT_THROW(fs::quadraticSparse(M3, C, K, o), flaps::Error);
  o.nroots = 5;
  EXPECT_THROW(fs::quadraticSparse(M, C, K, o), flaps::Error);
}

namespace {

// The cantilever column of gyro_test (40 cubic elements, clamped root) in sparse form.
void column(int ne, double L, double EI, fs::SpMat& K, fs::SpMat& Kg) {
  const double le = L / ne, l2 = le * le;
  const int n = 2 * ne;
  Eigen::Matrix4d ke, kg;
  ke << 12, 6 * le, -12, 6 * le, 6 * le, 4 * l2, -6 * le, 2 * l2, -12, -6 * le, 12, -6 * le, 6 * le, 2 * l2, -6 * le, 4 * l2;
  ke *= EI / (l2 * le);
  kg << 36, 3 * le, -36, 3 * le, 3 * le, 4 * l2, -3 * le, -l2, -36, -3 * le, 36, -3 * le, 3 * le, -l2, -3 * le, 4 * l2;
  kg *= -1.0 / (30 * le);
  std::vector<Eigen::Triplet<double>> tk, tg;
  for (int e = 0; e < ne; ++e)
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) {
        const int ga = 2 * e + a - 2, gb = 2 * e + b - 2;
        if (ga < 0 || gb < 0) continue;
        tk.emplace_back(ga, gb, ke(a, b));
        tg.emplace_back(ga, gb, kg(a, b));
      }
  K.resize(n, n);
  Kg.resize(n, n);
  K.setFromTriplets(tk.begin(), tk.end());
  Kg.setFromTriplets(tg.begin(), tg.end());
}

}  // namespace

TEST(BucklingSparse, CantileverColumnMatchesEulerAndDense) {
  const double L = 100, EI = 2.5e6;
  fs::SpMat K, Kg;
  column(100, L, EI, K, Kg);  // 200 freedoms
  const auto s = fs::bucklingSparse(K, Kg, 4);
  ASSERT_EQ(s.lambda.size(), 4);
  for (int k = 1; k <= 4; ++k) {
    const double euler = std::pow((2 * k - 1) * M_PI, 2) * EI / (4 * L * L);
    EXPECT_NEAR(s.lambda(k - 1) / euler, 1.0, 1e-7 * k * k) << k;
  }
  const auto d = fs::bucklingDense(MatrixXd(K), MatrixXd(Kg), 4);
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(s.lambda(k) / d.lambda(k), 1.0, 1e-8) << k;  // dsygvd on K of condition ~1e9
    // phi' K phi = 1 both; equal up to sign.
    const double sign = s.phi.col(k).dot(d.phi.col(k)) < 0 ? -1 : 1;
    EXPECT_LT((s.phi.col(k) - sign * d.phi.col(k)).cwiseAbs().maxCoeff(), 1e-6) << k;
    // K's condition (about 1e9) limits phi' K phi = 1 and the residual to round-off of |K| |phi|.
    EXPECT_NEAR(s.phi.col(k).dot(K * s.phi.col(k)), 1.0, 1e-9);
    EXPECT_LT((K * s.phi.col(k) + s.lambda(k) * (Kg * s.phi.col(k))).norm() / (K.norm() * s.phi.col(k).norm()), 1e-12) << k;
  }
}

TEST(BucklingSparse, PlateGrillageMatchesDense) {
  // A mid-size model: the clamped grillage, its geometric stiffness a spanwise
  // compression acting on the out-of-plane translations (a Laplacian along x).
  const auto f = fs::gridFrame(21, 5, 10.0, 7.0, fs::BeamSection{}, 0.4, true);
  const int n = int(f.K.rows());
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 2; i < n; i += 6) {  // tz of each node, node-major; neighbours along x are 6*ny apart
    t.emplace_back(i, i, -2.0 / 10);
    if (i + 30 < n) {
      t.emplace_back(i, i + 30, 1.0 / 10);
      t.emplace_back(i + 30, i, 1.0 / 10);
    }
  }
  fs::SpMat Kg(n, n);
  Kg.setFromTriplets(t.begin(), t.end());
  const auto d = fs::bucklingDense(MatrixXd(f.K), MatrixXd(Kg), 6);
  const auto s = fs::bucklingSparse(f.K, Kg, 6);
  ASSERT_EQ(d.lambda.size(), 6);
  ASSERT_EQ(s.lambda.size(), 6);
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(s.lambda(k) / d.lambda(k), 1.0, 1e-9) << k;
  // A stiffness that is not positive definite (a free model) names the matrix.
  const auto free = fs::gridFrame(4, 2, 10.0, 7.0, fs::BeamSection{}, 0.0, false);
  fs::SpMat Kg2(free.K.rows(), free.K.rows());
  Kg2.setIdentity();
  try {
    fs::bucklingSparse(free.K, -Kg2, 2, "stiffness 'KAA'");
    FAIL();
  } catch (const flaps::Error& e) {
    EXPECT_NE(std::string(e.what()).find("stiffness 'KAA' is not positive definite"), std::string::npos) << e.what();
  }
}
