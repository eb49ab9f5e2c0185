// Continuation optimization (manual 7.1.3, 7.2.1): paths of steepest change of
// one unknown on a solution manifold of dimension two or more.
//
// With more active parameters than the flutter equation can fix, its solutions
// form a manifold M = { x : f(x) = 0 }, f: R^N -> R^m, of dimension N - m >= 1.
// From a point of M the path follows, at every step, the direction in which
// the optimized unknown x_o changes fastest while staying on M: the projection
// of the unit vector e_o onto the tangent space,
//     g = P e_o,   P = Z Z^T,   Z an orthonormal basis of null(J),  J = df/dx,
// and t = direction * g / |g|. Predictor y0 = x + h t; corrector Newton on the
// square system  f(y) = 0,  Z^T (y - y0) = 0  (the step stays in the normal
// space through y0). Step length adapts to the Newton iterations.
//
// Bounds on unknowns: when a step would leave [lower, upper] of some unknown,
// the crossing is located and the unknown is held at its bound from then on
// (a row e_b^T joins J), so the path slides along the face of the feasible box
// in the direction of steepest change that the bound allows. A held bound is
// released as soon as the steepest direction without it points back into the
// box (its Lagrange multiplier changes sign: active-set logic), so a path that
// slid along a face leaves it where the valley rises above it. The path ends
//  - at an optimum: |g| vanishes, or g reverses along the step (located by the
//    secant method on g(y(h)) . t = 0) and is (nearly) zero there, i.e. x_o is
//    stationary on M restricted to the bounds held. A reversal with g still
//    large (the step crossed the floor of a valley) is a turn: the path goes on
//    from the located point in the new steepest direction;
//  - when the held bounds leave no direction (a corner);
//  - when the optimized unknown itself reaches one of its bounds (not an optimum:
//    the range given was too small);
//  - at maxstep, or when the corrector fails with the step at its minimum.
// Targets (an unknown crossing a value) are located on the way and recorded
// without stopping the path.
//
// The flutter manifold is FlutterManifold of flutter.h (eq. 7.8 with any number of
// actives), wrapped by FlutterManifoldProblem.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "flaps/solvers/flutter.h"

namespace flaps::solvers {

class ManifoldProblem {
 public:
  virtual ~ManifoldProblem() = default;
  virtual int unknowns() const = 0;
  virtual int equations() const = 0;
  virtual void residual(const Eigen::VectorXd& x, Eigen::VectorXd& f) = 0;
  virtual void jacobian(const Eigen::VectorXd& x, Eigen::MatrixXd& J) = 0;  // equations x unknowns
};

enum class PathPointKind { Start, Regular, Bound, Target, Optimum };
enum class PathEnd { Optimum, Corner, ObjectiveLimit, MaxSteps, StepTooSmall, StartFailed };
const char* pathEndName(PathEnd e);

struct PathPoint {
  Eigen::VectorXd x;
  PathPointKind kind = PathPointKind::Regular;
  int index = -1;  // for Bound and Target points: the unknown
};

struct PathBound {
  int index = 0;
  double lower = -1e300, upper = 1e300;
};
struct PathTarget {
  int index = 0;
  double value = 0.0;
};

struct SteepestPathOptions {
  int objective = 0;   // index of the optimized unknown
  int direction = 1;   // +1: increase it, -1: decrease it
  std::vector<PathBound> bounds;
  std::vector<PathTarget> targets;
  double hinit = 0.02, hmax = 0.5, hmin = 1e-9;
  int maxstep = 1000;
  int maxNewton = 12;
  double tolerance = 1e-10;      // Newton: |dy| <= tolerance (1 + |y|)
  double gradientTolerance = 1e-9;  // |g| below this at the start of a step is an optimum
  // Where g reverses along a step, the point located is an optimum only when |g| there is
  // below this (scaled units); otherwise the path turns there (a valley crossed at an angle)
  // and goes on.
  double optimumTolerance = 1e-6;
};

struct SteepestPath {
  std::vector<PathPoint> points;  // start first; events in order
  PathEnd reason = PathEnd::MaxSteps;
  std::string message;
  int steps = 0;
};

SteepestPath traceSteepest(ManifoldProblem& problem, const Eigen::VectorXd& x0, const SteepestPathOptions& options);

// FlutterManifold (flutter.h) as a ManifoldProblem.
class FlutterManifoldProblem : public ManifoldProblem {
 public:
  explicit FlutterManifoldProblem(FlutterManifold& m) : m_(m) {}
  int unknowns() const override { return m_.unknowns(); }
  int equations() const override { return m_.equations(); }
  void residual(const Eigen::VectorXd& x, Eigen::VectorXd& f) override { m_.residual(x, f); }
  void jacobian(const Eigen::VectorXd& x, Eigen::MatrixXd& J) override { m_.jacobian(x, J); }

 private:
  FlutterManifold& m_;
};

inline SteepestPath traceSteepest(FlutterManifold& m, const Eigen::VectorXd& x0, const SteepestPathOptions& options) {
  FlutterManifoldProblem p(m);
  return traceSteepest(static_cast<ManifoldProblem&>(p), x0, options);
}

}  // namespace flaps::solvers
