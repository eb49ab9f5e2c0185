// Continuation optimization (7.1.3): steepest paths on manifolds against
// closed-form optima, with bounds, targets and both directions; the flutter
// manifold's Jacobian against central differences.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "flaps/solvers/optimization.h"

using namespace flaps::solvers;
using cplx = std::complex<double>;

namespace {

// The unit sphere in R^3: one equation, a two-dimensional manifold.
class Sphere : public ManifoldProblem {
 public:
  int unknowns() const override { return 3; }
  int equations() const override { return 1; }
  void residual(const Eigen::VectorXd& x, Eigen::VectorXd& f) override {
    f.resize(1);
    f(0) = x.squaredNorm() - 1.0;
  }
  void jacobian(const Eigen::VectorXd& x, Eigen::MatrixXd& J) override { J = 2.0 * x.transpose(); }
};

const Eigen::Vector3d kStart(0.6, 0.48, -0.64);  // on the sphere

}  // namespace

TEST(SteepestPath, SphereMeridianToThePole) {
  Sphere s;
  SteepestPathOptions o;
  o.objective = 2;
  auto path = traceSteepest(s, kStart, o);
  ASSERT_EQ(path.reason, PathEnd::Optimum) << path.message;
  const auto& end = path.points.back().x;
  EXPECT_NEAR(end(0), 0.0, 1e-8);
  EXPECT_NEAR(end(1), 0.0, 1e-8);
  EXPECT_NEAR(end(2), 1.0, 1e-12);
  // Steepest ascent of z on the sphere is the meridian: x/y stays 1.25.
  for (const auto& p : path.points) {
    EXPECT_NEAR(p.x.squaredNorm(), 1.0, 1e-10);
    if (std::hypot(p.x(0), p.x(1)) > 1e-6) {
      EXPECT_NEAR(p.x(0) * 0.48 - p.x(1) * 0.6, 0.0, 1e-9);
    }
  }
}

TEST(SteepestPath, BoundIsHeldAndTheOptimumIsOnIt) {
  // max and min of z on the sphere with x >= 0.3: (0.3, 0, +-sqrt(0.91)).
  for (int dir : {1, -1}) {
    Sphere s;
    SteepestPathOptions o;
    o.objective = 2;
    o.direction = dir;
    o.bounds.push_back({0, 0.3, 2.0});
    o.targets.push_back({2, 0.0});
    auto path = traceSteepest(s, kStart, o);
    ASSERT_EQ(path.reason, PathEnd::Optimum) << "direction " << dir;
    const auto& end = path.points.back().x;
    EXPECT_NEAR(end(0), 0.3, 1e-12);
    EXPECT_NEAR(end(1), 0.0, 1e-7);
    EXPECT_NEAR(end(2), dir * std::sqrt(0.91), 1e-10);
    int bounds = 0, targets = 0;
    for (const auto& p : path.points) {
      if (p.kind == PathPointKind::Bound) {
        ++bounds;
        // Reached on the meridian where sqrt(x^2+y^2) = 0.3/0.6 * 0.768...: x = 0.3 there.
        EXPECT_NEAR(p.x(0), 0.3, 1e-12);
        EXPECT_NEAR(p.x(1), 0.24, 1e-8);  // y = x * 0.48/0.6 on the meridian
      }
      if (p.kind == PathPointKind::Target) {
        ++targets;
        // z = 0 on the meridian: (x, y) = (0.6, 0.48)/0.768375.
        EXPECT_NEAR(p.x(2), 0.0, 1e-12);
        EXPECT_NEAR(p.x(0), 0.6 / std::hypot(0.6, 0.48), 1e-9);
      }
    }
    EXPECT_EQ(bounds, 1);
    EXPECT_EQ(targets, dir > 0 ? 1 : 0);
  }
}

namespace {

// A one-coordinate flutter-like problem with four actives (V, omega, p1, p2):
//   D = (omega^2 - omega0^2) + i (V - F(p1, p2)),  F = 3 - (p1 - 1)^2 - (p2 + 0.5)^2,
// so the neutral-stability manifold is V = F(p1, p2), omega = omega0: a
// two-dimensional surface whose maximum V = 3 is at (1, -0.5).
class Bowl : public DynamicMatrix {
 public:
  int order() const override { return 1; }
  void evaluate(const Eigen::VectorXd& a, Eigen::MatrixXcd& D, std::vector<Eigen::MatrixXcd>& dD) override {
    const double V = a(0), w = a(1), p1 = a(2), p2 = a(3);
    const double F = 3.0 - (p1 - 1) * (p1 - 1) - (p2 + 0.5) * (p2 + 0.5);
    D.resize(1, 1);
    D(0, 0) = cplx(w * w - 4.0, V - F);
    dD.assign(4, Eigen::MatrixXcd::Zero(1, 1));
    dD[0](0, 0) = cplx(0, 1);
    dD[1](0, 0) = cplx(2 * w, 0);
    dD[2](0, 0) = cplx(0, 2 * (p1 - 1));
    dD[3](0, 0) = cplx(0, 2 * (p2 + 0.5));
  }
  std::unique_ptr<DynamicMatrix> clone() const override { return std::make_unique<Bowl>(*this); }
};

}  // namespace

TEST(FlutterManifold, SteepestAscentOfSpeedOnAFlutterSurface) {
  Bowl bowl;
  Eigen::VectorXd scales = Eigen::VectorXd::Ones(4);
  FlutterManifold fm(bowl, scales, 0, 1.0);
  Eigen::VectorXcd q(1);
  q(0) = 1.0;
  Eigen::VectorXd a(4);
  a << 1.75, 2.0, 0.0, 0.0;  // on the surface: F(0, 0) = 1.75
  const Eigen::VectorXd x0 = fm.pack(q, a);
  {
    SteepestPathOptions o;
    o.objective = 2;  // V (after Re q, Im q)
    auto path = traceSteepest(fm, x0, o);
    ASSERT_EQ(path.reason, PathEnd::Optimum);
    const Eigen::VectorXd end = fm.actives(path.points.back().x);
    EXPECT_NEAR(end(0), 3.0, 1e-10);
    EXPECT_NEAR(end(1), 2.0, 1e-12);
    EXPECT_NEAR(end(2), 1.0, 1e-5);
    EXPECT_NEAR(end(3), -0.5, 1e-5);
  }
  {
    SteepestPathOptions o;
    o.objective = 2;
    o.bounds.push_back({4, -10.0, 0.5});  // p1 <= 0.5: the maximum moves to (0.5, -0.5), V = 2.75
    auto path = traceSteepest(fm, x0, o);
    ASSERT_EQ(path.reason, PathEnd::Optimum);
    const Eigen::VectorXd end = fm.actives(path.points.back().x);
    EXPECT_NEAR(end(0), 2.75, 1e-10);
    EXPECT_NEAR(end(2), 0.5, 1e-12);
    EXPECT_NEAR(end(3), -0.5, 1e-6);
  }
}

TEST(FlutterManifold, JacobianAgainstFiniteDifferences) {
  Bowl bowl;
  Eigen::VectorXd scales(4);
  scales << 2.0, 3.0, 0.5, 1.5;
  FlutterManifold fm(bowl, scales, 0, 0.7);
  Eigen::VectorXcd q(1);
  q(0) = cplx(0.8, 0.3);
  Eigen::VectorXd a(4);
  a << 1.2, 1.9, 0.3, -0.2;
  const Eigen::VectorXd x = fm.pack(q, a);
  Eigen::MatrixXd J;
  fm.jacobian(x, J);
  for (int j = 0; j < fm.unknowns(); ++j) {
    Eigen::VectorXd xp = x, xm = x, fp, fmv;
    const double h = 1e-6;
    xp(j) += h;
    xm(j) -= h;
    fm.residual(xp, fp);
    fm.residual(xm, fmv);
    const Eigen::VectorXd fd = (fp - fmv) / (2 * h);
    EXPECT_LT((fd - J.col(j)).norm(), 1e-7 * (1.0 + fd.norm())) << "column " << j;
  }
}

namespace {

// A 2x2 dynamic matrix of three actives with analytic derivatives.
class Small : public DynamicMatrix {
 public:
  int order() const override { return 2; }
  void evaluate(const Eigen::VectorXd& a, Eigen::MatrixXcd& D, std::vector<Eigen::MatrixXcd>& dD) override {
    D.resize(2, 2);
    dD.assign(3, Eigen::MatrixXcd::Zero(2, 2));
    D << cplx(a(0) * a(0), a(1)), cplx(a(2), 1.0), cplx(0.5, a(0) * a(2)), cplx(std::sin(a(1)), a(0));
    dD[0] << cplx(2 * a(0), 0), 0, cplx(0, a(2)), cplx(0, 1);
    dD[1] << cplx(0, 1), 0, 0, cplx(std::cos(a(1)), 0);
    dD[2] << 0, cplx(1, 0), cplx(0, a(0)), 0;
  }
  std::unique_ptr<DynamicMatrix> clone() const override { return std::make_unique<Small>(*this); }
};

}  // namespace

// norm{gc=i, val=p} (7.6): Re q_i = active value, with q scaled by `scale`.
TEST(FlutterSystemNormalization, JacobianAgainstFiniteDifferences) {
  Small dm;
  for (int active : {-1, 2}) {
    Normalization norm;
    norm.index = 1;
    norm.active = active;
    norm.value = 0.7;
    norm.scale = 2.5;
    FlutterSystem sys(dm, Eigen::Vector3d(1.5, 2.0, 0.8), 0, 0.9, norm);
    Eigen::VectorXcd q(2);
    q << cplx(0.3, -0.4), cplx(0.9, 0.1);
    const Eigen::VectorXd x = sys.pack(q, Eigen::Vector3d(0.4, 0.6, 1.1));
    EXPECT_NEAR((sys.gc(x) - q).norm(), 0.0, 1e-15);
    Eigen::MatrixXd J;
    sys.jacobian(x, J);
    for (int j = 0; j < sys.dimension(); ++j) {
      Eigen::VectorXd xp = x, xm = x, fp, fm;
      xp(j) += 1e-6;
      xm(j) -= 1e-6;
      sys.residual(xp, fp);
      sys.residual(xm, fm);
      EXPECT_LT(((fp - fm) / 2e-6 - J.col(j)).norm(), 1e-8) << "column " << j << " active " << active;
    }
    // The normalization residual vanishes when Re q_2 has the value.
    Eigen::VectorXcd q2 = q;
    q2(1) = active >= 0 ? cplx(1.1, 0.0) : cplx(0.7, 0.0);
    Eigen::VectorXd f;
    sys.residual(sys.pack(q2, Eigen::Vector3d(0.4, 0.6, 1.1)), f);
    EXPECT_NEAR(f(4), 0.0, 1e-15);
    EXPECT_NEAR(f(5), 0.0, 1e-15);
  }
}

// The optimized unknown reaching its own bound ends the path there: a limit, not an optimum.
TEST(SteepestPath, ObjectiveLimitIsNotAnOptimum) {
  Sphere s;
  SteepestPathOptions o;
  o.objective = 2;
  o.bounds.push_back({2, -1.0, 0.5});
  auto path = traceSteepest(s, kStart, o);
  EXPECT_EQ(path.reason, PathEnd::ObjectiveLimit);
  EXPECT_EQ(path.points.back().kind, PathPointKind::Bound);
  EXPECT_NEAR(path.points.back().x(2), 0.5, 1e-12);
  EXPECT_NEAR(path.points.back().x.squaredNorm(), 1.0, 1e-10);
}

namespace {

// The graph z = phi(x, y) = (x - 3)^2 + 10 (y - s(x))^2 of a valley whose floor
// y = s(x) = x - 2 lies below y = 0 for x < 2 and above it after; the lowest point is (3, 1, 0).
class Valley : public ManifoldProblem {
 public:
  int unknowns() const override { return 3; }
  int equations() const override { return 1; }
  static double floorAt(double x) { return x - 2.0; }
  void residual(const Eigen::VectorXd& v, Eigen::VectorXd& f) override {
    f.resize(1);
    const double d = v(1) - floorAt(v(0));
    f(0) = v(2) - (v(0) - 3.0) * (v(0) - 3.0) - 10.0 * d * d;
  }
  void jacobian(const Eigen::VectorXd& v, Eigen::MatrixXd& J) override {
    const double d = v(1) - floorAt(v(0));
    J.resize(1, 3);
    J(0, 0) = -2.0 * (v(0) - 3.0) + 20.0 * d;
    J(0, 1) = -20.0 * d;
    J(0, 2) = 1.0;
  }
};

}  // namespace

TEST(SteepestPath, HeldBoundIsReleasedWhereTheValleyRisesAboveIt) {
  // Minimize z with y >= 0. The path meets y = 0 while the floor is below it, slides
  // along the face, and must leave it once the floor rises above it (x > 2): the optimum
  // is the free minimum (3, 1, 0), not the minimum along the face (23/11, 0, 10/11).
  Valley v;
  SteepestPathOptions o;
  o.objective = 2;
  o.direction = -1;
  o.bounds.push_back({1, 0.0, 10.0});
  Eigen::Vector3d start(0.0, 1.0, 0.0);
  const double d = start(1) - Valley::floorAt(start(0));
  start(2) = 9.0 + 10.0 * d * d;
  o.maxstep = 5000;
  auto path = traceSteepest(v, start, o);
  ASSERT_EQ(path.reason, PathEnd::Optimum) << path.message;
  int bounds = 0;
  for (const auto& p : path.points) bounds += p.kind == PathPointKind::Bound;
  EXPECT_GE(bounds, 1);  // the face was reached and held for a while
  const auto& end = path.points.back().x;
  EXPECT_NEAR(end(0), 3.0, 1e-5);
  EXPECT_NEAR(end(1), 1.0, 1e-5);
  EXPECT_NEAR(end(2), 0.0, 1e-9);
}
