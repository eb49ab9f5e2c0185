// Gyroscopic matrices (manual 4.4, eq. 4.5), quadratic and buckling eigenproblems.
#include <gtest/gtest.h>

#include <cmath>

#include "flaps/core/error.h"
#include "flaps/structures/eigen.h"
#include "flaps/structures/nodal.h"

namespace fs = flaps::structures;
using Eigen::MatrixXcd;
using Eigen::MatrixXd;

namespace {

struct Rotor {
  flaps::db::Nodes nodes;
  flaps::db::Freedoms freedoms;
  MatrixXd M, K;
};

// A rigid disk at node 7 on springs: translations m, k; tilts It, kt; spin Ip, kz.
Rotor rotor(double m, double k, double It, double kt, double Ip, double kz) {
  Rotor r;
  r.nodes.nodes.push_back({7, 1.0, 2.0, 3.0, 0, 0});
  for (int d = 1; d <= 6; ++d) r.freedoms.freedoms.push_back({7, d});
  r.M = Eigen::VectorXd((Eigen::VectorXd(6) << m, m, m, It, It, Ip).finished()).asDiagonal();
  r.K = Eigen::VectorXd((Eigen::VectorXd(6) << k, k, k, kt, kt, kz).finished()).asDiagonal();
  return r;
}

}  // namespace

TEST(Gyro, MatrixIsSkewAndFollowsTheSpin) {
  const Rotor r = rotor(1, 1, 1, 1, 1, 1);
  fs::SpinningBody b;
  b.node = 7;
  b.orient = Eigen::Vector3d(0, 2, 0);  // only the direction counts
  b.spin = -5;
  b.inertia = 3300;
  const MatrixXd G = fs::gyroscopicMatrix({b}, r.nodes, r.freedoms, {});
  EXPECT_EQ((G + G.transpose()).cwiseAbs().maxCoeff(), 0.0);
  // h = (0, -16500, 0); G = -[h x]: G(rx, rz) = -h_y ... the moment x' x h.
  const Eigen::Vector3d h(0, -16500, 0);
  const Eigen::Vector3d xdot(0.3, -0.2, 0.7);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(6);
  v.tail(3) = xdot;
  const Eigen::VectorXd Gv = G * v;
  const Eigen::Vector3d expect = xdot.cross(h);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(Gv(3 + k), expect(k), 1e-9);
  EXPECT_EQ(Gv.head(3).cwiseAbs().maxCoeff(), 0.0);
  // In a rotated displacement system, h is expressed in it.
  Rotor rr = r;
  rr.nodes.nodes[0].coordSystem = 5;
  flaps::db::CoordSystem cs;
  cs.number = 5;
  cs.axes = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix().transpose();
  const MatrixXd Gl = fs::gyroscopicMatrix({b}, rr.nodes, rr.freedoms, {cs});
  const MatrixXd R = cs.axes;
  EXPECT_LT((Gl.bottomRightCorner(3, 3) - R * G.bottomRightCorner(3, 3) * R.transpose()).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Gyro, SpinningRotorWhirlMatchesClosedForm) {
  const double m = 10, k = 4e4, It = 2, kt = 5e4, Ip = 3, kz = 1e4, spin = 100;
  const Rotor r = rotor(m, k, It, kt, Ip, kz);
  fs::SpinningBody b;
  b.node = 7;
  b.orient = Eigen::Vector3d(0, 0, 1);
  b.spin = spin;
  b.inertia = Ip;
  const MatrixXd G = fs::gyroscopicMatrix({b}, r.nodes, r.freedoms, {});
  const auto q = fs::quadraticDense(r.M.cast<std::complex<double>>(), G.cast<std::complex<double>>(),
                                    r.K.cast<std::complex<double>>());
  ASSERT_EQ(q.s.size(), 6);
  // It w^2 -/+ Ip spin w - kt = 0: forward (+) and backward (-) whirl.
  const double disc = std::sqrt(Ip * Ip * spin * spin + 4 * It * kt);
  const double wf = (Ip * spin + disc) / (2 * It), wb = (-Ip * spin + disc) / (2 * It);
  std::vector<double> expect = {wb, std::sqrt(k / m), std::sqrt(k / m), std::sqrt(k / m), std::sqrt(kz / Ip), wf};
  std::sort(expect.begin(), expect.end());
  for (int j = 0; j < 6; ++j) {
    EXPECT_LT(std::fabs(q.s(j).real()), 1e-9 * expect[size_t(j)]) << j;
    EXPECT_NEAR(q.s(j).imag() / expect[size_t(j)], 1.0, 1e-12) << j;
  }
  // The forward whirl turns with the spin: ry = -i rx for x = Re(q e^{i w t}), i.e.
  // the tilt vector rotates counter-clockwise about +z.
  for (int j = 0; j < 6; ++j)
    if (std::fabs(q.s(j).imag() - wf) < 1e-6 * wf) {
      EXPECT_NEAR(std::abs(q.q(4, j) / q.q(3, j) - std::complex<double>(0, -1)), 0.0, 1e-9);
    } else if (std::fabs(q.s(j).imag() - wb) < 1e-6 * wb) {
      EXPECT_NEAR(std::abs(q.q(4, j) / q.q(3, j) - std::complex<double>(0, 1)), 0.0, 1e-9);
    }
  // The same in modal coordinates: Phi' G Phi with the non-spinning modes.
  fs::VibrationOptions o;
  o.nmodes = 6;
  const auto v = fs::vibrationDense(r.K, r.M, o);
  const MatrixXd Gm = v.phi.transpose() * G * v.phi;
  const auto qm = fs::quadraticDense(MatrixXcd::Identity(6, 6), Gm.cast<std::complex<double>>(),
                                     MatrixXd(v.lambda.asDiagonal()).cast<std::complex<double>>());
  for (int j = 0; j < 6; ++j) EXPECT_NEAR(qm.s(j).imag() / expect[size_t(j)], 1.0, 1e-12) << j;
}

TEST(Gyro, NodeWithoutRotationsIsAnError) {
  Rotor r = rotor(1, 1, 1, 1, 1, 1);
  r.freedoms.freedoms.resize(4);  // tx ty tz rx
  fs::SpinningBody b;
  b.node = 7;
  b.orient = Eigen::Vector3d(0, 0, 1);
  try {
    fs::gyroscopicMatrix({b}, r.nodes, r.freedoms, {});
    FAIL();
  } catch (const flaps::Error& e) {
    EXPECT_NE(std::string(e.what()).find("rotation ry is not a freedom"), std::string::npos) << e.what();
  }
  b.node = 8;
  EXPECT_THROW(fs::gyroscopicMatrix({b}, r.nodes, r.freedoms, {}), flaps::Error);
  b.node = 7;
  b.orient.setZero();
  EXPECT_THROW(fs::gyroscopicMatrix({b}, r.nodes, r.freedoms, {}), flaps::Error);
}

TEST(Quadratic, DampedOscillatorsMatchClosedForm) {
  // Uncoupled m s^2 + c s + k with zeta < 1 and one overdamped: s = -zeta w +/- i w sqrt(1 - zeta^2).
  Eigen::VectorXd m(3), c(3), k(3);
  m << 2, 1, 3;
  c << 0.4, 30, 1.2;
  k << 800, 100, 2700;
  const auto r = fs::quadraticDense(MatrixXd(m.asDiagonal()).cast<std::complex<double>>(),
                                    MatrixXd(c.asDiagonal()).cast<std::complex<double>>(),
                                    MatrixXd(k.asDiagonal()).cast<std::complex<double>>());
  // Two real roots from the overdamped one (-15 +/- sqrt(125)), two upper-half roots.
  ASSERT_EQ(r.s.size(), 4);
  EXPECT_NEAR(r.s(0).real(), -15 - std::sqrt(125.0), 1e-9);
  EXPECT_NEAR(r.s(1).real(), -15 + std::sqrt(125.0), 1e-9);
  for (int j : {0, 2}) {
    const double w = std::sqrt(k(j) / m(j)), z = c(j) / (2 * std::sqrt(k(j) * m(j)));
    bool found = false;
    for (int i = 0; i < r.s.size(); ++i)
      if (std::abs(r.s(i) - std::complex<double>(-z * w, w * std::sqrt(1 - z * z))) < 1e-9 * w) found = true;
    EXPECT_TRUE(found) << j;
  }
  // Residual of every root on the quadratic.
  for (int i = 0; i < r.s.size(); ++i) {
    const std::complex<double> s = r.s(i);
    const Eigen::VectorXcd res = (s * s * m.cast<std::complex<double>>().asDiagonal() * r.q.col(i)) +
                                 s * (c.cast<std::complex<double>>().asDiagonal() * r.q.col(i)).eval() +
                                 (k.cast<std::complex<double>>().asDiagonal() * r.q.col(i)).eval();
    EXPECT_LT(res.norm(), 1e-9 * k.maxCoeff());
  }
}

TEST(Buckling, LoadFactorsMakeTheStiffnessSingular) {
  // A random definite K and an indefinite geometric stiffness.
  const int n = 12;
  MatrixXd A = MatrixXd::Random(n, n), B = MatrixXd::Random(n, n);
  const MatrixXd K = A * A.transpose() + n * MatrixXd::Identity(n, n);
  const MatrixXd Kg = B + B.transpose();
  const auto r = fs::bucklingDense(K, Kg, 3);
  ASSERT_EQ(r.lambda.size(), 3);
  // Independent: Eigen's generalized solver on -Kg x = mu K x.
  Eigen::GeneralizedSelfAdjointEigenSolver<MatrixXd> es(-Kg, K);
  std::vector<double> pos;
  for (int i = 0; i < n; ++i)
    if (es.eigenvalues()(i) > 0) pos.push_back(1 / es.eigenvalues()(i));
  std::sort(pos.begin(), pos.end());
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(r.lambda(j) / pos[size_t(j)], 1.0, 1e-10);
    EXPECT_GT(r.lambda(j), 0);
    EXPECT_LT((K * r.phi.col(j) + r.lambda(j) * Kg * r.phi.col(j)).norm(), 1e-9 * K.norm());
  }
}

TEST(Modes, LocalSystemsRotateTranslationsAndRotations) {
  // Two nodes, one in a rotated system: its rigid-body rows are the basic ones rotated,
  // and transformModes goes there and back.
  flaps::db::Nodes nodes;
  nodes.nodes.push_back({1, 0.0, 0.0, 0.0, 0, 0});
  nodes.nodes.push_back({2, 10.0, 2.0, -1.0, 4, 0});
  flaps::db::Freedoms fr;
  for (int n = 1; n <= 2; ++n)
    for (int d = 1; d <= 6; ++d) fr.freedoms.push_back({n, d});
  flaps::db::CoordSystem cs;
  cs.number = 4;
  cs.axes = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, -1, 0.5).normalized()).toRotationMatrix();
  flaps::db::Nodes basicNodes = nodes;
  basicNodes.nodes[1].coordSystem = 0;
  const Eigen::Vector3d ref(1, 2, 3);
  const MatrixXd rbBasic = fs::rigidBodyModes(basicNodes, fr, {}, ref);
  const MatrixXd rbLocal = fs::rigidBodyModes(nodes, fr, {cs}, ref);
  // Node 2's translation under rotation theta about x through ref: theta x (p - ref).
  EXPECT_NEAR(rbBasic(7, 3), -(-1.0 - 3.0), 1e-14);  // ty from rx: (e_x x (9, 0, -4))_y = 4
  EXPECT_NEAR(rbBasic(8, 3), 0.0, 1e-14);           // tz from rx: (e_x x arm)_z = arm_y = 0
  const MatrixXd moved = fs::transformModes(rbBasic, nodes, fr, {cs}, true);
  EXPECT_LT((moved - rbLocal).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_LT((moved.topRows(6) - rbBasic.topRows(6)).cwiseAbs().maxCoeff(), 0.0 + 1e-300);
  const MatrixXd back = fs::transformModes(moved, nodes, fr, {cs}, false);
  EXPECT_LT((back - rbBasic).cwiseAbs().maxCoeff(), 1e-13);
  // An incomplete triple at a node in a local system is an error.
  flaps::db::Freedoms partial = fr;
  partial.freedoms.erase(partial.freedoms.begin() + 7);  // node 2 ty
  EXPECT_THROW(fs::transformModes(MatrixXd::Zero(11, 6), nodes, partial, {cs}, true), flaps::Error);
  // An unknown coordinate system.
  EXPECT_THROW(fs::rigidBodyModes(nodes, fr, {}, ref), flaps::Error);
}

TEST(Buckling, CantileverColumnMatchesEuler) {
  // A cantilever column of 40 cubic beam elements (lateral w and slope per node, clamped at
  // the root) under an axial compression P: K the bending stiffness, Kg the geometric
  // stiffness of a unit compressive load (consistent, from the same cubic shapes).
  // The load factors are P_k = (2k - 1)^2 pi^2 EI / (4 L^2).
  const int ne = 40;
  const double L = 100, EI = 2.5e6, le = L / ne;
  const int n = 2 * ne;
  MatrixXd K = MatrixXd::Zero(n, n), Kg = MatrixXd::Zero(n, n);
  Eigen::Matrix4d ke, kg;
  const double l2 = le * le;
  ke << 12, 6 * le, -12, 6 * le, 6 * le, 4 * l2, -6 * le, 2 * l2, -12, -6 * le, 12, -6 * le, 6 * le, 2 * l2, -6 * le, 4 * l2;
  ke *= EI / (l2 * le);
  kg << 36, 3 * le, -36, 3 * le, 3 * le, 4 * l2, -3 * le, -l2, -36, -3 * le, 36, -3 * le, 3 * le, -l2, -3 * le, 4 * l2;
  kg *= -1.0 / (30 * le);  // compression softens: K + lambda Kg
  for (int e = 0; e < ne; ++e)
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) {
        const int ga = 2 * e + a - 2, gb = 2 * e + b - 2;  // node 0 (the root) is clamped
        if (ga < 0 || gb < 0) continue;
        K(ga, gb) += ke(a, b);
        Kg(ga, gb) += kg(a, b);
      }
  const auto r = fs::bucklingDense(K, Kg, 3);
  ASSERT_EQ(r.lambda.size(), 3);
  for (int k = 1; k <= 3; ++k) {
    const double euler = std::pow((2 * k - 1) * M_PI, 2) * EI / (4 * L * L);
    EXPECT_NEAR(r.lambda(k - 1) / euler, 1.0, 2e-6 * k * k) << k;
  }
  // A geometric stiffness that does not match the stiffness is an error naming both.
  try {
    fs::bucklingDense(K, MatrixXd::Zero(3, 3), 1, "stiffness 'K'", "geometric stiffness 'KG'");
    FAIL();
  } catch (const flaps::Error& e) {
    EXPECT_NE(std::string(e.what()).find("stiffness 'K' has 80 freedoms but geometric stiffness 'KG' has 3"), std::string::npos)
        << e.what();
  }
}
