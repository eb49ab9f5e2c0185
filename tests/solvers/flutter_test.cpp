// Flutter equation, start points and tracking against finite differences, closed-form
// roots and a model whose flutter point is known in closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "flaps/core/error.h"
#include "flaps/solvers/flutter.h"
#include "flaps/solvers/flutter_tracker.h"
#include "flaps/solvers/startpoints.h"

using namespace flaps::solvers;
using cd = std::complex<double>;

namespace {

Eigen::MatrixXcd randomComplex(int n, std::mt19937& g, double scale = 1.0) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXcd m(n, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) m(i, j) = scale * cd(u(g), u(g));
  return m;
}

// A deliberately non-analytic aerodynamic function of (rfr, rfi) with exact partials.
AeroFunction wavyAero(const Eigen::MatrixXcd& A, const Eigen::MatrixXcd& B, const Eigen::MatrixXcd& C) {
  return [A, B, C](cd p, Eigen::MatrixXcd& Q, Eigen::MatrixXcd& Qr, Eigen::MatrixXcd& Qi) {
    const double g = p.real(), k = p.imag();
    Q = A + std::sin(30 * k) * B + g * k * C;
    Qr = k * C;
    Qi = 30 * std::cos(30 * k) * B + g * C;
  };
}

// The closed-form model: M = I, C = diag(c1, c2), K = diag(k1, k2), Q(p) = p Q1 with
// Q1 = (2 beta / rho) [0 1; 1 0]. Then D(s) = s^2 I + s (C - beta vtas [0 1; 1 0]) + K and
// det D(i omega) = 0 splits into
//   Im: c2 (k1 - w^2) + c1 (k2 - w^2) = 0  =>  w^2 = (c2 k1 + c1 k2) / (c1 + c2)
//   Re: (k1 - w^2)(k2 - w^2) - w^2 c1 c2 + w^2 beta^2 V^2 = 0
//       =>  V = sqrt(c1 c2 + (w^2 - k1)(k2 - w^2) / w^2) / beta.
// A third, uncoupled mode (k3, c3) checks that other curves do not disturb the result.
struct AnalyticModel {
  double k1 = std::pow(2 * M_PI * 2, 2), k2 = std::pow(2 * M_PI * 3, 2), k3 = std::pow(2 * M_PI * 5, 2);
  double c1 = 0.4, c2 = 0.1, c3 = 1.0;  // unequal damping ratios: no double root
  double beta = 0.0315, rho = 1.1463e-7;
  double omegaF() const { return std::sqrt((c2 * k1 + c1 * k2) / (c1 + c2)); }
  double vtasF() const {
    const double w2 = omegaF() * omegaF();
    return std::sqrt(c1 * c2 + (w2 - k1) * (k2 - w2) / w2) / beta;
  }
  PkFlutterMatrix matrix() const {
    Eigen::MatrixXcd M = Eigen::MatrixXcd::Identity(3, 3), C = Eigen::MatrixXcd::Zero(3, 3),
                     K = Eigen::MatrixXcd::Zero(3, 3), Q1 = Eigen::MatrixXcd::Zero(3, 3);
    C.diagonal() << c1, c2, c3;
    K.diagonal() << k1, k2, k3;
    Q1(0, 1) = Q1(1, 0) = 2 * beta / rho;
    AeroFunction aero = [Q1](cd p, Eigen::MatrixXcd& Q, Eigen::MatrixXcd& Qr, Eigen::MatrixXcd& Qi) {
      Q = p * Q1;
      Qr = Q1;
      Qi = cd(0, 1) * Q1;
    };
    return PkFlutterMatrix(M, C, K, aero, rho);
  }
};

FlutterTrackOptions analyticOptions() {
  FlutterTrackOptions o;
  o.velocityMin = 10.0;
  o.velocityMax = 400.0;
  o.scales = Eigen::Vector3d(100.0, 10.0, 0.1);
  o.continuation.hmax = 0.2;
  o.continuation.eta = 1e-3;
  o.continuation.minstep = 20;
  o.targets.push_back({2, 0.0, {{0, 0.0, 1e9}}});
  return o;
}

}  // namespace

TEST(FlutterSystem, JacobianMatchesFiniteDifferences) {
  std::mt19937 g(7);
  const int n = 4;
  Eigen::MatrixXcd M = randomComplex(n, g), C = randomComplex(n, g, 0.1), K = randomComplex(n, g, 100.0);
  PkFlutterMatrix dm(M, C, K, wavyAero(randomComplex(n, g), randomComplex(n, g), randomComplex(n, g)), 1.1e-3,
                     0.03);
  FlutterSystem sys(dm, Eigen::Vector3d(300.0, 20.0, 0.2), 2, 0.01);
  Eigen::VectorXcd q = randomComplex(n, g).col(0);
  Eigen::VectorXd x = sys.pack(q, Eigen::Vector3d(250.0, 31.0, -0.07));
  Eigen::MatrixXd J;
  sys.jacobian(x, J);
  ASSERT_EQ(J.rows(), 2 * n + 2);
  ASSERT_EQ(J.cols(), 2 * n + 3);
  Eigen::VectorXd fp, fm;
  for (int j = 0; j < J.cols(); ++j) {
    const double h = 1e-6;
    Eigen::VectorXd xp = x, xm = x;
    xp(j) += h;
    xm(j) -= h;
    sys.residual(xp, fp);
    sys.residual(xm, fm);
    const Eigen::VectorXd fd = (fp - fm) / (2 * h);
    EXPECT_LT((fd - J.col(j)).norm(), 1e-6 * (1.0 + J.col(j).norm())) << "column " << j;
  }
  // The residual itself: the normalisation and phase rows.
  sys.residual(x, fp);
  EXPECT_NEAR(fp(2 * n), q.squaredNorm() - 1.0, 1e-14);
  EXPECT_EQ(fp(2 * n + 1), q(2).imag());
}

TEST(FlutterSystem, PkMatrixDerivativesMatchFiniteDifferences) {
  std::mt19937 g(11);
  const int n = 3;
  PkFlutterMatrix dm(randomComplex(n, g), randomComplex(n, g), randomComplex(n, g),
                     wavyAero(randomComplex(n, g), randomComplex(n, g), randomComplex(n, g)), 0.7, 0.02);
  const cd s(-0.8, 2.5);
  const double V = 3.0;
  Eigen::MatrixXcd D, Ds, Dw, Dp, Dm, a, b;
  dm.characteristic(V, s, D, Ds, Dw);
  const double h = 1e-6;
  dm.characteristic(V, s + h, Dp, a, b);
  dm.characteristic(V, s - h, Dm, a, b);
  EXPECT_LT(((Dp - Dm) / (2 * h) - Ds).norm(), 1e-6 * Ds.norm());
  dm.characteristic(V, s + cd(0, h), Dp, a, b);
  dm.characteristic(V, s - cd(0, h), Dm, a, b);
  EXPECT_LT(((Dp - Dm) / (2 * h) - Dw).norm(), 1e-6 * Dw.norm());
  // evaluate() at (vtas, freq, growth) agrees with characteristic() at s = (growth w/2, w).
  std::vector<Eigen::MatrixXcd> dD;
  Eigen::VectorXd act(3);
  act << V, 2.5, 2 * (-0.8) / 2.5;
  dm.evaluate(act, Dp, dD);
  EXPECT_LT((Dp - D).norm(), 1e-12 * D.norm());
}

namespace {

// The dense real solution of the augmented system [J; c^T] sol = rhs.
Eigen::VectorXd denseAugmentedSolve(FlutterSystem& sys, const Eigen::VectorXd& x, const Eigen::VectorXd& c,
                                    const Eigen::VectorXd& rhs) {
  Eigen::MatrixXd J;
  sys.jacobian(x, J);
  Eigen::MatrixXd A(J.rows() + 1, J.cols());
  A.topRows(J.rows()) = J;
  A.row(J.rows()) = c.transpose();
  return A.fullPivLu().solve(rhs);
}

}  // namespace

TEST(FlutterSystem, DerivativeColumnsMatchFiniteDifferences) {
  std::mt19937 g(5);
  const int n = 5;
  PkFlutterMatrix dm(randomComplex(n, g), randomComplex(n, g, 0.1), randomComplex(n, g, 100.0),
                     wavyAero(randomComplex(n, g), randomComplex(n, g), randomComplex(n, g)), 1.1e-3, 0.03);
  const Eigen::VectorXcd q = randomComplex(n, g).col(1);
  Eigen::VectorXd a(3);
  a << 250.0, 31.0, -0.07;
  Eigen::MatrixXcd D, Dv, G, Dp, Dm;
  std::vector<Eigen::MatrixXcd> dD;
  dm.valueAndColumns(a, q, D, G);
  dm.evaluate(a, Dv, dD);
  dm.value(a, Dp);
  EXPECT_EQ((D - Dv).norm(), 0.0);
  EXPECT_EQ((Dp - Dv).norm(), 0.0);
  ASSERT_EQ(G.cols(), 3);
  const double h[3] = {1e-4, 1e-5, 1e-7};
  for (int j = 0; j < 3; ++j) {
    EXPECT_LT((G.col(j) - dD[j] * q).norm(), 1e-12 * (1.0 + G.col(j).norm())) << j;
    Eigen::VectorXd ap = a, am = a;
    ap(j) += h[j];
    am(j) -= h[j];
    dm.value(ap, Dp);
    dm.value(am, Dm);
    const Eigen::VectorXcd fd = (Dp - Dm) * q / (2 * h[j]);
    EXPECT_LT((fd - G.col(j)).norm(), 1e-6 * (1.0 + G.col(j).norm())) << "active " << j;
  }
}

// The complex bordered factorization solves the same augmented system as the dense real
// Jacobian, away from the flutter surface, for every normalization, and on it (D singular).
TEST(FlutterSystem, BorderedSolveMatchesDenseJacobian) {
  std::mt19937 g(3);
  const int n = 6;
  PkFlutterMatrix dm(randomComplex(n, g), randomComplex(n, g, 0.1), randomComplex(n, g, 100.0),
                     wavyAero(randomComplex(n, g), randomComplex(n, g), randomComplex(n, g)), 1.1e-3, 0.03);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Normalization> norms(3);
  norms[1].index = 3;
  norms[1].value = 0.7;
  norms[2].index = 1;
  norms[2].active = 2;
  norms[2].scale = 2.0;
  for (const auto& norm : norms) {
    FlutterSystem sys(dm, Eigen::Vector3d(300.0, 20.0, 0.2), 2, 0.01, norm);
    for (int trial = 0; trial < 3; ++trial) {
      Eigen::VectorXcd q = randomComplex(n, g).col(0);
      Eigen::VectorXd x = sys.pack(q, Eigen::Vector3d(250.0 + 10 * trial, 31.0, -0.07));
      Eigen::VectorXd c(x.size()), rhs(x.size());
      for (int i = 0; i < x.size(); ++i) {
        c(i) = u(g);
        rhs(i) = u(g);
      }
      ASSERT_TRUE(sys.factor(x));
      EXPECT_FALSE(sys.manifold().denseFallback());
      Eigen::VectorXd sol;
      ASSERT_TRUE(sys.solve(c, rhs, sol));
      const Eigen::VectorXd ref = denseAugmentedSolve(sys, x, c, rhs);
      EXPECT_LT((sol - ref).norm(), 1e-10 * ref.norm()) << "normalization " << norm.index << " trial " << trial;
      // One factorization serves any row c.
      c(2 * n + 1) += 1.0;
      ASSERT_TRUE(sys.solve(c, rhs, sol));
      const Eigen::VectorXd ref2 = denseAugmentedSolve(sys, x, c, rhs);
      EXPECT_LT((sol - ref2).norm(), 1e-10 * ref2.norm());
    }
  }
  // On a solution of the closed-form model D q = 0: D is singular, the bordered matrix is not.
  const AnalyticModel am;
  PkFlutterMatrix pm = am.matrix();
  auto starts = pkStartPoints(pm, 10.0, 0.0, 1e4);
  ASSERT_FALSE(starts.empty());
  auto curves = trackFlutter(pm, {starts[0]}, analyticOptions());
  ASSERT_FALSE(curves[0].points.empty());
  const FlutterPoint& p = curves[0].points[curves[0].points.size() / 2];
  FlutterSystem sys(pm, analyticOptions().scales, curves[0].phaseIndex, 1e-3);
  const Eigen::VectorXd x = sys.pack(p.q, p.actives);
  Eigen::MatrixXcd D;
  pm.value(p.actives, D);
  Eigen::JacobiSVD<Eigen::MatrixXcd> svd(D);
  EXPECT_LT(svd.singularValues()(2), 1e-9 * svd.singularValues()(0));  // singular
  Eigen::VectorXd c = Eigen::VectorXd::Zero(x.size()), rhs = Eigen::VectorXd::Zero(x.size());
  c(2 * 3) = 1.0;
  rhs(x.size() - 1) = 1.0;  // the tangent system
  ASSERT_TRUE(sys.factor(x));
  EXPECT_FALSE(sys.manifold().denseFallback());
  Eigen::VectorXd t;
  ASSERT_TRUE(sys.solve(c, rhs, t));
  const Eigen::VectorXd ref = denseAugmentedSolve(sys, x, c, rhs);
  EXPECT_LT((t - ref).norm(), 1e-10 * ref.norm());
  Eigen::MatrixXd J;
  sys.jacobian(x, J);
  EXPECT_LT((J * t).norm(), 1e-10 * J.norm() * t.norm());  // a tangent
}

TEST(StartPoints, OneDofClosedForm) {
  // m s^2 + c s + k = 0.
  const double m = 2.0, c = 0.4, k = 50.0;
  Eigen::MatrixXcd M(1, 1), C(1, 1), K(1, 1);
  M << m;
  C << c;
  K << k;
  auto roots = quadraticRoots(M, C, K);
  ASSERT_EQ(roots.size(), 2u);
  const cd exact = (-c + std::sqrt(cd(c * c - 4 * m * k))) / (2 * m);
  auto sel = selectRoots(roots, 0.0, 1e9);
  ASSERT_EQ(sel.size(), 1u);
  EXPECT_LT(std::abs(sel[0].s - exact), 1e-13 * std::abs(exact));
}

TEST(StartPoints, RandomQuadraticResiduals) {
  std::mt19937 g(3);
  const int n = 12;
  Eigen::MatrixXcd A = randomComplex(n, g);
  const Eigen::MatrixXcd M = A * A.adjoint() + Eigen::MatrixXcd::Identity(n, n);
  const Eigen::MatrixXcd C = randomComplex(n, g, 3.0);
  const Eigen::MatrixXcd K = 1e4 * randomComplex(n, g);  // stiffness far from unit scale
  auto roots = quadraticRoots(M, C, K);
  ASSERT_EQ(roots.size(), 2u * n);
  for (const auto& r : roots) {
    const Eigen::MatrixXcd D = r.s * r.s * M + r.s * C + K;
    const double scale = std::norm(r.s) * M.norm() + std::abs(r.s) * C.norm() + K.norm();
    EXPECT_LT((D * r.q).norm() / scale, 1e-12);
    EXPECT_NEAR(r.q.norm(), 1.0, 1e-12);
  }
  auto sel = selectRoots(roots, 0.0, 1e9);
  for (size_t i = 1; i < sel.size(); ++i) EXPECT_LE(sel[i - 1].s.imag(), sel[i].s.imag());
  for (const auto& r : sel) EXPECT_GE(r.s.imag(), 0.0);
}

TEST(StartPoints, SizeMismatchIsAnError) {
  EXPECT_THROW(quadraticRoots(Eigen::MatrixXcd::Identity(2, 2), Eigen::MatrixXcd(), Eigen::MatrixXcd::Identity(3, 3)),
               flaps::Error);
}

TEST(StartPoints, NewtonOnNonlinearCharacteristicEquation) {
  // Delay equation s^2 + 0.2 s + 4 + 0.5 exp(-s) = 0 embedded in a 2x2 diagonal system with
  // a second, distant mode; the linearized guess ignores the delay term.
  CharacteristicFunction f = [](cd s, Eigen::MatrixXcd& D, Eigen::MatrixXcd& Ds, Eigen::MatrixXcd& Dw) {
    D = Eigen::MatrixXcd::Zero(2, 2);
    Ds = D;
    D(0, 0) = s * s + 0.2 * s + 4.0 + 0.5 * std::exp(-s);
    D(1, 1) = s * s + 100.0;
    Ds(0, 0) = 2.0 * s + 0.2 - 0.5 * std::exp(-s);
    Ds(1, 1) = 2.0 * s;
    Dw = cd(0, 1) * Ds;  // analytic in s: d/domega = i d/dsigma
  };
  Eigen::VectorXcd q0(2);
  q0 << cd(1, 0), cd(0.1, 0.05);
  auto r = correctRoot(f, cd(-0.1, 2.0), q0);
  ASSERT_TRUE(r.converged);
  EXPECT_LT(std::abs(r.s * r.s + 0.2 * r.s + 4.0 + 0.5 * std::exp(-r.s)), 1e-12);
  EXPECT_LT(std::abs(r.q(1)), 1e-12);
  EXPECT_LT(r.relativeResidual, 1e-12);
}

TEST(FlutterTracker, ClosedFormFlutterPoint) {
  const AnalyticModel am;
  PkFlutterMatrix dm = am.matrix();
  auto starts = pkStartPoints(dm, 10.0, 0.0, 1e4);
  ASSERT_EQ(starts.size(), 3u);
  // Frequencies increase with the mode number; near k1, k2, k3 at low speed.
  EXPECT_NEAR(starts[0].actives(1), std::sqrt(am.k1), 0.02 * std::sqrt(am.k1));
  EXPECT_NEAR(starts[2].actives(1), std::sqrt(am.k3), 0.02 * std::sqrt(am.k3));
  FlutterTrackOptions o = analyticOptions();
  auto curves = trackFlutter(dm, starts, o);
  ASSERT_EQ(curves.size(), 3u);
  int ntarget = 0;
  for (const auto& c : curves) {
    EXPECT_EQ(c.reason, Termination::Bound) << c.message;
    EXPECT_EQ(c.boundActive, 0);
    EXPECT_NEAR(c.points.back().actives(0), 400.0, 1e-9);
    EXPECT_GE(c.steps, 20);  // minstep
    for (const auto& t : c.targets) {
      ++ntarget;
      EXPECT_NEAR(t.actives(0), am.vtasF(), 1e-3 * am.vtasF());
      EXPECT_NEAR(t.actives(1), am.omegaF(), 1e-3 * am.omegaF());
      EXPECT_NEAR(t.actives(0), am.vtasF(), 1e-8 * am.vtasF());  // it is a corrected point
      EXPECT_EQ(t.actives(2), 0.0);
      // The target is a solution: D q = 0 with unit q.
      Eigen::MatrixXcd D;
      std::vector<Eigen::MatrixXcd> dD;
      Eigen::VectorXd a = t.actives;
      dm.evaluate(a, D, dD);
      EXPECT_LT((D * t.q).norm() / D.norm(), 1e-9);
    }
    // Every curve point satisfies the flutter equation.
    for (const auto& p : c.points) {
      Eigen::MatrixXcd D;
      std::vector<Eigen::MatrixXcd> dD;
      Eigen::VectorXd a = p.actives;
      dm.evaluate(a, D, dD);
      EXPECT_LT((D * p.q).norm() / D.norm(), 1e-9);
      EXPECT_NEAR(p.q.norm(), 1.0, 1e-9);
    }
  }
  EXPECT_EQ(ntarget, 1);
  // The uncoupled third mode keeps its closed-form root s^2 + c3 s + k3 = 0 everywhere.
  const double w3 = std::sqrt(am.k3 - 0.25 * am.c3 * am.c3);
  for (const auto& p : curves[2].points) {
    EXPECT_NEAR(p.actives(1), w3, 1e-8 * w3);
    EXPECT_NEAR(p.actives(2), -am.c3 / w3, 1e-8);
  }
}

TEST(FlutterTracker, ThreadedRunIsIdenticalToSerial) {
  const AnalyticModel am;
  PkFlutterMatrix dm = am.matrix();
  auto starts = pkStartPoints(dm, 10.0, 0.0, 1e4);
  FlutterTrackOptions o = analyticOptions();
  o.threads = 1;
  auto serial = trackFlutter(dm, starts, o);
  o.threads = 3;
  auto threaded = trackFlutter(dm, starts, o);
  ASSERT_EQ(serial.size(), threaded.size());
  for (size_t i = 0; i < serial.size(); ++i) {
    ASSERT_EQ(serial[i].points.size(), threaded[i].points.size());
    for (size_t j = 0; j < serial[i].points.size(); ++j) {
      EXPECT_EQ(serial[i].points[j].actives, threaded[i].points[j].actives);
      EXPECT_EQ(serial[i].points[j].q, threaded[i].points[j].q);
    }
    EXPECT_EQ(serial[i].targets.size(), threaded[i].targets.size());
  }
}

TEST(FlutterTracker, TargetWindowFilters) {
  const AnalyticModel am;
  PkFlutterMatrix dm = am.matrix();
  auto starts = pkStartPoints(dm, 10.0, 0.0, 1e4);
  FlutterTrackOptions o = analyticOptions();
  o.targets = {{2, 0.0, {{0, 0.0, 0.5 * am.vtasF()}}}};  // window below the flutter speed
  auto curves = trackFlutter(dm, starts, o);
  for (const auto& c : curves) EXPECT_TRUE(c.targets.empty());
}

TEST(FlutterTracker, BadStartIsReportedNotThrown) {
  const AnalyticModel am;
  PkFlutterMatrix dm = am.matrix();
  FlutterStart bad{Eigen::Vector3d(10.0, 1.0, 0.0), Eigen::VectorXcd::Ones(2)};  // wrong size
  auto curves = trackFlutter(dm, {bad}, analyticOptions());
  ASSERT_EQ(curves.size(), 1u);
  EXPECT_EQ(curves[0].reason, Termination::StartFailed);
}
