// Mode motion (8.4.3): nodal shapes, connectivity, frames.
#include "flaps/visualization/animode.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace flaps::visualization {

namespace {

std::unordered_map<long, int> indexOfNodes(const ModeModel& m) {
  std::unordered_map<long, int> idx;
  const int n = static_cast<int>(m.nodes.rows());
  if (!m.nodeIds.empty() && static_cast<int>(m.nodeIds.size()) != n)
    throw Error("animated mode: " + std::to_string(m.nodeIds.size()) + " node numbers for " +
                std::to_string(n) + " nodes");
  for (int k = 0; k < n; ++k) {
    const long id = m.nodeIds.empty() ? k + 1 : m.nodeIds[static_cast<size_t>(k)];
    if (!idx.emplace(id, k).second) throw Error("animated mode: node " + std::to_string(id) + " appears twice");
  }
  return idx;
}

}  // namespace

Eigen::MatrixX3cd nodalShape(const Eigen::MatrixXd& phi, const Eigen::VectorXcd& q,
                             const std::vector<Freedom>& freedoms, const std::vector<long>& nodeIds) {
  if (phi.cols() != q.size())
    throw Error("modes matrix has " + std::to_string(phi.cols()) + " columns but there are " +
                std::to_string(q.size()) + " generalized coordinates");
  if (static_cast<size_t>(phi.rows()) != freedoms.size())
    throw Error("modes matrix has " + std::to_string(phi.rows()) + " rows but there are " +
                std::to_string(freedoms.size()) + " freedoms");
  std::unordered_map<long, int> idx;
  for (size_t k = 0; k < nodeIds.size(); ++k) idx.emplace(nodeIds[k], static_cast<int>(k));
  const Eigen::VectorXcd x = phi.cast<std::complex<double>>() * q;
  Eigen::MatrixX3cd u = Eigen::MatrixX3cd::Zero(static_cast<Eigen::Index>(nodeIds.size()), 3);
  for (size_t k = 0; k < freedoms.size(); ++k) {
    const auto& f = freedoms[k];
    if (f.dof < 1 || f.dof > 6) throw Error("freedom " + std::to_string(k + 1) + ": direction must be 1..6");
    auto it = idx.find(f.node);
    if (it == idx.end() || f.dof > 3) continue;
    u(it->second, f.dof - 1) += x(static_cast<Eigen::Index>(k));
  }
  return u;
}

std::vector<std::pair<int, int>> connectivitySegments(const ModeModel& m) {
  const auto idx = indexOfNodes(m);
  std::vector<std::pair<int, int>> seg;
  int prev = -1;
  for (long id : m.connectivity) {
    if (id == 0) { prev = -1; continue; }
    auto it = idx.find(id);
    if (it == idx.end()) throw Error("connectivity names node " + std::to_string(id) + ", which is not in the model");
    if (prev >= 0 && prev != it->second) seg.emplace_back(prev, it->second);
    prev = it->second;
  }
  return seg;
}

Eigen::MatrixX3d displacement(const ModeModel& m, double t) {
  if (m.shape.rows() != m.nodes.rows())
    throw Error("animated mode: the shape has " + std::to_string(m.shape.rows()) + " rows for " +
                std::to_string(m.nodes.rows()) + " nodes");
  const std::complex<double> e = std::exp(std::complex<double>(m.sigma, m.omega) * t);
  return (m.shape * e).real();
}

namespace {

// The unscaled displacement of frame k (see the header for omega = 0).
Eigen::MatrixX3d frameDisplacement(const ModeModel& m, int k, int frames) {
  const double phase = 2 * M_PI * k / frames;
  if (m.omega != 0) return displacement(m, phase / std::fabs(m.omega));
  if (m.shape.rows() != m.nodes.rows()) return displacement(m, 0);  // throws the size error
  return (m.shape * std::polar(1.0, phase)).real();
}

void checkOptions(const AnimationOptions& o) {
  if (o.frames < 1 || o.frames > 1000) throw Error("animated mode: frames must be 1..1000");
  if (o.width < 16 || o.height < 16 || o.width > 8192 || o.height > 8192)
    throw Error("animated mode: image size out of range");
  if (!std::isfinite(o.scale) || o.scale < 0) throw Error("animated mode: scale must be >= 0");
}

}  // namespace

double animationScale(const ModeModel& m, const AnimationOptions& opt) {
  checkOptions(opt);
  if (opt.scale > 0) return opt.scale;
  if (m.nodes.rows() == 0) return 1;
  const double diag = (m.nodes.colwise().maxCoeff() - m.nodes.colwise().minCoeff()).norm();
  double amp = 0;
  for (int k = 0; k < opt.frames; ++k)
    amp = std::max(amp, frameDisplacement(m, k, opt.frames).rowwise().norm().maxCoeff());
  if (!(amp > 0) || !std::isfinite(amp)) return 1;
  return 0.1 * (diag > 0 ? diag : 1) / amp;
}

std::vector<Eigen::MatrixX3d> animationFrames(const ModeModel& m, const AnimationOptions& opt) {
  const double s = animationScale(m, opt);
  std::vector<Eigen::MatrixX3d> out;
  for (int k = 0; k < opt.frames; ++k) out.push_back(m.nodes + s * frameDisplacement(m, k, opt.frames));
  return out;
}

}  // namespace flaps::visualization
