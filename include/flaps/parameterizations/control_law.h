// ABCD control laws as a parameterized matrix (manual 6.2, appendix C, file format appendix D).
//
// The control law x' = A x + B G u, y = H C x + H D G u (C.3, C.4) is coupled to the
// structure through u = S Psi q (C.9) and f = KE y (C.11). The parameterized matrix is T-bar of
// eq. C.18, of order ne + ns (generalized coordinates, then control states):
//     T = [ -KE H D G S Psi    -KE H C  ]
//         [  B G S Psi          A(s,x) - s I ]
// with
//     G = diag(igain_i e^(i iphase_i) e^(-s tin_i)),   H = diag(ogain_j e^(i ophase_j) e^(-s tout_j)),
//     S = diag(s^e_i)   (e_i = 0, 1, 2: displacement, velocity, acceleration inputs),
//     A(s,x)_kl = A_kl(x) exp(-s t_kl), t_kl the sum of the internal delays acting on kl (C.7).
// Phases are in radians (internal units). A_kl(x) is the file's piecewise cubic in the named
// parameter for interpolated elements, the file's value otherwise. Outside the breakpoints the
// interpolated elements are held with appendix F's smoothed transition (see spline.h). With
// smooth > 0 (6.2.1) each interpolated element is replaced by a smoothing spline (spline.h)
// through the file spline's values at the breakpoints; smooth = 0 uses the file's
// coefficients exactly.
//
// KE is supplied by the caller: either the ke matrix itself or K E with the current, possibly
// parameterized, stiffness K (the e option). T is linear in KE, so derivatives through K are
// dTdKE(state, dKE). All derivatives are analytic; T is analytic in s.
#pragma once

#include <vector>

#include <Eigen/Dense>

#include "flaps/core/xdr.h"
#include "flaps/formats/abcd.h"
#include "flaps/parameterizations/param_matrix.h"
#include "flaps/parameterizations/spline.h"

namespace flaps::parameterizations {

struct ControlLawState {
  cplx s = 0.0;          // characteristic exponent
  double x = 0.0;        // the value of the A-interpolation parameter (AbcdData::parameter)
  Eigen::VectorXd igain, iphase;  // ni each (size 1: one value for all inputs)
  Eigen::VectorXd ogain, ophase;  // no each (size 1: one value for all outputs)
  Eigen::MatrixXcd KE;            // ne x no
};

struct ControlLawValue {
  Eigen::MatrixXcd T, dTds, dTdx;
  // One derivative per input (output) channel; when a single gain or phase was given for all
  // channels its derivative is the sum of these.
  std::vector<Eigen::MatrixXcd> dIgain, dIphase, dOgain, dOphase;
};

class ControlLaw {
 public:
  ControlLaw() = default;
  // psi is ni x ne: the sensors' displacements in terms of the generalized coordinates.
  ControlLaw(formats::AbcdData data, Eigen::MatrixXcd psi, double smooth = 0.0,
             double transition = -1.0);

  int ne() const { return static_cast<int>(psi_.cols()); }
  int ns() const { return data_.ns; }
  int ni() const { return data_.ni; }
  int no() const { return data_.no; }
  const formats::AbcdData& data() const { return data_; }
  const Eigen::MatrixXcd& psi() const { return psi_; }

  // A(s, x) of C.7 and its derivatives with respect to s and x (either may be null).
  Eigen::MatrixXcd aMatrix(cplx s, double x, Eigen::MatrixXcd* dAds = nullptr,
                           Eigen::MatrixXcd* dAdx = nullptr) const;
  // A_kl(x) without delays, and its slope.
  Eigen::MatrixXd aReal(double x, Eigen::MatrixXd* dAdx = nullptr) const;

  ControlLawValue evaluate(const ControlLawState& st) const;
  // dT for a change dKE of KE (T is linear in KE).
  Eigen::MatrixXcd dTdKE(const ControlLawState& st, const Eigen::MatrixXcd& dKE) const;

  void write(xdr::Writer& w) const;
  static ControlLaw read(xdr::Reader& r);

 private:
  void build();
  void check(const ControlLawState& st) const;
  formats::AbcdData data_;
  Eigen::MatrixXcd psi_;
  double smooth_ = 0.0, transition_ = -1.0;
  Eigen::MatrixXd delaySum_;  // t_kl of C.7
  // smoothing: B-spline coefficients per interpolated element (columns)
  SplineAxis smoothAxis_;
  Eigen::MatrixXd smoothCoef_;
  double wLow_ = 0, wHigh_ = 0;
};

void writeAbcd(xdr::Writer& w, const formats::AbcdData& a);
formats::AbcdData readAbcdRecord(xdr::Reader& r);

}  // namespace flaps::parameterizations
