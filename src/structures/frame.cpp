// Space-frame elements: see frame.h. Element matrices are the textbook cubic
// (Hermite) bending, linear axial and torsion interpolations, written here from
// their shape functions.
#include "flaps/structures/frame.h"

#include <cmath>
#include <vector>

#include "flaps/core/error.h"

namespace flaps::structures {

using Eigen::Index;
using Eigen::Matrix3d;
using Eigen::Vector3d;
using Mat12 = Eigen::Matrix<double, 12, 12>;

namespace {

// Rows are the local axes x (along the beam), y, z in basic coordinates.
Matrix3d localAxes(const Vector3d& a, const Vector3d& b, const Vector3d& up) {
  const Vector3d ex = (b - a).normalized();
  Vector3d ez = up - up.dot(ex) * ex;
  if (ez.norm() < 1e-9) throw Error("beam element: the reference vector is parallel to the beam");
  ez.normalize();
  const Vector3d ey = ez.cross(ex);
  Matrix3d R;
  R.row(0) = ex;
  R.row(1) = ey;
  R.row(2) = ez;
  return R;
}

Mat12 toBasic(const Mat12& local, const Matrix3d& R) {
  Mat12 T = Mat12::Zero();
  for (int k = 0; k < 4; ++k) T.block<3, 3>(3 * k, 3 * k) = R;
  return T.transpose() * local * T;
}

// Local freedom order: u v w rx ry rz at end 1, then at end 2.
void addBending(Mat12& m, int v1, int r1, int v2, int r2, const Eigen::Matrix4d& b) {
  const int idx[4] = {v1, r1, v2, r2};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) m(idx[i], idx[j]) += b(i, j);
}

}  // namespace

Mat12 beamStiffness(const Vector3d& a, const Vector3d& b, const Vector3d& up, const BeamSection& s) {
  const double L = (b - a).norm();
  if (!(L > 0)) throw Error("beam element of zero length");
  Mat12 k = Mat12::Zero();
  const double ea = s.E * s.A / L, gj = s.G * s.J / L;
  k(0, 0) = k(6, 6) = ea;
  k(0, 6) = k(6, 0) = -ea;
  k(3, 3) = k(9, 9) = gj;
  k(3, 9) = k(9, 3) = -gj;
  // Bending in the x-y plane (v, rz: rz = dv/dx) and the x-z plane (w, ry = -dw/dx).
  Eigen::Matrix4d bz, by;
  const double L2 = L * L;
  bz << 12, 6 * L, -12, 6 * L, 6 * L, 4 * L2, -6 * L, 2 * L2, -12, -6 * L, 12, -6 * L, 6 * L, 2 * L2, -6 * L, 4 * L2;
  by << 12, -6 * L, -12, -6 * L, -6 * L, 4 * L2, 6 * L, 2 * L2, -12, 6 * L, 12, 6 * L, -6 * L, 2 * L2, 6 * L, 4 * L2;
  addBending(k, 1, 5, 7, 11, s.E * s.Iz / (L2 * L) * bz);
  addBending(k, 2, 4, 8, 10, s.E * s.Iy / (L2 * L) * by);
  return toBasic(k, localAxes(a, b, up));
}

Mat12 beamMass(const Vector3d& a, const Vector3d& b, const Vector3d& up, const BeamSection& s, bool lumped) {
  const double L = (b - a).norm();
  if (!(L > 0)) throw Error("beam element of zero length");
  const double m = s.rho * s.A * L, ip = s.rho * s.J * L;
  Mat12 k = Mat12::Zero();
  if (lumped) {
    // Half the mass at each end; rotary inertia of half the beam about its end.
    for (int e = 0; e < 2; ++e) {
      for (int d = 0; d < 3; ++d) k(6 * e + d, 6 * e + d) = m / 2;
      k(6 * e + 3, 6 * e + 3) = ip / 2;
      k(6 * e + 4, 6 * e + 4) = k(6 * e + 5, 6 * e + 5) = m * L * L / 24;
    }
    return k;  // diagonal and isotropic per node: the same in any axes
  }
  k(0, 0) = k(6, 6) = m / 3;
  k(0, 6) = k(6, 0) = m / 6;
  k(3, 3) = k(9, 9) = ip / 3;
  k(3, 9) = k(9, 3) = ip / 6;
  Eigen::Matrix4d bz, by;
  const double L2 = L * L;
  bz << 156, 22 * L, 54, -13 * L, 22 * L, 4 * L2, 13 * L, -3 * L2, 54, 13 * L, 156, -22 * L, -13 * L, -3 * L2, -22 * L, 4 * L2;
  by << 156, -22 * L, 54, 13 * L, -22 * L, 4 * L2, -13 * L, -3 * L2, 54, -13 * L, 156, 22 * L, 13 * L, -3 * L2, 22 * L, 4 * L2;
  addBending(k, 1, 5, 7, 11, m / 420 * bz);
  addBending(k, 2, 4, 8, 10, m / 420 * by);
  return toBasic(k, localAxes(a, b, up));
}

FrameModel gridFrame(int nx, int ny, double dx, double dy, const BeamSection& s, double taper, bool clampRoot, bool lumped) {
  if (nx < 2 || ny < 1) throw Error("gridFrame: need at least 2 by 1 nodes");
  FrameModel f;
  auto number = [](int i, int j) { return int64_t(1000) * (i + 1) + (j + 1); };
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      db::Node p;
      p.number = number(i, j);
      p.x = i * dx;
      p.y = j * dy;
      f.nodes.nodes.push_back(p);
    }
  // Freedom numbering: node-major, root nodes dropped when clamped.
  std::vector<Index> first(size_t(nx * ny), -1);
  Index nf = 0;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      if (clampRoot && i == 0) continue;
      first[size_t(i * ny + j)] = nf;
      for (int d = 1; d <= 6; ++d) f.freedoms.freedoms.push_back({number(i, j), d});
      nf += 6;
    }
  std::vector<Eigen::Triplet<double>> kt, mt;
  const double span = (nx - 1) * dx;
  auto element = [&](int i1, int j1, int i2, int j2) {
    const Vector3d a(i1 * dx, j1 * dy, 0), b(i2 * dx, j2 * dy, 0);
    BeamSection e = s;
    const double scale = 1 - taper * 0.5 * (a.x() + b.x()) / span;
    e.A *= scale;
    e.Iy *= scale * scale;
    e.Iz *= scale * scale;
    e.J *= scale * scale;
    const Vector3d up(0, 0, 1);
    const Mat12 ke = beamStiffness(a, b, up, e), me = beamMass(a, b, up, e, lumped);
    const Index base[2] = {first[size_t(i1 * ny + j1)], first[size_t(i2 * ny + j2)]};
    for (int r = 0; r < 12; ++r) {
      const Index gr = base[r / 6];
      if (gr < 0) continue;
      for (int c = 0; c < 12; ++c) {
        const Index gc = base[c / 6];
        if (gc < 0) continue;
        kt.emplace_back(gr + r % 6, gc + c % 6, ke(r, c));
        if (me(r, c) != 0) mt.emplace_back(gr + r % 6, gc + c % 6, me(r, c));
      }
    }
  };
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      if (i + 1 < nx) element(i, j, i + 1, j);
      if (j + 1 < ny) element(i, j, i, j + 1);
    }
  f.K.resize(nf, nf);
  f.M.resize(nf, nf);
  f.K.setFromTriplets(kt.begin(), kt.end());
  f.M.setFromTriplets(mt.begin(), mt.end());
  // Symmetric to the last bit (the element products are symmetric to round-off).
  f.K = 0.5 * (f.K + SpMat(f.K.transpose()));
  f.M = 0.5 * (f.M + SpMat(f.M.transpose()));
  f.K.prune(0.0);
  f.M.prune(0.0);
  return f;
}

}  // namespace flaps::structures
