// Continuation optimization: steepest paths on solution manifolds; see optimization.h.
#include "flaps/solvers/optimization.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>

#include <Eigen/SVD>

#include "flaps/solvers/roots.h"

namespace flaps::solvers {

const char* pathEndName(PathEnd e) {
  switch (e) {
    case PathEnd::Optimum: return "optimum reached";
    case PathEnd::Corner: return "no free direction left within the bounds";
    case PathEnd::ObjectiveLimit: return "the optimized parameter reached its limit";
    case PathEnd::MaxSteps: return "maxstep reached";
    case PathEnd::StepTooSmall: return "step too small (the corrector does not converge)";
    case PathEnd::StartFailed: return "start point outside the bounds or not on the manifold";
  }
  return "unknown";
}

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// A held bound is released only when the free direction leaves it clearly
// (a component of the unit direction); round-off must not make the path chatter.
constexpr double kReleaseTolerance = 1e-6;

struct Held {
  int index;
  double value;
  bool lower;  // held at its lower bound (else at its upper one)
};

class Path {
 public:
  Path(ManifoldProblem& p, const SteepestPathOptions& o) : p_(p), o_(o), N_(p.unknowns()), m_(p.equations()) {}

  // Orthonormal basis of the tangent space at x with the held bounds.
  MatrixXd tangentBasis(const VectorXd& x) {
    MatrixXd J;
    p_.jacobian(x, J);
    MatrixXd A(m_ + static_cast<int>(held_.size()), N_);
    A.topRows(m_) = J;
    for (size_t i = 0; i < held_.size(); ++i) {
      A.row(m_ + static_cast<Eigen::Index>(i)).setZero();
      A(m_ + static_cast<Eigen::Index>(i), held_[i].index) = 1.0;
    }
    Eigen::JacobiSVD<MatrixXd> svd(A, Eigen::ComputeFullV);
    const auto& sv = svd.singularValues();
    const double tol = 1e-10 * (sv.size() ? sv(0) : 1.0);
    int rank = 0;
    for (Eigen::Index i = 0; i < sv.size(); ++i) rank += sv(i) > tol;
    return svd.matrixV().rightCols(N_ - rank);
  }

  // Projected gradient of the objective.
  VectorXd gradient(const MatrixXd& Z) const { return Z * Z.row(o_.objective).transpose(); }

  // A held bound the steepest direction would now leave for the interior (the
  // sign of its multiplier has changed: the valley rose above the face, say);
  // -1 when every held bound still presses. Of several, the one whose free
  // direction moves into the interior fastest.
  int releasable(const VectorXd& x, double dir) {
    int best = -1;
    double fastest = 0.0;
    const std::vector<Held> all = held_;
    for (size_t k = 0; k < all.size(); ++k) {
      held_ = all;
      held_.erase(held_.begin() + static_cast<std::ptrdiff_t>(k));
      const MatrixXd Z = tangentBasis(x);
      if (Z.cols() == 0) continue;
      const VectorXd g = gradient(Z);
      const double gn = g.norm();
      if (gn <= o_.gradientTolerance) continue;
      // Rate at which the free steepest direction moves the unknown off its bound.
      const double inward = (all[k].lower ? 1.0 : -1.0) * dir * g(all[k].index) / gn;
      if (inward > std::max(fastest, kReleaseTolerance)) {
        fastest = inward;
        best = static_cast<int>(k);
      }
    }
    held_ = all;
    return best;
  }

  // Newton on f(y) = 0, held bounds, Z^T (y - (x + h t)) = 0.
  bool correct(const VectorXd& x, const VectorXd& t, const MatrixXd& Z, double h, VectorXd& y, int& iterations) {
    const VectorXd y0 = x + h * t;
    y = y0;
    const int nh = static_cast<int>(held_.size());
    const int nz = static_cast<int>(Z.cols());
    const int rows = m_ + nh + nz;
    VectorXd f, r(rows);
    MatrixXd J, A(rows, N_);
    for (iterations = 1; iterations <= o_.maxNewton; ++iterations) {
      p_.residual(y, f);
      p_.jacobian(y, J);
      if (!f.allFinite() || !J.allFinite()) return false;
      r.head(m_) = f;
      A.topRows(m_) = J;
      for (int i = 0; i < nh; ++i) {
        r(m_ + i) = y(held_[i].index) - held_[i].value;
        A.row(m_ + i).setZero();
        A(m_ + i, held_[i].index) = 1.0;
      }
      r.tail(nz) = Z.transpose() * (y - y0);
      A.bottomRows(nz) = Z.transpose();
      // Least squares when the held bounds make the rows dependent.
      Eigen::ColPivHouseholderQR<MatrixXd> qr(A);
      if (qr.rank() < N_) return false;
      const VectorXd dy = qr.solve(-r);
      if (!dy.allFinite()) return false;
      y += dy;
      if (dy.norm() <= o_.tolerance * (1.0 + y.norm())) return true;
    }
    return false;
  }

  // Root of phi(h) on (a, b) with phi(a), phi(b) of opposite signs; y is the
  // corrected point there.
  bool locate(const std::function<bool(double, VectorXd&, double&)>& phi, double a, double fa, double b, double fb,
              VectorXd& y, double& hstar) {
    VectorXd yt;
    auto f = [&](double h, double& v) { return phi(h, yt, v); };
    const BracketedRoot r = illinois(f, a, fa, b, fb, 1e-13 * (1.0 + std::fabs(b)), 60);
    if (!r.ok) return false;
    hstar = r.x;
    double fv = 0.0;
    return phi(hstar, y, fv);
  }

  SteepestPath run(const VectorXd& x0) {
    SteepestPath out;
    for (const auto& b : o_.bounds)
      if (x0(b.index) < b.lower - 1e-12 * (1 + std::fabs(b.lower)) ||
          x0(b.index) > b.upper + 1e-12 * (1 + std::fabs(b.upper))) {
        out.reason = PathEnd::StartFailed;
        out.message = "the start point is outside the bounds";
        return out;
      }
    VectorXd x = x0;
    out.points.push_back({x, PathPointKind::Start, -1});
    double h = o_.hinit;
    const double dir = o_.direction >= 0 ? 1.0 : -1.0;
    // The basis at the end of a step is the next step's (same point, same held
    // bounds): kept rather than computed again.
    MatrixXd Zend;
    bool reuse = false;
    for (int step = 0; step < o_.maxstep; ++step) {
      if (!held_.empty()) {
        const int k = releasable(x, dir);
        if (k >= 0) {
          held_.erase(held_.begin() + k);
          reuse = false;
        }
      }
      const MatrixXd Z = reuse ? Zend : tangentBasis(x);
      if (Z.cols() == 0) {
        out.reason = PathEnd::Corner;
        return out;
      }
      const VectorXd g = gradient(Z);
      const double gn = g.norm();
      if (gn <= o_.gradientTolerance) {
        out.points.back().kind = PathPointKind::Optimum;
        out.reason = PathEnd::Optimum;
        return out;
      }
      const VectorXd t = dir * g / gn;
      VectorXd y;
      int its = 0;
      while (!correct(x, t, Z, h, y, its)) {
        h *= 0.5;
        if (h < o_.hmin) {
          out.reason = PathEnd::StepTooSmall;
          return out;
        }
      }
      ++out.steps;
      // The step's end: the first bound crossing, if any.
      auto pointAt = [&](double hh, VectorXd& yy) {
        int dummy = 0;
        return correct(x, t, Z, hh, yy, dummy);
      };
      double hend = h;
      int boundHit = -1;
      double boundValue = 0.0;
      for (const auto& b : o_.bounds) {
        bool isHeld = false;
        for (const auto& hb : held_) isHeld = isHeld || hb.index == b.index;
        if (isHeld) continue;
        for (double v : {b.lower, b.upper}) {
          const double f0 = x(b.index) - v, f1 = y(b.index) - v;
          if (f0 == 0.0 || (f0 < 0.0) == (f1 < 0.0)) continue;
          VectorXd yb;
          double hb = h;
          auto phi = [&](double hh, VectorXd& yy, double& f) {
            if (!pointAt(hh, yy)) return false;
            f = yy(b.index) - v;
            return true;
          };
          if (locate(phi, 0.0, f0, h, f1, yb, hb) && hb < hend) {
            hend = hb;
            boundHit = b.index;
            boundValue = v;
          }
        }
      }
      VectorXd yend = y;
      if (boundHit >= 0 && !pointAt(hend, yend)) {
        out.reason = PathEnd::StepTooSmall;
        return out;
      }
      // An optimum inside the step: the projected gradient turns against t.
      auto psi = [&](const VectorXd& yy) { return dir * gradient(tangentBasis(yy)).dot(t); };
      Zend = tangentBasis(yend);
      const double psiEnd = dir * gradient(Zend).dot(t);
      double hopt = -1.0;
      bool stationary = false;
      VectorXd yopt;
      if (psiEnd <= 0.0) {
        auto phi = [&](double hh, VectorXd& yy, double& f) {
          if (!pointAt(hh, yy)) return false;
          f = psi(yy);
          return true;
        };
        if (!locate(phi, 0.0, gn * 1.0, hend, psiEnd, yopt, hopt)) {
          out.reason = PathEnd::StepTooSmall;
          return out;
        }
        hend = hopt;
        yend = yopt;
        Zend = tangentBasis(yopt);
        stationary = gradient(Zend).norm() <= std::max(o_.gradientTolerance, o_.optimumTolerance);
        boundHit = -1;  // the turn or optimum comes before any bound crossing
      }
      // Targets crossed before the step's end, in order.
      std::vector<std::pair<double, PathPoint>> found;
      for (const auto& tg : o_.targets) {
        const double f0 = x(tg.index) - tg.value, f1 = yend(tg.index) - tg.value;
        if (f0 == 0.0 || (f0 < 0.0) == (f1 < 0.0)) continue;
        VectorXd yt;
        double ht = 0.0;
        auto phi = [&](double hh, VectorXd& yy, double& f) {
          if (!pointAt(hh, yy)) return false;
          f = yy(tg.index) - tg.value;
          return true;
        };
        if (locate(phi, 0.0, f0, hend, f1, yt, ht)) found.push_back({ht, {yt, PathPointKind::Target, tg.index}});
      }
      std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
      for (auto& f : found) out.points.push_back(std::move(f.second));
      // Stationary on the face of a held bound that the free path would leave: not an optimum.
      if (stationary && !held_.empty() && releasable(yend, dir) >= 0) stationary = false;
      if (hopt >= 0.0 && stationary) {
        out.points.push_back({yend, PathPointKind::Optimum, o_.objective});
        out.reason = PathEnd::Optimum;
        return out;
      }
      if (hopt >= 0.0) h = std::max(o_.hmin, std::min(h, 2.0 * hopt));  // turning: shorter steps
      if (boundHit >= 0) {
        yend(boundHit) = boundValue;
        out.points.push_back({yend, PathPointKind::Bound, boundHit});
        if (boundHit == o_.objective) {
          out.reason = PathEnd::ObjectiveLimit;
          return out;
        }
        bool lower = false;
        for (const auto& b : o_.bounds) lower = lower || (b.index == boundHit && b.lower == boundValue);
        held_.push_back({boundHit, boundValue, lower});
      } else {
        out.points.push_back({yend, PathPointKind::Regular, -1});
      }
      reuse = boundHit < 0;
      x = yend;
      if (its <= 3) h = std::min(o_.hmax, 1.5 * h);
      else if (its >= 7) h *= 0.6;
    }
    out.reason = PathEnd::MaxSteps;
    return out;
  }

 private:
  ManifoldProblem& p_;
  const SteepestPathOptions& o_;
  int N_, m_;
  std::vector<Held> held_;
};

}  // namespace

SteepestPath traceSteepest(ManifoldProblem& problem, const Eigen::VectorXd& x0, const SteepestPathOptions& options) {
  if (x0.size() != problem.unknowns()) throw std::invalid_argument("traceSteepest: start vector has the wrong size");
  if (options.objective < 0 || options.objective >= problem.unknowns())
    throw std::invalid_argument("traceSteepest: objective index out of range");
  Path path(problem, options);
  return path.run(x0);
}

}  // namespace flaps::solvers
