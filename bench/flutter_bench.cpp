// Neutral-stability (p-k style) tracking cost on synthetic n-dof models.
//
// Model (seeded, reproducible): M = I, K = diag(w_i^2) with w_i = 2 pi (2 + 1.5 i) rad/s,
// C = diag(2 * 0.01 * w_i), Q(p) = A0 + p A1 with A0 a dense real coupling matrix (not
// symmetric, so modes coalesce) and A1 = -a I + small dense part (aerodynamic damping).
// Actives vtas, freq, growth; vtas from 10 to 1000 in/s at rho = 1.1463e-7; the lowest
// `modes` roots are tracked. Printed: steps, Jacobian evaluations, cost per continuation step,
// total time serial and threaded (medians over repeats), and whether the threaded curves are
// bit-identical to the serial ones.
//
// usage: flutter_bench [repeats=3] [modes=8] [threads=2] [sizes...]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "flaps/solvers/flutter_tracker.h"

using namespace flaps::solvers;
using cd = std::complex<double>;

namespace {

PkFlutterMatrix model(int n) {
  std::mt19937 g(1234 + n);
  std::normal_distribution<double> z(0.0, 1.0);
  Eigen::MatrixXcd M = Eigen::MatrixXcd::Identity(n, n), C = Eigen::MatrixXcd::Zero(n, n),
                   K = Eigen::MatrixXcd::Zero(n, n), A0(n, n), A1(n, n);
  for (int i = 0; i < n; ++i) {
    const double w = 2 * M_PI * (2.0 + 1.5 * i);
    K(i, i) = w * w;
    C(i, i) = 2 * 0.01 * w;
  }
  const double rho = 1.1463e-7;
  // Scale so that dpress * |A0| is comparable with the stiffness near the top speed.
  const double qTop = 0.5 * rho * 600.0 * 600.0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double decay = 1.0 / (1.0 + std::abs(i - j));
      A0(i, j) = (i == j ? 0.0 : 0.3 * decay * z(g) * std::sqrt(K(i, i).real() * K(j, j).real()) / qTop);
      A1(i, j) = (i == j ? -1.0 : 0.05 * decay * z(g)) * 2.0 * 0.02 * std::sqrt(K(i, i).real()) * 600.0 / qTop;
    }
  AeroFunction aero = [A0, A1](cd p, Eigen::MatrixXcd& Q, Eigen::MatrixXcd& Qr, Eigen::MatrixXcd& Qi) {
    Q = A0 + p * A1;
    Qr = A1;
    Qi = cd(0, 1) * A1;
  };
  return PkFlutterMatrix(M, C, K, aero, rho);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

bool identical(const std::vector<FlutterCurve>& a, const std::vector<FlutterCurve>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].points.size() != b[i].points.size()) return false;
    for (size_t j = 0; j < a[i].points.size(); ++j)
      if (a[i].points[j].actives != b[i].points[j].actives || a[i].points[j].q != b[i].points[j].q) return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  const int modes = argc > 2 ? std::max(1, std::atoi(argv[2])) : 8;
  const int threads = argc > 3 ? std::max(1, std::atoi(argv[3])) : 2;
  std::vector<int> sizes;
  for (int i = 4; i < argc; ++i) sizes.push_back(std::atoi(argv[i]));
  if (sizes.empty()) sizes = {20, 50, 100, 200};

  std::printf("flutter_bench: %d repeats (median), lowest %d modes, %d threads\n", repeats, modes, threads);
  std::printf("%5s %6s %7s %8s %9s %12s %12s %12s %10s %9s\n", "n", "modes", "steps", "newton", "jacobians",
              "serial s", "threaded s", "ms/step", "speedup", "same");
  for (int n : sizes) {
    PkFlutterMatrix dm = model(n);
    auto starts = pkStartPoints(dm, 10.0, 0.0, 1e9);
    if (static_cast<int>(starts.size()) > modes) starts.resize(modes);
    FlutterTrackOptions o;
    o.velocityMin = 10.0;
    o.velocityMax = 1000.0;
    o.scales = Eigen::Vector3d(100.0, 100.0, 0.1);
    o.continuation.hmax = 0.5;
    o.continuation.eta = 1e-3;
    o.continuation.minstep = 20;
    o.targets.push_back({2, 0.0, {}});
    std::vector<double> ts, tt;
    std::vector<FlutterCurve> serial, threaded;
    for (int r = 0; r < repeats; ++r) {
      o.threads = 1;
      auto t0 = std::chrono::steady_clock::now();
      serial = trackFlutter(dm, starts, o);
      auto t1 = std::chrono::steady_clock::now();
      o.threads = threads;
      threaded = trackFlutter(dm, starts, o);
      auto t2 = std::chrono::steady_clock::now();
      ts.push_back(std::chrono::duration<double>(t1 - t0).count());
      tt.push_back(std::chrono::duration<double>(t2 - t1).count());
    }
    int steps = 0, newton = 0, jac = 0, targets = 0;
    for (const auto& c : serial) {
      steps += c.steps;
      newton += c.newtonIterations;
      jac += c.jacobianEvaluations;
      targets += static_cast<int>(c.targets.size());
    }
    const double s = median(ts), t = median(tt);
    std::printf("%5d %6zu %7d %8d %9d %12.4f %12.4f %12.3f %10.2f %9s\n", n, starts.size(), steps, newton, jac, s,
                t, steps > 0 ? 1e3 * s / steps : 0.0, t > 0 ? s / t : 0.0, identical(serial, threaded) ? "yes" : "NO");
    std::printf("      ends:");
    for (const auto& c : serial)
      std::printf(" mode %d %s at vtas %.1f (%d steps, %d rejected);", c.mode + 1, c.message.c_str(),
                  c.points.empty() ? 0.0 : c.points.back().actives(0), c.steps, c.rejectedSteps);
    std::printf("\n      growth=0 crossings found: %d;", targets);
    for (const auto& c : serial)
      for (const auto& p : c.targets) std::printf(" mode %d vtas %.2f freq %.3f;", c.mode + 1, p.actives(0), p.actives(1));
    std::printf("\n");
    std::fflush(stdout);
  }
  return 0;
}
