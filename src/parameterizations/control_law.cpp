// ABCD control-law matrix T of eq. C.18 and its analytic derivatives.
#include "flaps/parameterizations/control_law.h"

#include <algorithm>
#include <cmath>

#include "flaps/core/error.h"
#include "flaps/parameterizations/spline.h"

namespace flaps::parameterizations {

using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using Eigen::VectorXcd;

namespace {

// The file's piecewise cubic (Matlab pp form) at x inside the breakpoints.
void ppEval(const std::vector<double>& xb, const MatrixXd& c, double x, double& f, double& df) {
  const int nint = static_cast<int>(xb.size()) - 1;
  int i = static_cast<int>(std::upper_bound(xb.begin(), xb.end(), x) - xb.begin()) - 1;
  i = std::clamp(i, 0, nint - 1);
  double d = x - xb[i];
  f = ((c(i, 0) * d + c(i, 1)) * d + c(i, 2)) * d + c(i, 3);
  df = (3.0 * c(i, 0) * d + 2.0 * c(i, 1)) * d + c(i, 2);
}

// One channel's gain: gain e^(i phase) e^(-s delay), picking the shared value when one is given.
double pick(const Eigen::VectorXd& v, int i) { return v.size() == 1 ? v(0) : v(i); }

}  // namespace

ControlLaw::ControlLaw(formats::AbcdData data, MatrixXcd psi, double smooth, double transition)
    : data_(std::move(data)), psi_(std::move(psi)), smooth_(smooth), transition_(transition) {
  build();
}

void ControlLaw::build() {
  const auto& a = data_;
  if (a.ns < 1 || a.ni < 1 || a.no < 1) throw Error("abcd: empty control law");
  if (a.A.rows() != a.ns || a.A.cols() != a.ns || a.B.rows() != a.ns || a.B.cols() != a.ni ||
      a.C.rows() != a.no || a.C.cols() != a.ns || a.D.rows() != a.no || a.D.cols() != a.ni)
    throw Error("abcd: A, B, C, D do not match ns, ni, no");
  if (static_cast<int>(a.inputDelay.size()) != a.ni ||
      static_cast<int>(a.sExponent.size()) != a.ni ||
      static_cast<int>(a.outputDelay.size()) != a.no)
    throw Error("abcd: delays or exponents do not match the number of inputs and outputs");
  if (a.coef.size() != a.interpolated.size())
    throw Error("abcd: spline coefficients do not match the interpolated elements");
  if (!a.interpolated.empty() && a.breakpoints.size() < 2)
    throw Error("abcd: interpolated elements need at least 2 breakpoints");
  for (const auto& c : a.coef)
    if (c.rows() != static_cast<Eigen::Index>(a.breakpoints.size()) - 1 || c.cols() != 4)
      throw Error("abcd: spline coefficients have the wrong shape");
  for (size_t i = 1; i < a.breakpoints.size(); ++i)
    if (!(a.breakpoints[i] > a.breakpoints[i - 1]))
      throw Error("abcd: breakpoints must be strictly increasing");
  auto inRange = [&](const formats::AbcdElement& e) {
    return e.row >= 0 && e.row < a.ns && e.col >= 0 && e.col < a.ns;
  };
  for (const auto& e : a.interpolated)
    if (!inRange(e)) throw Error("abcd: interpolated element outside A");
  for (int e : a.sExponent)
    if (e < 0 || e > 2) throw Error("abcd: an exponent of s is not 0, 1 or 2");
  for (double t : a.inputDelay)
    if (!(t >= 0.0)) throw Error("abcd: negative input time delay");
  for (double t : a.outputDelay)
    if (!(t >= 0.0)) throw Error("abcd: negative output time delay");
  if (psi_.rows() != a.ni)
    throw Error("abcd: psi has " + std::to_string(psi_.rows()) + " rows; the control law in " +
                a.source + " has " + std::to_string(a.ni) + " inputs");
  if (psi_.cols() < 1) throw Error("abcd: psi has no columns");
  if (!std::isfinite(smooth_) || smooth_ < 0.0)
    throw Error("abcd: the smoothing factor must be zero or positive");
  delaySum_ = MatrixXd::Zero(a.ns, a.ns);
  for (const auto& d : a.internalDelays)
    for (const auto& e : d.elements) {
      if (!inRange(e)) throw Error("abcd: delayed element outside A");
      delaySum_(e.row, e.col) += d.delay;
    }
  // Transition widths: the end intervals unless given.
  const auto& xb = a.breakpoints;
  if (xb.size() >= 2) {
    wLow_ = transition_ >= 0 ? transition_ : xb[1] - xb[0];
    wHigh_ = transition_ >= 0 ? transition_ : xb[xb.size() - 1] - xb[xb.size() - 2];
  }
  smoothCoef_.resize(0, 0);
  if (smooth_ > 0.0 && !a.interpolated.empty()) {
    smoothAxis_ = SplineAxis(xb, {3, smooth_, transition_});
    const SplineAxis& ax = smoothAxis_;
    MatrixXd Y(xb.size(), a.interpolated.size());
    for (size_t k = 0; k < a.interpolated.size(); ++k)
      for (size_t i = 0; i < xb.size(); ++i) {
        double f, df;
        ppEval(xb, a.coef[k], xb[i], f, df);
        Y(i, k) = f;
      }
    smoothCoef_ = ax.dataToCoef() * Y;
  }
}

MatrixXd ControlLaw::aReal(double x, MatrixXd* dAdx) const {
  const auto& a = data_;
  MatrixXd A = a.A;
  if (dAdx) *dAdx = MatrixXd::Zero(a.ns, a.ns);
  if (a.interpolated.empty()) return A;
  const auto& xb = a.breakpoints;
  if (smooth_ > 0.0) {
    SplineAxis::Basis b;
    smoothAxis_.basis(x, b);
    for (size_t k = 0; k < a.interpolated.size(); ++k) {
      const auto& e = a.interpolated[k];
      auto c = smoothCoef_.col(static_cast<Eigen::Index>(k)).segment(b.first, b.value.size());
      A(e.row, e.col) = b.value.dot(c);
      if (dAdx) (*dAdx)(e.row, e.col) = b.slope.dot(c);
    }
    return A;
  }
  // Outside the breakpoints: f(end) + phi(t) f'(end) (appendix F), mirrored below.
  double xe = std::clamp(x, xb.front(), xb.back());
  double phi = 0, dphi = 1, sign = 1;
  if (x > xb.back()) {
    endTransition(x - xb.back(), wHigh_, phi, dphi);
  } else if (x < xb.front()) {
    endTransition(xb.front() - x, wLow_, phi, dphi);
    sign = -1;
  }
  for (size_t k = 0; k < a.interpolated.size(); ++k) {
    const auto& e = a.interpolated[k];
    double f, df;
    ppEval(xb, a.coef[k], xe, f, df);
    A(e.row, e.col) = f + sign * phi * df;
    if (dAdx) (*dAdx)(e.row, e.col) = dphi * df;
  }
  return A;
}

MatrixXcd ControlLaw::aMatrix(cplx s, double x, MatrixXcd* dAds, MatrixXcd* dAdx) const {
  MatrixXd dx;
  MatrixXd Ar = aReal(x, dAdx ? &dx : nullptr);
  const int n = data_.ns;
  MatrixXcd A(n, n);
  if (dAds) dAds->resize(n, n);
  if (dAdx) dAdx->resize(n, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      double t = delaySum_(i, j);
      cplx e = t != 0.0 ? std::exp(-s * t) : cplx(1.0);
      A(i, j) = Ar(i, j) * e;
      if (dAds) (*dAds)(i, j) = -t * A(i, j);
      if (dAdx) (*dAdx)(i, j) = dx(i, j) * e;
    }
  return A;
}

void ControlLaw::check(const ControlLawState& st) const {
  auto size = [](const Eigen::VectorXd& v, int n, const char* what) {
    if (v.size() != 1 && v.size() != n)
      throw Error(std::string("abcd: ") + what + " needs 1 or " + std::to_string(n) +
                  " values, " + std::to_string(v.size()) + " given");
  };
  size(st.igain, ni(), "igain");
  size(st.iphase, ni(), "iphase");
  size(st.ogain, no(), "ogain");
  size(st.ophase, no(), "ophase");
  if (st.KE.rows() != ne() || st.KE.cols() != no())
    throw Error("abcd: the KE (or K E) matrix is " + std::to_string(st.KE.rows()) + "x" +
                std::to_string(st.KE.cols()) + "; " + std::to_string(ne()) + "x" +
                std::to_string(no()) + " expected (generalized coordinates x outputs)");
}

ControlLawValue ControlLaw::evaluate(const ControlLawState& st) const {
  check(st);
  const auto& a = data_;
  const int NE = ne(), NS = ns(), NI = ni(), NO = no();
  const cplx I(0.0, 1.0);
  const cplx s = st.s;
  // Channel factors and their s-derivatives.
  VectorXcd g(NI), dg(NI), unitG(NI), sig(NI), dsig(NI);
  for (int i = 0; i < NI; ++i) {
    unitG(i) = std::exp(I * pick(st.iphase, i)) * std::exp(-s * a.inputDelay[i]);
    g(i) = pick(st.igain, i) * unitG(i);
    dg(i) = -a.inputDelay[i] * g(i);
    int e = a.sExponent[i];
    sig(i) = e == 0 ? cplx(1.0) : e == 1 ? s : s * s;
    dsig(i) = e == 0 ? cplx(0.0) : e == 1 ? cplx(1.0) : 2.0 * s;
  }
  VectorXcd h(NO), dh(NO), unitH(NO);
  for (int j = 0; j < NO; ++j) {
    unitH(j) = std::exp(I * pick(st.ophase, j)) * std::exp(-s * a.outputDelay[j]);
    h(j) = pick(st.ogain, j) * unitH(j);
    dh(j) = -a.outputDelay[j] * h(j);
  }
  const MatrixXcd Bc = a.B.cast<cplx>(), Cc = a.C.cast<cplx>(), Dc = a.D.cast<cplx>();
  MatrixXcd X = (g.cwiseProduct(sig)).asDiagonal() * psi_;  // G S Psi
  MatrixXcd Xs = (dg.cwiseProduct(sig) + g.cwiseProduct(dsig)).asDiagonal() * psi_;
  MatrixXcd KEH = st.KE * h.asDiagonal();
  MatrixXcd KEHs = st.KE * dh.asDiagonal();
  MatrixXcd dAds, dAdx;
  MatrixXcd A = aMatrix(s, st.x, &dAds, &dAdx);

  ControlLawValue out;
  const int N = NE + NS;
  auto assemble = [&](const MatrixXcd& tl, const MatrixXcd& tr, const MatrixXcd& bl,
                      const MatrixXcd& br) {
    MatrixXcd T(N, N);
    T.topLeftCorner(NE, NE) = tl;
    T.topRightCorner(NE, NS) = tr;
    T.bottomLeftCorner(NS, NE) = bl;
    T.bottomRightCorner(NS, NS) = br;
    return T;
  };
  const MatrixXcd ZeroTL = MatrixXcd::Zero(NE, NE), ZeroTR = MatrixXcd::Zero(NE, NS),
                  ZeroBL = MatrixXcd::Zero(NS, NE), ZeroBR = MatrixXcd::Zero(NS, NS);
  MatrixXcd DX = Dc * X;
  out.T = assemble(-KEH * DX, -KEH * Cc, Bc * X, A - s * MatrixXcd::Identity(NS, NS));
  out.dTds = assemble(-(KEHs * DX + KEH * (Dc * Xs)), -KEHs * Cc, Bc * Xs,
                      dAds - MatrixXcd::Identity(NS, NS));
  out.dTdx = assemble(ZeroTL, ZeroTR, ZeroBL, dAdx);
  for (int i = 0; i < NI; ++i) {
    // d/d igain_i and d/d iphase_i change row i of X only.
    for (int which = 0; which < 2; ++which) {
      cplx dgi = which == 0 ? unitG(i) : I * g(i);
      MatrixXcd dX = MatrixXcd::Zero(NI, NE);
      dX.row(i) = dgi * sig(i) * psi_.row(i);
      MatrixXcd T = assemble(-KEH * (Dc * dX), ZeroTR, Bc * dX, ZeroBR);
      (which == 0 ? out.dIgain : out.dIphase).push_back(std::move(T));
    }
  }
  for (int j = 0; j < NO; ++j) {
    for (int which = 0; which < 2; ++which) {
      cplx dhj = which == 0 ? unitH(j) : I * h(j);
      // KE diag(dh) keeps only column j of KE, scaled.
      MatrixXcd col = st.KE.col(j) * dhj;
      MatrixXcd T = assemble(-col * DX.row(j), -col * Cc.row(j), ZeroBL, ZeroBR);
      (which == 0 ? out.dOgain : out.dOphase).push_back(std::move(T));
    }
  }
  return out;
}

MatrixXcd ControlLaw::dTdKE(const ControlLawState& st, const MatrixXcd& dKE) const {
  check(st);
  if (dKE.rows() != ne() || dKE.cols() != no()) throw Error("abcd: dKE has the wrong shape");
  ControlLawState z = st;
  z.KE = dKE;
  // T is affine in KE: T(KE) - T(0) is the KE-linear part.
  ControlLawValue v = evaluate(z);
  MatrixXcd out = MatrixXcd::Zero(ne() + ns(), ne() + ns());
  out.topRows(ne()) = v.T.topRows(ne());
  return out;
}

void writeAbcd(xdr::Writer& w, const formats::AbcdData& a) {
  putTag(w, "AbcdData", 1);
  w.putString(a.source);
  w.putInt32(a.ns);
  w.putInt32(a.ni);
  w.putInt32(a.no);
  w.putString(a.parameter);
  w.putDoubles(a.breakpoints.data(), a.breakpoints.size());
  auto elems = [&](const std::vector<formats::AbcdElement>& v) {
    w.putUint64(v.size());
    for (const auto& e : v) {
      w.putInt32(e.row);
      w.putInt32(e.col);
    }
  };
  elems(a.interpolated);
  elems(a.constant);
  w.putDoubles(a.inputDelay.data(), a.inputDelay.size());
  w.putDoubles(a.outputDelay.data(), a.outputDelay.size());
  w.putInts(std::vector<int64_t>(a.sExponent.begin(), a.sExponent.end()));
  putMatrix(w, a.A);
  putMatrix(w, a.B);
  putMatrix(w, a.C);
  putMatrix(w, a.D);
  w.putUint64(a.coef.size());
  for (const auto& c : a.coef) putMatrix(w, c);
  w.putUint64(a.internalDelays.size());
  for (const auto& d : a.internalDelays) {
    w.putDouble(d.delay);
    elems(d.elements);
  }
}

formats::AbcdData readAbcdRecord(xdr::Reader& r) {
  getTag(r, "AbcdData", 1);
  formats::AbcdData a;
  a.source = r.getString();
  a.ns = r.getInt32();
  a.ni = r.getInt32();
  a.no = r.getInt32();
  a.parameter = r.getString();
  a.breakpoints = r.getDoubles();
  auto elems = [&]() {
    std::vector<formats::AbcdElement> v(r.getCount(8));
    for (auto& e : v) {
      e.row = r.getInt32();
      e.col = r.getInt32();
    }
    return v;
  };
  a.interpolated = elems();
  a.constant = elems();
  a.inputDelay = r.getDoubles();
  a.outputDelay = r.getDoubles();
  for (auto v : r.getInts()) a.sExponent.push_back(static_cast<int>(v));
  a.A = getMatrixReal(r);
  a.B = getMatrixReal(r);
  a.C = getMatrixReal(r);
  a.D = getMatrixReal(r);
  size_t nc = r.getCount(16);
  for (size_t i = 0; i < nc; ++i) a.coef.push_back(getMatrixReal(r));
  size_t nd = r.getCount(16);
  for (size_t i = 0; i < nd; ++i) {
    formats::AbcdDelay d;
    d.delay = r.getDouble();
    d.elements = elems();
    a.internalDelays.push_back(std::move(d));
  }
  return a;
}

void ControlLaw::write(xdr::Writer& w) const {
  putTag(w, "ControlLaw", 1);
  writeAbcd(w, data_);
  putMatrix(w, psi_);
  w.putDouble(smooth_);
  w.putDouble(transition_);
}

ControlLaw ControlLaw::read(xdr::Reader& r) {
  getTag(r, "ControlLaw", 1);
  formats::AbcdData a = readAbcdRecord(r);
  MatrixXcd psi = getMatrixComplex(r);
  double smooth = r.getDouble();
  double transition = r.getDouble();
  try {
    return ControlLaw(std::move(a), std::move(psi), smooth, transition);
  } catch (const Error& e) {
    r.fail(std::string("invalid control-law record: ") + e.what());
  }
}

}  // namespace flaps::parameterizations
