// bmfgc, sdgc, sdamp and element equations on small matrices worked by hand, and their
// derivatives through a chain of parameterizations against finite differences.
#include <cmath>

#include <gtest/gtest.h>

#include "flaps/core/error.h"
#include "flaps/parameterizations/element_ops.h"

using namespace flaps::parameterizations;
using Eigen::MatrixXcd;

namespace {
ParamMatrix constant(const MatrixXcd& m) {
  ParamMatrix p;
  p.value = m;
  return p;
}
MatrixXcd stiffness() {
  MatrixXcd K(3, 3);
  K << 4, 1, 0, 1, 9, 2, 0, 2, 16;
  return K;
}
const cplx I(0, 1);
}  // namespace

TEST(Elements, StructuralDampingByHand) {
  ParamMatrix K = constant(stiffness());
  ParamMatrix a = structuralDampingGc(K, {2}, 0.1, "d2");
  MatrixXcd ref(3, 3);
  ref << 4, 1.0 + 0.1 * I, 0, 1.0 + 0.1 * I, 9.0 + 0.9 * I, 2.0 + 0.2 * I, 0, 2.0 + 0.2 * I, 16;
  EXPECT_LT((a.value - ref).norm(), 1e-15);
  EXPECT_TRUE(a.isComplex);
  MatrixXcd dref(3, 3);
  dref << 0, I, 0, I, 9.0 * I, 2.0 * I, 0, 2.0 * I, 0;
  EXPECT_LT((a.deriv.at("d2") - dref).norm(), 1e-15);
  // A second sdgc on coordinate 3: the coupling term (2,3) takes the last damping only.
  ParamMatrix b = structuralDampingGc(a, {3}, 0.3, "d3");
  EXPECT_LT(std::abs(b.value(1, 2) - (2.0 + 0.6 * I)), 1e-15);
  EXPECT_LT(std::abs(b.value(2, 2) - (16.0 + 4.8 * I)), 1e-15);
  EXPECT_LT(std::abs(b.value(1, 1) - (9.0 + 0.9 * I)), 1e-15);
  EXPECT_EQ(b.deriv.at("d2")(1, 2), cplx(0.0));  // no longer depends on d2
  // sdamp afterwards multiplies again: (2 + 0.6i)(1 + 0.05i) = 1.97 + 0.7i
  ParamMatrix c = uniformStructuralDamping(b, 0.05);
  EXPECT_LT(std::abs(c.value(1, 2) - cplx(1.97, 0.7)), 1e-15);
  EXPECT_LT(std::abs(c.value(0, 0) - cplx(4.0, 0.2)), 1e-15);
  EXPECT_LT(std::abs(c.deriv.at("sdamp")(1, 2) - I * (2.0 + 0.6 * I)), 1e-15);
  // two coordinates in one list share a coefficient
  ParamMatrix both = structuralDampingGc(K, {1, 3}, 0.2, "d");
  EXPECT_LT(std::abs(both.value(0, 1) - (1.0 + 0.2 * I)), 1e-15);
  EXPECT_LT(std::abs(both.value(1, 1) - 9.0), 1e-15);
  EXPECT_THROW(structuralDampingGc(K, {4}, 0.1, "d"), flaps::Error);
  EXPECT_THROW(structuralDampingGc(K, {}, 0.1, "d"), flaps::Error);
}

TEST(Elements, BranchModeFrequencyByHand) {
  ParamMatrix K = constant(stiffness());
  MatrixXcd M(3, 3);
  M << 2, 0.1, 0, 0.1, 3, 0, 0, 0, 4;
  ParamMatrix Mp = constant(M);
  Mp.deriv["cg"] = MatrixXcd::Zero(3, 3);
  Mp.deriv["cg"](1, 1) = 0.5;  // dM22/dcg
  ParamMatrix k = branchModeFrequency(K, Mp, 2, 5.0, "freq2");
  EXPECT_EQ(k.value(1, 1), cplx(75.0));  // 5^2 * 3
  EXPECT_EQ(k.value(0, 1), cplx(1.0));   // the rest untouched
  EXPECT_EQ(k.deriv.at("freq2")(1, 1), cplx(30.0));  // 2 * 5 * 3
  EXPECT_EQ(k.deriv.at("cg")(1, 1), cplx(12.5));     // 25 * 0.5
  EXPECT_EQ(k.deriv.at("freq2")(0, 0), cplx(0.0));
  // The frequency of the uncoupled coordinate is omega: sqrt(K33/M33) after bmfgc on 3.
  ParamMatrix k3 = branchModeFrequency(K, constant(M), 3, 7.5, "f3");
  EXPECT_NEAR(std::sqrt(k3.value(2, 2).real() / M(2, 2).real()), 7.5, 1e-15);
  EXPECT_TRUE(hasCoupling(stiffness(), 2));
  EXPECT_FALSE(hasCoupling(MatrixXcd::Identity(3, 3), 2));
  EXPECT_THROW(branchModeFrequency(K, constant(MatrixXcd::Identity(2, 2)), 1, 1.0, "f"),
               flaps::Error);
  EXPECT_THROW(branchModeFrequency(K, constant(M), 0, 1.0, "f"), flaps::Error);
}

TEST(Elements, ElementEquation) {
  ParamMatrix K = constant(stiffness());
  K.deriv["fuel"] = MatrixXcd::Constant(3, 3, 1.0);
  // [3,5]-style assignment: [2,3] = 4 * [] with [] = 2, derivative wrt the element parameter
  ParamMatrix e = setElement(K, 2, 3, 8.0, {{"K[2,3]", 4.0}});
  EXPECT_EQ(e.value(1, 2), cplx(8.0));
  EXPECT_EQ(e.deriv.at("fuel")(1, 2), cplx(0.0));
  EXPECT_EQ(e.deriv.at("fuel")(2, 1), cplx(1.0));
  EXPECT_EQ(e.deriv.at("K[2,3]")(1, 2), cplx(4.0));
  EXPECT_THROW(setElement(K, 4, 1, 1.0, {}), flaps::Error);
}

TEST(Elements, ChainedDerivativesMatchFiniteDifferences) {
  // K(p) = K0 + p K1 (say an interpolated stiffness), then bmfgc(2, w), sdgc({1,2}, d),
  // sdgc({3}, d) again (same parameter), sdamp(g).
  MatrixXcd K0 = stiffness(), K1(3, 3), M(3, 3);
  K1 << 0.5, 0.2, 0.1, 0.2, -1, 0.3, 0.1, 0.3, 2;
  M << 2, 0.1, 0, 0.1, 3, 0, 0, 0, 4;
  auto pipeline = [&](double p, double w, double d, double g) {
    ParamMatrix K;
    K.value = K0 + p * K1;
    K.deriv["p"] = K1;
    ParamMatrix Mp = constant(M);
    ParamMatrix a = branchModeFrequency(K, Mp, 2, w, "w");
    a = structuralDampingGc(a, {1, 2}, d, "d");
    a = structuralDampingGc(a, {3}, d, "d");
    return uniformStructuralDamping(a, g, "g");
  };
  double x[4] = {0.7, 4.0, 0.08, 0.03};
  ParamMatrix r = pipeline(x[0], x[1], x[2], x[3]);
  const char* names[4] = {"p", "w", "d", "g"};
  const double h = 1e-6;
  for (int i = 0; i < 4; ++i) {
    double xp[4], xm[4];
    for (int j = 0; j < 4; ++j) xp[j] = xm[j] = x[j];
    xp[i] += h;
    xm[i] -= h;
    MatrixXcd fd = (pipeline(xp[0], xp[1], xp[2], xp[3]).value -
                    pipeline(xm[0], xm[1], xm[2], xm[3]).value) / (2 * h);
    EXPECT_LT((r.derivative(names[i]) - fd).norm(), 1e-7 * (1 + fd.norm())) << names[i];
  }
}
