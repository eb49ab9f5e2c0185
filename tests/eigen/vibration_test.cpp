// Vibration eigensolutions (dense dsygvd, sparse shift-invert Lanczos) against
// closed forms, against each other, against Sturm counts, and their bad input.
#include <gtest/gtest.h>

#include <cmath>

#include "flaps/core/error.h"
#include "flaps/structures/eigen.h"
#include "flaps/structures/frame.h"
#include "flaps/structures/nodal.h"

namespace fs = flaps::structures;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

// n equal masses m on n springs k, fixed at one end: lambda_j = (2k/m)(1 - cos((2j-1) pi/(2n+1))).
void chain(int n, double k, double m, fs::SpMat& K, fs::SpMat& M) {
  std::vector<Eigen::Triplet<double>> t, tm;
  for (int i = 0; i < n; ++i) {
    t.emplace_back(i, i, i == n - 1 ? k : 2 * k);
    if (i + 1 < n) {
      t.emplace_back(i, i + 1, -k);
      t.emplace_back(i + 1, i, -k);
    }
    tm.emplace_back(i, i, m);
  }
  K.resize(n, n);
  M.resize(n, n);
  K.setFromTriplets(t.begin(), t.end());
  M.setFromTriplets(tm.begin(), tm.end());
}

// 1 - cos x = 2 sin^2(x/2), without the cancellation for small x.
double chainLambda(int n, double k, double m, int j) {
  return 4 * k / m * std::pow(std::sin((2 * j - 1) * M_PI / (2 * (2 * n + 1))), 2);
}

fs::FrameModel smallWing(bool clamp, bool lumped = false) {
  return fs::gridFrame(9, 4, 10.0, 7.0, fs::BeamSection{}, 0.4, clamp, lumped);
}

double orthonormalityError(const fs::SpMat& M, const MatrixXd& phi) {
  return (phi.transpose() * (M * phi) - MatrixXd::Identity(phi.cols(), phi.cols())).cwiseAbs().maxCoeff();
}

}  // namespace

TEST(Vibration, DenseChainMatchesClosedForm) {
  fs::SpMat K, M;
  chain(40, 1000, 2, K, M);
  fs::VibrationOptions o;
  o.nmodes = 40;
  const auto r = fs::vibrationDense(MatrixXd(K), MatrixXd(M), o);
  ASSERT_EQ(r.lambda.size(), 40);
  for (int j = 1; j <= 40; ++j) EXPECT_NEAR(r.lambda(j - 1) / chainLambda(40, 1000, 2, j), 1.0, 1e-12) << j;
  EXPECT_LT(orthonormalityError(M, r.phi), 1e-12);
}

TEST(Vibration, SparseChainMatchesClosedForm) {
  fs::SpMat K, M;
  chain(3000, 1000, 2, K, M);
  fs::VibrationOptions o;
  o.nmodes = 12;
  o.shift = 0;  // fixed at one end: K is definite
  const auto r = fs::vibrationSparse(K, M, o);
  ASSERT_EQ(r.lambda.size(), 12);
  for (int j = 1; j <= 12; ++j) EXPECT_NEAR(r.lambda(j - 1) / chainLambda(3000, 1000, 2, j), 1.0, 1e-10) << j;
  EXPECT_LT(orthonormalityError(M, r.phi), 1e-10);
}

TEST(Vibration, CantileverBeamMatchesEulerBernoulli) {
  // One line of 60 beam elements, clamped at x = 0: the first bending frequencies
  // of a uniform cantilever are beta_k^2 sqrt(EI / (rho A L^4)), beta L = 1.8751040687, 4.6940911330.
  fs::BeamSection s;
  const int ne = 60;
  const double L = 300;
  const auto f = fs::gridFrame(ne + 1, 1, L / ne, 1.0, s, 0.0, true);
  fs::VibrationOptions o;
  o.nmodes = 8;
  o.shift = 0;
  const auto r = fs::vibrationSparse(f.K, f.M, o);
  const double bl[2] = {1.8751040687, 4.6940911330};
  // The two bending planes (Iy out of plane, Iz in plane) each give a family.
  for (double I : {s.Iy, s.Iz})
    for (double b : bl) {
      const double w = b * b * std::sqrt(s.E * I / (s.rho * s.A * std::pow(L, 4)));
      double best = 1e30;
      for (int j = 0; j < r.lambda.size(); ++j) best = std::min(best, std::fabs(std::sqrt(r.lambda(j)) / w - 1));
      EXPECT_LT(best, 2e-6) << "I " << I << " beta L " << b;
    }
}

TEST(Vibration, SparseEqualsDenseOnFreeWingWithRigidBodyModes) {
  const auto f = smallWing(false);
  ASSERT_EQ(f.K.rows(), 9 * 4 * 6);
  fs::VibrationOptions o;
  o.nmodes = 20;
  const auto d = fs::vibrationDense(MatrixXd(f.K), MatrixXd(f.M), o);
  const auto s = fs::vibrationSparse(f.K, f.M, o);
  ASSERT_EQ(d.lambda.size(), 20);
  ASSERT_EQ(s.lambda.size(), 20);
  const double l7 = d.lambda(6);
  for (int j = 0; j < 6; ++j) {
    // Rigid-body modes at zero to round-off: |lambda| against the first elastic one.
    EXPECT_LT(std::fabs(d.lambda(j)), 1e-9 * l7) << j;
    EXPECT_LT(std::fabs(s.lambda(j)), 1e-9 * l7) << j;
  }
  for (int j = 6; j < 20; ++j) EXPECT_NEAR(s.lambda(j) / d.lambda(j), 1.0, 1e-10) << j;
  EXPECT_LT(orthonormalityError(f.M, s.phi), 1e-10);
  EXPECT_LT(orthonormalityError(f.M, d.phi), 1e-10);
  // The computed rigid-body subspace is the geometric one: the six rigid-body
  // modes from node coordinates lie in the span of the first six vectors.
  const MatrixXd rb = fs::rigidBodyModes(f.nodes, f.freedoms, {}, Eigen::Vector3d(3, 4, 5));
  const MatrixXd P = s.phi.leftCols(6);
  const MatrixXd residual = rb - P * (P.transpose() * (f.M * rb));
  EXPECT_LT(residual.norm() / rb.norm(), 1e-8);
}

TEST(Vibration, RigidBodyModesFromGeometryHaveNoStrainEnergy) {
  const auto f = smallWing(false);
  const MatrixXd rb = fs::rigidBodyModes(f.nodes, f.freedoms, {}, Eigen::Vector3d(12, -3, 1));
  const MatrixXd Kr = f.K * rb;
  double kmax = 0;
  for (int k = 0; k < f.K.outerSize(); ++k)
    for (fs::SpMat::InnerIterator it(f.K, k); it; ++it) kmax = std::max(kmax, std::fabs(it.value()));
  EXPECT_LT(Kr.cwiseAbs().maxCoeff(), 1e-12 * kmax * rb.cwiseAbs().maxCoeff());
  // And the six are independent (a rank test through the mass).
  Eigen::SelfAdjointEigenSolver<MatrixXd> es(rb.transpose() * (f.M * rb));
  EXPECT_GT(es.eigenvalues().minCoeff(), 1e-6 * es.eigenvalues().maxCoeff());
}

TEST(Vibration, ConsistentAndLumpedMassesBothWork) {
  const auto f = smallWing(true, true);
  fs::VibrationOptions o;
  o.nmodes = 6;
  o.shift = 0;
  const auto d = fs::vibrationDense(MatrixXd(f.K), MatrixXd(f.M), o);
  const auto s = fs::vibrationSparse(f.K, f.M, o);
  for (int j = 0; j < 6; ++j) EXPECT_NEAR(s.lambda(j) / d.lambda(j), 1.0, 1e-10) << j;
}

TEST(Vibration, BandEqualsTheLowestModesInsideIt) {
  const auto f = smallWing(true);
  fs::VibrationOptions all;
  all.nmodes = 30;
  const auto d = fs::vibrationDense(MatrixXd(f.K), MatrixXd(f.M), all);
  // A band whose edges fall between modes 8/9 and 21/22.
  fs::VibrationOptions band;
  band.bandLow = 0.5 * (d.lambda(7) + d.lambda(8));
  band.bandHigh = 0.5 * (d.lambda(20) + d.lambda(21));
  const auto s = fs::vibrationSparse(f.K, f.M, band);
  ASSERT_EQ(s.lambda.size(), 13);
  EXPECT_EQ(s.sturmCount, 13);
  for (int j = 0; j < 13; ++j) EXPECT_NEAR(s.lambda(j) / d.lambda(8 + j), 1.0, 1e-10) << j;
  const auto dd = fs::vibrationDense(MatrixXd(f.K), MatrixXd(f.M), band);
  ASSERT_EQ(dd.lambda.size(), 13);
  // Sturm counts at the band edges against the dense spectrum.
  EXPECT_EQ(fs::sturmCount(f.K, f.M, band.bandLow), 8);
  EXPECT_EQ(fs::sturmCount(f.K, f.M, band.bandHigh), 21);
}

TEST(Vibration, SturmCheckConfirmsTheLowestModes) {
  const auto f = smallWing(false);
  fs::VibrationOptions o;
  o.nmodes = 15;
  o.sturmCheck = true;
  const auto s = fs::vibrationSparse(f.K, f.M, o);
  EXPECT_EQ(s.sturmCount, 15);
}

TEST(Vibration, BadInputNamesTheMatrix) {
  const auto f = smallWing(false);
  fs::VibrationOptions o;
  o.massName = "mass 'MAA'";
  o.stifName = "stiffness 'KAA'";
  o.nmodes = 5;
  // Singular stiffness (free model) without a shift.
  o.shift = 0;
  try {
    fs::vibrationSparse(f.K, f.M, o);
    FAIL() << "no error for a singular stiffness at shift 0";
  } catch (const flaps::Error& e) {
    EXPECT_NE(std::string(e.what()).find("stiffness 'KAA' is singular"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("negative shift"), std::string::npos) << e.what();
  }
  o.shift.reset();
  // A mass with a negative element on the diagonal (diagonal and consistent cases).
  fs::SpMat Mbad = f.M;
  Mbad.coeffRef(7, 7) = -Mbad.coeff(7, 7);
  for (bool dense : {false, true}) {
    try {
      if (dense) fs::vibrationDense(MatrixXd(f.K), MatrixXd(Mbad), o);
      else fs::vibrationSparse(f.K, Mbad, o);
      FAIL() << "no error for an indefinite mass";
    } catch (const flaps::Error& e) {
      EXPECT_NE(std::string(e.what()).find("mass 'MAA' is not positive definite"), std::string::npos) << e.what();
    }
  }
  const auto lumped = smallWing(false, true);
  fs::SpMat Mz = lumped.M;
  Mz.coeffRef(10, 10) = 0;
  try {
    fs::vibrationSparse(lumped.K, Mz, o);
    FAIL() << "no error for a massless freedom";
  } catch (const flaps::Error& e) {
    EXPECT_NE(std::string(e.what()).find("diagonal element 11 is 0"), std::string::npos) << e.what();
  }
  // Mismatched freedoms.
  const auto other = smallWing(true);
  try {
    fs::vibrationSparse(f.K, other.M, o);
    FAIL() << "no error for mismatched sizes";
  } catch (const flaps::Error& e) {
    EXPECT_NE(std::string(e.what()).find("stiffness 'KAA' has 216 freedoms but mass 'MAA' has 192"), std::string::npos)
        << e.what();
  }
  // A non-symmetric stiffness.
  fs::SpMat Ka = f.K;
  Ka.coeffRef(3, 9) += 1e3;
  EXPECT_THROW(fs::vibrationSparse(Ka, f.M, o), flaps::Error);
  EXPECT_THROW(fs::vibrationDense(MatrixXd(Ka), MatrixXd(f.M), o), flaps::Error);
  // Non-finite elements.
  fs::SpMat Knan = f.K;
  Knan.coeffRef(5, 5) = std::nan("");
  for (bool dense : {false, true}) {
    try {
      if (dense) fs::vibrationDense(MatrixXd(Knan), MatrixXd(f.M), o);
      else fs::vibrationSparse(Knan, f.M, o);
      FAIL() << "no error for a NaN";
    } catch (const flaps::Error& e) {
      EXPECT_NE(std::string(e.what()).find("stiffness 'KAA' has non-finite elements"), std::string::npos) << e.what();
    }
  }
  // An indefinite stiffness at a negative shift.
  fs::SpMat Kn = f.K;
  for (int i = 0; i < Kn.rows(); ++i) Kn.coeffRef(i, i) -= 1e9;
  try {
    fs::vibrationSparse(Kn, f.M, o);
    FAIL() << "no error for an indefinite stiffness";
  } catch (const flaps::Error& e) {
    EXPECT_NE(std::string(e.what()).find("stiffness 'KAA' is not positive semi-definite"), std::string::npos) << e.what();
  }
}
