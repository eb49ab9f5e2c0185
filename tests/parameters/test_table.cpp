// The parameter table: every built-in equation of 5.5.1 / appendix M against an
// independent formula written here (SI units, atmosphere from its primary
// constants), AD gradients against central differences, the dependency solve,
// the examples of 5.6 and 5.8, errors, and the savefile round trip.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <map>

#include "flaps/parameters/atmosphere.h"
#include "flaps/parameters/constants.h"
#include "flaps/parameters/table.h"

using namespace flaps::parameters;

namespace {

// ---- Independent reference (SI), converted to the internal units ----
constexpr double kM = 0.0254;                    // m per in
constexpr double kLbf = 4.4482216152605;         // N per lbf
constexpr double kPa = kLbf / (kM * kM);         // Pa per lbf/in^2
constexpr double kRhoU = kLbf / (kM * kM * kM * kM);  // (kg/m^3) per (lbf s^2/in^4) = Pa s^2/m^2 ...
// 1 lbf s^2/in^4 = 4.448 N s^2 / (0.0254 m)^4 = kRhoU kg/m^3.
constexpr double kKnot = 1852.0 / 3600.0;        // m/s per knot
const double kKpipsRef = 3600.0 / (12.0 * 6076.11549);

struct Ref {
  double t, p, rho, a;  // K, Pa, kg/m^3, m/s
};
// U.S. 1976 troposphere/stratosphere from g0, M0, R*: valid to 20 km (enough here).
Ref refAtm(double altFt) {
  const double g0 = 9.80665, m0 = 0.0289644, rstar = 8.31432, r0 = 6356766.0;
  const double z = altFt * 0.3048, h = r0 * z / (r0 + z);
  const double rgas = rstar / m0;
  double t, p;
  if (h <= 11000.0) {
    t = 288.15 - 0.0065 * h;
    p = 101325.0 * std::pow(t / 288.15, g0 * m0 / (rstar * 0.0065));
  } else {
    const double t11 = 216.65, p11 = 101325.0 * std::pow(t11 / 288.15, g0 * m0 / (rstar * 0.0065));
    t = t11;
    p = p11 * std::exp(-g0 * m0 * (h - 11000.0) / (rstar * t11));
  }
  return {t, p, p / (rgas * t), std::sqrt(1.4 * rgas * t)};
}
const Ref kSl = refAtm(0.0);
double rel(cplx a, cplx b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); }

// Internal-unit values of a consistent flight condition at 35000 ft, 500 knots TAS.
struct Cond {
  std::map<std::string, cplx> v;
  Cond() {
    const Ref r = refAtm(35000.0);
    const double vt = 500.0 * kKnot;  // m/s
    const double mach = vt / r.a;
    const double q = 0.5 * r.rho * vt * vt;
    const double qc = r.p * (std::pow(1.0 + 0.2 * mach * mach, 3.5) - 1.0);
    const double vc = std::sqrt(7.0 * kSl.p / kSl.rho * (std::pow(qc / kSl.p + 1.0, 2.0 / 7.0) - 1.0));
    const double ve = vt * std::sqrt(r.rho / kSl.rho);
    const double omega = 2 * kPi * 3.0, growth = -0.04, sigma = 0.5 * growth * omega;
    const double vtIn = vt / kM;
    v = {{"alt", 35000.0}, {"temp", r.t}, {"spress", r.p / kPa}, {"rho", r.rho / kRhoU},
         {"vsound", r.a / kM}, {"vtas", vtIn}, {"mach", mach}, {"dpress", q / kPa},
         {"vcas", vc / kM}, {"veas", ve / kM}, {"cdpress", 0.5 * kSl.rho * vc * vc / kPa},
         {"freq", omega}, {"growth", growth}, {"sigma", sigma}, {"rfi", omega / vtIn},
         {"rfr", sigma / vtIn}, {"s", cplx(sigma, omega)}, {"p", cplx(sigma, omega) / vtIn},
         {"tpress", (r.p + q) / kPa}};
  }
};

// The independent formula for each built-in equation, internal units in and out.
using F = std::function<cplx(const std::vector<cplx>&)>;
const double rhoSl = kSl.rho / kRhoU, pSl = kSl.p / kPa;
double altOf(const std::function<double(const Ref&)>& prop, double target) {  // bisection
  double lo = -10000.0, hi = 65000.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (prop(refAtm(mid)) > target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}
cplx casOfImpact(cplx dp) {  // M.19 in SI, dp in internal units
  const double dpPa = dp.real() * kPa;
  return std::sqrt(7.0 * kSl.p / kSl.rho * (std::pow(dpPa / kSl.p + 1.0, 2.0 / 7.0) - 1.0)) / kM;
}
const std::map<std::string, F>& independent() {
  static const std::map<std::string, F> m = {
      {"5.1: alt = z(rho)", [](auto a) { return cplx(altOf([](const Ref& r) { return r.rho; }, a[0].real() * kRhoU)); }},
      {"alt = z(spress)", [](auto a) { return cplx(altOf([](const Ref& r) { return r.p; }, a[0].real() * kPa)); }},
      {"5.2: dpress = rho*vtas^2/2", [](auto a) { return a[0] * a[1] * a[1] / 2.0; }},
      {"5.3: dpress = rho(0)*veas^2/2", [](auto a) { return rhoSl * a[0] * a[0] / 2.0; }},
      {"M.24: dpress = gamma*spress*mach^2/2", [](auto a) { return 0.7 * a[0] * a[1] * a[1]; }},
      {"cdpress = rho(0)*vcas^2/2", [](auto a) { return rhoSl * a[0] * a[0] / 2.0; }},
      {"5.4: freq = rfi*vtas", [](auto a) { return a[0] * a[1]; }},
      {"5.5: freq = 2*sigma/growth", [](auto a) { return 2.0 * a[0] / a[1]; }},
      {"freq = Im(s)", [](auto a) { return cplx(a[0].imag()); }},
      {"5.6: growth = 2*sigma/freq", [](auto a) { return 2.0 * a[0] / a[1]; }},
      {"5.7: mach = vtas/vsound", [](auto a) { return a[0] / a[1]; }},
      {"5.8/M.22: mach from vcas and spress",
       [](auto a) {
         const double vc = a[0].real() * kM, p = a[1].real() * kPa;
         const double a0 = kSl.a;
         const double qc = kSl.p * (std::pow(1.0 + vc * vc / (5.0 * a0 * a0), 3.5) - 1.0);
         return cplx(std::sqrt(5.0 * (std::pow(qc / p + 1.0, 2.0 / 7.0) - 1.0)));
       }},
      {"5.9: p = s/vtas", [](auto a) { return a[0] / a[1]; }},
      {"5.9: p = rfr + i*rfi", [](auto a) { return cplx(a[0].real(), a[1].real()); }},
      {"5.10: rfi = freq/vtas", [](auto a) { return a[0] / a[1]; }},
      {"rfi = Im(p)", [](auto a) { return cplx(a[0].imag()); }},
      {"rfr = sigma/vtas", [](auto a) { return a[0] / a[1]; }},
      {"rfr = Re(p)", [](auto a) { return cplx(a[0].real()); }},
      {"5.11: rho = rho(alt)", [](auto a) { return cplx(refAtm(a[0].real()).rho / kRhoU); }},
      {"rho = 2*dpress/vtas^2", [](auto a) { return 2.0 * a[0] / (a[1] * a[1]); }},
      {"rho = spress/(R*temp)",
       [](auto a) { return cplx(a[0].real() * kPa / (8.31432 / 0.0289644 * a[1].real()) / kRhoU); }},
      {"5.12: s = sigma + i*freq", [](auto a) { return cplx(a[0].real(), a[1].real()); }},
      {"s = p*vtas", [](auto a) { return a[0] * a[1]; }},
      {"5.13: sigma = growth*freq/2", [](auto a) { return a[0] * a[1] / 2.0; }},
      {"5.14: sigma = Re(s)", [](auto a) { return cplx(a[0].real()); }},
      {"sigma = rfr*vtas", [](auto a) { return a[0] * a[1]; }},
      {"5.15: spress = P(alt)", [](auto a) { return cplx(refAtm(a[0].real()).p / kPa); }},
      {"temp = T(alt)", [](auto a) { return cplx(refAtm(a[0].real()).t); }},
      {"5.16: tpress = spress + dpress", [](auto a) { return a[0] + a[1]; }},
      {"M.22: vcas from mach and spress",
       [](auto a) {
         const double m = a[0].real();
         return casOfImpact(a[1] * (std::pow(1.0 + 0.2 * m * m, 3.5) - 1.0));
       }},
      {"vcas = sqrt(2*cdpress/rho(0))", [](auto a) { return std::sqrt(2.0 * a[0] / rhoSl); }},
      {"5.17: vcas from dpress (incompressible impact pressure)", [](auto a) { return casOfImpact(a[0]); }},
      {"5.18: veas = vtas*sqrt(rho/rho(0))", [](auto a) { return a[0] * std::sqrt(a[1] / rhoSl); }},
      {"5.19: veas = sqrt(2*dpress/rho(0))", [](auto a) { return std::sqrt(2.0 * a[0] / rhoSl); }},
      {"5.20: vsound = a(alt)", [](auto a) { return cplx(refAtm(a[0].real()).a / kM); }},
      {"vsound = sqrt(gamma*R*temp)", [](auto a) { return cplx(std::sqrt(1.4 * 8.31432 / 0.0289644 * a[0].real()) / kM); }},
      {"5.21: vtas = mach*vsound", [](auto a) { return a[0] * a[1]; }},
      {"5.22: vtas = freq/rfi", [](auto a) { return a[0] / a[1]; }},
      {"5.23: vtas = sqrt(2*dpress/rho)", [](auto a) { return std::sqrt(2.0 * a[0] / a[1]); }},
      {"5.24: vtas = veas*sqrt(rho(0)/rho)", [](auto a) { return a[0] * std::sqrt(rhoSl / a[1]); }},
  };
  return m;
}

}  // namespace

TEST(Builtins, EveryEquationAgainstAnIndependentFormula) {
  const Cond c;
  ASSERT_EQ(independent().size(), builtinEquations().size());
  for (const auto& e : builtinEquations()) {
    SCOPED_TRACE(e.label);
    auto it = independent().find(e.label);
    ASSERT_NE(it, independent().end()) << "no independent formula for " << e.label;
    std::vector<Ad> in;
    std::vector<cplx> vals;
    for (const auto& n : e.inputs) {
      in.emplace_back(c.v.at(n));
      vals.push_back(c.v.at(n));
    }
    const cplx got = e.f(in).value(), want = it->second(vals);
    // The condition is consistent, so each equation also reproduces its target.
    EXPECT_LT(rel(got, want), 2e-9) << e.label << ": " << got << " vs " << want;
    const bool incompressible = e.label.rfind("5.17", 0) == 0 || e.label.rfind("5.16", 0) == 0;
    if (!incompressible) {
      EXPECT_LT(rel(got, c.v.at(e.target)), 1e-8) << e.label << " reproduces " << e.target;
    }
  }
}

TEST(Builtins, EveryEquationGradientAgainstFiniteDifferences) {
  const Cond c;
  for (const auto& e : builtinEquations()) {
    SCOPED_TRACE(e.label);
    const std::size_t n = e.inputs.size();
    std::vector<Ad> in;
    for (std::size_t j = 0; j < n; ++j) in.push_back(Ad::variable(c.v.at(e.inputs[j]), j, n));
    const Ad r = e.f(in);
    for (std::size_t j = 0; j < n; ++j) {
      for (cplx dir : {cplx(1.0), cplx(0.0, 1.0)}) {
        const cplx x0 = c.v.at(e.inputs[j]);
        const bool complexInput = e.inputs[j] == "s" || e.inputs[j] == "p";
        if (dir.imag() != 0.0 && !complexInput) continue;  // real inputs vary along the real axis
        const double h = 1e-6 * std::abs(x0);
        std::vector<Ad> ip, im;
        for (std::size_t k = 0; k < n; ++k) {
          ip.emplace_back(c.v.at(e.inputs[k]) + (k == j ? h * dir : 0.0));
          im.emplace_back(c.v.at(e.inputs[k]) - (k == j ? h * dir : 0.0));
        }
        const cplx fd = (e.f(ip).value() - e.f(im).value()) / (2.0 * h);
        // Along i*dx the gradient of a holomorphic function is i f'; Re/Im parts act on the real variables.
        cplx ad = r.d(j) * dir;
        if (e.label.find("Re(") != std::string::npos || e.label.find("Im(") != std::string::npos) {
          Gradient g(1);
          g[0] = dir;
          std::vector<Ad> iv = {Ad(x0, g)};
          ad = e.f(iv).d(0);
        }
        if (dir.imag() != 0.0 && e.label.find("i*") != std::string::npos) continue;  // s = sigma + i freq: real inputs
        EXPECT_LE(std::abs(ad - fd), 1e-6 * std::max(std::abs(fd), std::abs(r.value()) / std::abs(x0)))
            << e.label << " d/d" << e.inputs[j] << " dir " << dir << ": ad " << ad << " fd " << fd;
      }
    }
  }
}

TEST(Table, FlightConditionAt35000ftAnd500Knots) {
  ParameterTable t;
  t.setFixed("alt", 35000.0);
  t.setActive({"vtas", "freq", "growth"});
  t.setValue("vtas", 500.0);
  t.setValue("freq", 3.0);
  t.setValue("growth", -0.04);
  t.evaluate({"mach", "veas", "vcas", "dpress", "rho", "vsound", "tpress", "rfi", "rfr", "p", "s", "cdpress"});
  // Independent computation in SI units, presented in the external units of 5.5.
  const Ref r = refAtm(35000.0);
  const double vt = 500.0 * kKnot;
  const double mach = vt / r.a;
  const double qPsf = 0.5 * r.rho * vt * vt / 47.88025898033584;
  const double qc = r.p * (std::pow(1.0 + 0.2 * mach * mach, 3.5) - 1.0);
  const double vcasKt = std::sqrt(7.0 * kSl.p / kSl.rho * (std::pow(qc / kSl.p + 1.0, 2.0 / 7.0) - 1.0)) / kKnot;
  const double veasKt = 500.0 * std::sqrt(r.rho / kSl.rho);
  const double rhoSlug = r.rho / 515.3788183931961;
  const double tol = 5e-7;  // six significant figures
  EXPECT_LT(rel(t.externalValue("mach"), mach), tol) << t.externalValue("mach");
  EXPECT_LT(rel(t.externalValue("veas"), veasKt), tol) << t.externalValue("veas");
  EXPECT_LT(rel(t.externalValue("vcas"), vcasKt), tol) << t.externalValue("vcas");
  EXPECT_LT(rel(t.externalValue("dpress"), qPsf), tol) << t.externalValue("dpress");
  EXPECT_LT(rel(t.externalValue("rho"), rhoSlug), tol) << t.externalValue("rho");
  // Sanity check of the reference itself: the published 1976/ICAO values for a
  // geopotential (pressure) altitude of 35000 ft, i.e. geometric 35058.9 ft.
  const double h = 35000.0 * 0.3048, zGeom = 6356766.0 * h / (6356766.0 - h) / 0.3048;
  const Ref icao = refAtm(zGeom);
  EXPECT_NEAR(icao.t, 218.81, 0.01);
  EXPECT_NEAR(icao.p, 23842.0, 3.0);
  EXPECT_NEAR(icao.rho, 0.37960, 0.0001);
  EXPECT_NEAR(t.externalValue("vsound").real(), r.a / kKnot, 1e-6 * 576.0);
  // The chain of equations picked (a dependency solve, not a fixed order).
  const SolveReport rep = t.solve();
  std::map<std::string, std::string> eq;
  for (const auto& ch : rep.order) eq[ch.name] = ch.equation;
  EXPECT_EQ(eq["rho"], "5.11: rho = rho(alt)");
  EXPECT_EQ(eq["mach"], "5.7: mach = vtas/vsound");
  EXPECT_EQ(eq["vcas"], "M.22: vcas from mach and spress");
  EXPECT_EQ(eq["sigma"], "5.13: sigma = growth*freq/2");
  EXPECT_TRUE(rep.ok()) << (rep.unresolved.empty() ? "" : rep.unresolved[0].name + ": " + rep.unresolved[0].reason);
}

namespace {
// Every determined parameter's gradient against central differences in each active.
void checkTableGradients(ParameterTable t, const std::vector<std::string>& required) {
  t.evaluate(required);
  const ParameterTable base = t;
  for (std::size_t j = 0; j < t.actives().size(); ++j) {
    const std::string a = t.actives()[j];
    const cplx x0 = base.value(a);
    const double h = 1e-6 * std::max(1.0, std::abs(x0));
    ParameterTable tp = base, tm = base;
    tp.setInternalValue(a, x0 + h);
    tm.setInternalValue(a, x0 - h);
    tp.evaluate(required);
    tm.evaluate(required);
    for (const auto& n : base.names()) {
      const Parameter& p = base.get(n);
      if (!p.determined) continue;
      const cplx fd = (tp.value(n) - tm.value(n)) / (2.0 * h);
      const cplx ad = p.gradient.at(j);
      EXPECT_LE(std::abs(ad - fd), 2e-6 * std::max(std::abs(fd), std::abs(p.value) / std::max(1.0, std::abs(x0))) + 1e-300)
          << n << " (" << p.source << ") d/d" << a << ": ad " << ad << " fd " << fd;
    }
  }
}
}  // namespace

TEST(Table, GradientsOfWholeTableAgainstFiniteDifferences) {
  {  // constant altitude: vtas, freq, growth active
    ParameterTable t;
    t.setFixed("alt", 35000.0);
    t.setActive({"vtas", "freq", "growth"});
    t.setValue("vtas", 500.0);
    t.setValue("freq", 3.0);
    t.setValue("growth", -0.04);
    t.define("pratio(Press Ratio) = \"pow(1.0 + 0.2*mach*mach, 3.5)\"");
    t.define("dp = \"sqrt(5.65e-5*vcas)/(pow(mach,0.02)*17.34)\"");
    t.define("k = 378*freq*freq");
    t.define("n = \"abs(s)*ax::gapdf(0.1, mach) + exp(growth)*log10(dpress)\"");
    checkTableGradients(t, {"mach", "vcas", "pratio", "dp", "k", "n", "p", "cdpress", "tpress"});
  }
  {  // constant Mach, varying altitude (7.4.1): mach fixed, alt, freq, growth active
    ParameterTable t;
    t.setFixed("mach", 0.8);
    t.setActive({"alt", "freq", "growth"});
    t.setValue("alt", 20000.0);
    t.setValue("freq", 2.0);
    t.setValue("growth", 0.01);
    checkTableGradients(t, {"vtas", "veas", "vcas", "dpress", "rfi", "rfr", "s"});
  }
  {  // matched point through density: dpress fixed, vtas active
    ParameterTable t;
    t.setFixed("dpress", 300.0);
    t.setActive({"vtas", "freq", "growth"});
    t.setValue("vtas", 450.0);
    t.setValue("freq", 5.0);
    t.setValue("growth", 0.0);
    checkTableGradients(t, {"rho", "alt", "mach", "vcas"});
    std::map<std::string, std::string> eq;
    for (const auto& ch : t.solve().order) eq[ch.name] = ch.equation;
    EXPECT_EQ(eq["rho"], "rho = 2*dpress/vtas^2");
    EXPECT_EQ(eq["alt"], "5.1: alt = z(rho)");
  }
  {  // wind tunnel (7.4.2): temp, spress, mach fixed; veas, freq, growth active
    ParameterTable t;
    t.setFixed("temp", 300.0);
    t.setFixed("spress", 10.0);
    t.setFixed("mach", 0.6);
    t.setActive({"veas", "freq", "growth"});
    t.setValue("veas", 200.0);
    t.setValue("freq", 5.0);
    t.setValue("growth", 0.02);
    checkTableGradients(t, {"rho", "vsound", "vtas", "dpress"});
  }
}

TEST(Table, MachAndVcasBothWays) {
  // vcas active at 35000 ft: mach comes from the inverse of M.22 (5.8 corrected).
  const Cond c;
  ParameterTable t;
  t.setFixed("alt", 35000.0);
  t.setActive({"vcas", "freq", "growth"});
  t.setInternalValue("vcas", c.v.at("vcas"));
  t.setValue("freq", 3.0);
  t.setValue("growth", 0.0);
  t.evaluate({"mach", "vtas"});
  EXPECT_LT(rel(t.value("mach"), c.v.at("mach")), 1e-9);
  EXPECT_LT(rel(t.externalValue("vtas"), 500.0), 1e-9);
  // mach fixed: vcas from M.22.
  ParameterTable u;
  u.setFixed("alt", 35000.0);
  u.setFixed("mach", c.v.at("mach"));
  u.setActive({"vtas", "freq", "growth"});
  u.evaluate({"vcas"});
  EXPECT_LT(rel(u.value("vcas"), c.v.at("vcas")), 1e-9);
  // At sea level CAS = TAS = EAS (M.5).
  ParameterTable s;
  s.setFixed("alt", 0.0);
  s.setActive({"vtas", "freq", "growth"});
  s.setValue("vtas", 400.0);
  s.evaluate({"vcas", "veas"});
  EXPECT_LT(rel(s.externalValue("vcas"), 400.0), 1e-9);
  EXPECT_LT(rel(s.externalValue("veas"), 400.0), 1e-9);
}

TEST(Table, ExamplesOf56And58) {
  const Cond c;
  ParameterTable t;
  t.setFixed("alt", 35000.0);
  t.setActive({"vtas", "freq", "growth"});
  t.setValue("vtas", 500.0);
  t.setValue("freq", 3.0);
  t.setValue("growth", -0.04);
  t.define("pratio(Press Ratio) = \"pow(1.0 + 0.2*mach*mach, 3.5)\"");
  t.evaluate();
  // 5.6: the ratio of total to static pressure, M.10.
  const double m = t.value("mach").real();
  EXPECT_LT(rel(m, c.v.at("mach")), 1e-9);  // 1 nmi = 6076.11549 ft (2.1) vs 1852 m
  EXPECT_LT(rel(t.value("pratio"), std::pow(1.0 + 0.2 * m * m, 3.5)), 1e-14);
  EXPECT_EQ(t.get("pratio").description, "Press Ratio");
  // 5.8: a new reduced frequency. Equations see internal values (5.2), so
  // freq is omega in rad/s and vtas in in/s without conversions by hand.
  t.define("rfi(My Reduced Freq)=\"freq*2/vtas\"");
  t.evaluate({"rfi"});
  EXPECT_LT(rel(t.value("rfi"), 2.0 * (2 * kPi * 3.0) / (500.0 / kKpipsRef)), 1e-12);
  EXPECT_EQ(t.get("rfi").description, "My Reduced Freq");
  // 5.8: dpress = rho*pow(vtas,2)/2 is the built-in 5.2 once values are internal:
  // lbf-s^2/in^4 * (in/s)^2 / 2 = psi, presented in psf.
  const double qBuiltin = t.value("dpress").real();
  t.define("dpress = rho*pow(vtas,2)/2");
  t.evaluate({"dpress"});
  const double rhoInt = c.v.at("rho").real();
  const double vInt = 500.0 / kKpipsRef;
  EXPECT_LT(rel(t.value("dpress"), rhoInt * vInt * vInt / 2.0), 1e-12);
  EXPECT_LT(rel(t.value("dpress"), qBuiltin), 1e-12);
  EXPECT_LT(rel(t.externalValue("dpress"), 144.0 * rhoInt * vInt * vInt / 2.0), 1e-12);
  // Multiple values, with and without a unit change.
  t.define("dpress<6894.75 ( N/m^2 )/psi>=(2,3,4.1)");
  EXPECT_EQ(t.get("dpress").state, ParamState::MultiFixed);
  t.selectValue("dpress", 2);
  EXPECT_DOUBLE_EQ(t.value("dpress").real(), 4.1 / 6894.75);
  EXPECT_THROW(t.selectValue("dpress", 3), flaps::Error);
  t.define("Ail(Aileron Freq) [0:10]<HZPRS> = 12345");
  EXPECT_DOUBLE_EQ(t.value("Ail").real(), 12345.0 * 2 * kPi);
  t.define("s = (3.14 + i6.28)");
  EXPECT_EQ(t.get("s").state, ParamState::Fixed);
  EXPECT_EQ(t.value("s"), cplx(3.14, 6.28));
  t.define("n7acc <.259007e-2 g/(in/s**2)> = -.2d-3");
  EXPECT_DOUBLE_EQ(t.value("n7acc").real(), -0.2e-3 / 0.259007e-2);
  t.define("fuel(Percent Fuel) [0:100]");
  EXPECT_EQ(t.get("fuel").state, ParamState::Fixed);
  t.define("gain = 1.3E-2");
  EXPECT_EQ(t.externalValue("gain"), cplx(0.013));
  // 5.2.1: new external units for vtas keep the internal value.
  const cplx before = t.value("vtas");
  t.define("vtas(VelTAS)[0:3e+6]<152.727272 (furlong/fortnight)/(in/sec)>");
  EXPECT_EQ(t.value("vtas"), before);
  EXPECT_NEAR(t.externalValue("vtas").real(), 500.0 / kKpipsRef * 152.727272, 1e-6);
  EXPECT_EQ(t.get("vtas").state, ParamState::Active);
}

TEST(Table, UserEquationReplacesBuiltinsPersistently) {
  ParameterTable t;
  t.setFixed("alt", 10000.0);
  t.setActive({"vtas", "freq", "growth"});
  t.setValue("vtas", 300.0);
  t.define("mach = \"vtas*KPIPS/1000\"");  // knots / 1000 (vtas is in/s inside), whatever the atmosphere says
  t.evaluate({"mach"});
  EXPECT_NEAR(t.value("mach").real(), 0.3, 1e-15);
  EXPECT_EQ(t.get("mach").source, "user");
  t.setActive({"vtas", "freq", "sigma"});
  t.setValue("vtas", 400.0);
  t.evaluate({"mach", "growth"});
  EXPECT_NEAR(t.value("mach").real(), 0.4, 1e-15);
  // Fixing a value and deriving again brings the user equation back.
  t.setFixed("mach", 0.9);
  t.setDerived("mach");
  t.evaluate({"mach"});
  EXPECT_NEAR(t.value("mach").real(), 0.4, 1e-15);
  t.removeEquation("mach");
  t.evaluate({"mach"});
  EXPECT_EQ(t.get("mach").source, "5.7: mach = vtas/vsound");
}

TEST(Table, DerivativeReferencesAndValueSources) {
  struct Src : ValueSource {
    Ad matrixElement(const std::string& mid, int r, int c) override { return Ad(mid == "gaf" ? r * 10.0 + c : -1.0); }
    Ad gc(GcKind, int i) override { return Ad(cplx(0.0, i)); }
  } src;
  ParameterTable t;
  t.setFixed("alt", 0.0);
  t.setActive({"vtas", "freq", "growth"});
  t.setValue("vtas", 300.0);
  t.define("dg = d(dpress)/d(vtas)");
  t.define("el = \"gaf[6,5]*vtas\"");
  t.define("gc33(G.C. 33 Disp) = gc[33]");
  EXPECT_THROW(t.evaluate({"el"}), flaps::Error);  // no source connected
  t.setValueSource(&src);
  t.evaluate({"dg", "el", "gc33"});
  // Internal units on both sides: d(q)/d(V) = rho V in psi per in/s.
  const double rho = t.value("rho").real(), v = t.value("vtas").real();
  EXPECT_LT(rel(t.value("dg"), rho * v), 1e-12);
  // el = 65 vtas with vtas internal (in/s), so its gradient in vtas is 65.
  EXPECT_LT(rel(t.value("el"), 65.0 * v), 1e-14);
  EXPECT_LT(rel(t.get("el").gradient.at(0), 65.0), 1e-14);
  EXPECT_EQ(t.value("gc33"), cplx(0.0, 33.0));
  // d(p)/d(q) for a q that is not active goes to the source, which does not know it.
  t.define("dx = d(growth)/d(alt)");
  EXPECT_THROW(t.evaluate({"dx"}), flaps::Error);
}

TEST(Table, ClearErrors) {
  ParameterTable t;
  t.setActive({"vtas", "freq", "growth"});
  // alt is not fixed: nothing that needs the atmosphere can be derived.
  try {
    t.evaluate({"mach"});
    FAIL();
  } catch (const flaps::Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("mach cannot be derived"), std::string::npos) << m;
    EXPECT_NE(m.find("(vtas and vsound)"), std::string::npos) << m;
  }
  const SolveReport rep = t.solve();
  ASSERT_NE(rep.failure("alt"), nullptr);
  EXPECT_NE(rep.failure("alt")->reason.find("(rho)"), std::string::npos);
  EXPECT_EQ(rep.failure("sigma"), nullptr);  // growth and freq are enough for sigma
  // Circular user equations.
  t.define("a = \"b+1\"");
  t.define("b = \"2*c\"");
  t.define("c = \"a*vtas\"");
  try {
    t.evaluate({"a"});
    FAIL();
  } catch (const flaps::Error& e) {
    EXPECT_NE(std::string(e.what()).find("circular equations: a -> b -> c -> a"), std::string::npos) << e.what();
  }
  t.define("self = \"self*2\"");
  EXPECT_NE(t.solve().failure("self")->reason.find("circular equations: self -> self"), std::string::npos);
  // Undefined names, with a suggestion.
  t.define("u = \"vtsa*2\"");
  EXPECT_NE(t.solve().failure("u")->reason.find("undefined parameter vtsa (did you mean vtas?)"), std::string::npos)
      << t.solve().failure("u")->reason;
  try {
    t.get("frq");
    FAIL();
  } catch (const flaps::Error& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean freq?"), std::string::npos);
  }
  // Inconsistent states.
  EXPECT_THROW(t.setActive({"vtas", "vtas", "freq"}), flaps::Error);
  EXPECT_THROW(t.setActive({"vtas", "nosuch"}), flaps::Error);
  EXPECT_THROW(t.setDerived("sdamp"), flaps::Error);  // no equation at all
  EXPECT_THROW(t.setValue("mach", 0.5), flaps::Error);  // derived: its value comes from its equation
  EXPECT_THROW(t.setValues("gain", {}), flaps::Error);
  EXPECT_THROW(t.define("PI = 3"), flaps::Error);
  // An equation that fails at evaluation names the parameter.
  ParameterTable z;
  z.setActive({"vtas"});
  z.setValue("vtas", 0.0);
  z.define("inv = \"1/vtas\"");
  try {
    z.evaluate({"inv"});
    FAIL();
  } catch (const flaps::Error& e) {
    EXPECT_NE(std::string(e.what()).find("parameter inv"), std::string::npos) << e.what();
  }
  // Atmosphere out of range.
  ParameterTable hi;
  hi.setFixed("alt", 400000.0);
  hi.setActive({"vtas"});
  EXPECT_THROW(hi.evaluate({"rho"}), flaps::Error);
}

TEST(Table, SerializationRoundTripIsBitExact) {
  ParameterTable t;
  t.setFixed("alt", 35000.0);
  t.setActive({"vtas", "freq", "growth"});
  t.setValue("vtas", 500.0);
  t.setValue("freq", 3.0);
  t.setValue("growth", -0.04);
  t.define("pratio(Press Ratio)[0:10] = \"pow(1.0 + 0.2*mach*mach, 3.5)\"");
  t.define("gain<0.0254,in,m> = (1,2,(3+i4))");
  t.selectValue("gain", 2);
  t.define("vcas<KPIPS kt/(in/s)>");
  t.evaluate();
  flaps::xdr::Writer w;
  t.write(w);
  flaps::xdr::Reader r(w.bytes(), "test record");
  const ParameterTable u = ParameterTable::read(r);
  EXPECT_TRUE(r.atEnd());
  flaps::xdr::Writer w2;
  u.write(w2);
  EXPECT_EQ(w.bytes(), w2.bytes());
  EXPECT_EQ(t.presentation(), u.presentation());
  EXPECT_EQ(t.actives(), u.actives());
  for (const auto& n : t.names()) {
    const Parameter &a = t.get(n), &b = u.get(n);
    EXPECT_EQ(std::memcmp(&a.value, &b.value, sizeof a.value), 0) << n;
    ASSERT_EQ(a.gradient.size(), b.gradient.size()) << n;
    for (std::size_t i = 0; i < a.gradient.size(); ++i) EXPECT_EQ(a.gradient[i], b.gradient[i]) << n;
    EXPECT_EQ(a.state, b.state) << n;
    EXPECT_EQ(a.values, b.values) << n;
    EXPECT_EQ(a.currentIndex, b.currentIndex) << n;
    EXPECT_EQ(a.conversion, b.conversion) << n;
    EXPECT_EQ(a.min, b.min) << n;
    EXPECT_EQ(a.max, b.max) << n;
    EXPECT_EQ(a.equation.text(), b.equation.text()) << n;
  }
  // The restored table evaluates the same.
  ParameterTable v = u;
  v.evaluate();
  EXPECT_EQ(v.value("pratio"), t.value("pratio"));
  // Truncated or corrupted records give errors, not crashes.
  for (std::size_t cut : {std::size_t(0), std::size_t(7), w.size() / 2, w.size() - 1}) {
    flaps::xdr::Reader rr(w.bytes().data(), cut, "cut");
    EXPECT_THROW(ParameterTable::read(rr), flaps::Error) << cut;
  }
  std::vector<uint8_t> bad = w.bytes();
  bad[5] ^= 0xff;
  flaps::xdr::Reader rb(bad, "bad");
  EXPECT_THROW(ParameterTable::read(rb), flaps::Error);
}

TEST(Table, PresentationListsEveryParameter) {
  ParameterTable t;
  const std::string s = t.presentation();
  for (const char* line : {"alt(Altitude)[-10000:250000]<ft> = 0\n", "cdpress(Calib Dyn Press)[0:13000]<144 psf/psi> = 0\n",
                           "growth(Growth Rate) = 0\n", "mach(Mach Number)[0:1] = 0\n",
                           "vtas(Velocity (TAS))[0:1000]<KPIPS> = 0\n", "sigma(Real(Char. Exp))<HZPRS> = 0\n",
                           "spin(Rotation Rate)<rad/sec> = 0\n", "p(Complex Reduced Freq) = 0\n"})
    EXPECT_NE(s.find(line), std::string::npos) << line;
  EXPECT_EQ(t.names().size(), standardDefinitions().size());
}

TEST(Table, LimitsAreInExternalUnits) {
  ParameterTable t;
  t.setActive({"vtas"});
  t.setValue("vtas", 999.0);  // knots, limit [0:1000]
  EXPECT_TRUE(t.get("vtas").withinLimits());
  t.setValue("vtas", 1000.5);
  EXPECT_FALSE(t.get("vtas").withinLimits());
  t.define("vtas[:2000]");  // only the maximum changes
  EXPECT_TRUE(t.get("vtas").withinLimits());
  EXPECT_EQ(*t.get("vtas").min, 0.0);
  t.define("free = -1e30");
  EXPECT_TRUE(t.get("free").withinLimits());
}

TEST(Table, LastResortEquationNeverPreemptsAnExactOne) {
  // veas active at fixed altitude: dpress (5.3) is known in the first round, but
  // vcas must still come from M.22 (via mach), not from the incompressible 5.17.
  ParameterTable t;
  t.setFixed("alt", 35000.0);
  t.setActive({"veas", "freq", "growth"});
  t.setValue("veas", 278.646766);
  t.evaluate({"vcas", "vtas"});
  std::map<std::string, std::string> eq;
  for (const auto& ch : t.solve().order) eq[ch.name] = ch.equation;
  EXPECT_EQ(eq["vcas"], "M.22: vcas from mach and spress");
  EXPECT_NEAR(t.externalValue("vtas").real(), 500.0, 1e-5);
  EXPECT_NEAR(t.externalValue("vcas").real(), 297.936193, 1e-5);
  // Only dpress known: 5.17 is what is left.
  ParameterTable u;
  u.setActive({"dpress"});
  u.setValue("dpress", 300.0);
  u.evaluate({"vcas"});
  for (const auto& ch : u.solve().order) {
    if (ch.name == "vcas") {
      EXPECT_EQ(ch.equation, "5.17: vcas from dpress (incompressible impact pressure)");
    }
  }
}

// Issue 17.1: equations see internal values. freq77<HZPRS> given in Hz is omega in
// rad/s inside, so freq77*freq77 is omega^2 (6.3.1), and the result of an equation
// is the internal value of the parameter it defines.
TEST(Table, EquationsSeeInternalValues) {
  ParameterTable t;
  t.define("freq77(G.C. 77 Freq)<HZPRS> = 3");
  t.define("k77 = \"freq77*freq77\"");
  t.define("ph(Phase)<DPR> = 30");
  t.define("sn = \"sin(ph)\"");
  t.define("fhz(Freq again)<HZPRS> = \"freq77\"");
  t.evaluate();
  const double w = 2 * kPi * 3.0;
  EXPECT_LT(rel(t.value("k77"), w * w), 1e-14);
  EXPECT_LT(rel(t.value("sn"), 0.5), 1e-14);  // sin(30 deg), ph inside in radians
  EXPECT_LT(rel(t.value("fhz"), w), 1e-14);
  EXPECT_LT(rel(t.externalValue("fhz"), 3.0), 1e-14);
}

// Issue 17.2: a conversion is a factor with optional units; units alone only restate.
TEST(Table, ConversionWithoutAFactorIsAnError) {
  ParameterTable t;
  auto message = [&](const std::string& def) {
    try {
      t.define(def, flaps::SourceLoc{"deck.ax", 3, 10, "", ""});
    } catch (const flaps::Error& e) {
      EXPECT_EQ(e.where().line, 3) << def;
      return std::string(e.what());
    }
    ADD_FAILURE() << "no error for " << def;
    return std::string();
  };
  std::string m = message("alt<m>=(0,3048,6096)");
  EXPECT_NE(m.find("<0.3048 m/ft>"), std::string::npos) << m;
  EXPECT_NE(m.find("ft internally"), std::string::npos) << m;
  EXPECT_EQ(t.get("alt").state, ParamState::Derived);  // nothing changed
  EXPECT_EQ(t.get("alt").conversion->external, "ft");
  m = message("alt<km>=3");
  EXPECT_NE(m.find("no factor"), std::string::npos) << m;
  m = message("q<HZPSR> = 2");
  EXPECT_NE(m.find("did you mean HZPRS"), std::string::npos) << m;
  EXPECT_FALSE(t.contains("q"));
  m = message("q<PSFPPSI> = 2");
  EXPECT_NE(m.find("HZPRS RSRPM KPIPS DPR RPD G PI"), std::string::npos) << m;
  // Column of the '<': the location is that of the option's first character.
  try {
    t.define("alt<m>=3", flaps::SourceLoc{"deck.ax", 3, 10, "", ""});
  } catch (const flaps::Error& e) {
    EXPECT_EQ(e.where().column, 13);
  }
  // Restating the units a parameter has is the standard presentation (5.5).
  EXPECT_NO_THROW(t.define("alt(Altitude)[-10000:250000]<ft> = 100"));
  EXPECT_NO_THROW(t.define("alt<FT>"));
  EXPECT_NO_THROW(t.define("spin<rad/sec> = 2"));
  EXPECT_DOUBLE_EQ(t.value("alt").real(), 100.0);
  // A factor with units: the value converts.
  t.define("alt<0.3048 m/ft> = 3048");
  EXPECT_LT(rel(t.value("alt"), 10000.0), 1e-14);
  t.define("fp(Pitch Freq)<1 Hz> = 10");
  EXPECT_DOUBLE_EQ(t.value("fp").real(), 10.0);
  EXPECT_EQ(t.get("fp").conversion->internal, "Hz");
  // Every line of the presentation still parses back.
  ParameterTable u;
  for (std::size_t b = 0, e; (e = t.presentation().find('\n', b)) != std::string::npos; b = e + 1)
    EXPECT_NO_THROW(u.define(t.presentation().substr(b, e - b))) << t.presentation().substr(b, e - b);
}

// Issue 17.4: a complex value for a real parameter is an error, not its real part.
TEST(Table, ComplexValueForARealParameter) {
  ParameterTable t;
  EXPECT_THROW(t.define("vtas = (100+i5)"), flaps::Error);
  EXPECT_THROW(t.define("alt = (0, (1+2i))"), flaps::Error);
  EXPECT_THROW(t.setFixed("mach", cplx(0.5, 0.1)), flaps::Error);
  EXPECT_THROW(t.setValues("alt", {cplx(0.0), cplx(1.0, 1.0)}), flaps::Error);
  EXPECT_EQ(t.value("vtas"), cplx(0.0));
  t.setActive({"vtas", "freq", "growth"});
  EXPECT_THROW(t.setValue("vtas", cplx(300.0, 1.0)), flaps::Error);
  // s and p are complex (table 5.1); a user parameter may be (5.4.1).
  EXPECT_NO_THROW(t.define("s = (3.14 + i6.28)"));
  EXPECT_NO_THROW(t.define("gain = (1+2i)"));
  EXPECT_EQ(t.value("gain"), cplx(1.0, 2.0));
}

// Issue 17.5: the limits are the acceptable values (5.1).
TEST(Table, LimitsAreEnforced) {
  ParameterTable t;
  // 5.8 calls this a valid definition; using the value is the error.
  t.define("Ail(Aileron Freq) [0:10]<HZPRS> = 12345");
  try {
    t.evaluate();
    ADD_FAILURE();
  } catch (const flaps::Error& e) {
    EXPECT_NE(std::string(e.what()).find("Ail = 12345 is outside its limits [0:10]"), std::string::npos) << e.what();
  }
  t.define("Ail = 5");
  EXPECT_NO_THROW(t.evaluate());
  t.define("dpress = (2, 3, 20000)");  // psf, [0:13000]
  EXPECT_THROW(t.evaluate(), flaps::Error);
  t.define("dpress = (2, 3, 4)");
  EXPECT_NO_THROW(t.evaluate());
  t.setFixed("alt", 300000.0);
  EXPECT_THROW(t.evaluate(), flaps::Error);
  EXPECT_THROW(t.checkValue("alt", 300000.0), flaps::Error);
  EXPECT_NO_THROW(t.checkValue("alt", 30000.0));
  // A value then narrower limits: evaluate() holds the value to them.
  t.define("alt = 0");
  t.define("mach = 0.9");
  t.define("vtas = 300");
  EXPECT_NO_THROW(t.evaluate());
  t.define("mach[0:0.8]");
  EXPECT_THROW(t.evaluate(), flaps::Error);
  t.define("mach = 0.7");
  EXPECT_NO_THROW(t.evaluate());
  // Defaults are not values given: freq = 0 below its minimum of 0.01 is fine.
  EXPECT_NO_THROW(ParameterTable().evaluate());
}

// Issue 17.3: literals beyond the range of a double are errors at their column.
TEST(Table, OutOfRangeLiteralsAreErrors) {
  ParameterTable t;
  std::complex<double> z;
  EXPECT_FALSE(parseScalar("1e400", z));
  EXPECT_FALSE(parseScalar("(1+i1e400)", z));
  try {
    t.define("x = 1e400", flaps::SourceLoc{"deck.ax", 4, 7, "", ""});
    ADD_FAILURE();
  } catch (const flaps::Error& e) {
    EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos) << e.what();
    EXPECT_EQ(e.where().column, 11);
  }
  EXPECT_THROW(Equation::parse("2*1e400"), flaps::Error);
  EXPECT_THROW(Equation::parse("(1e999+i2)*x"), flaps::Error);
  EXPECT_THROW(t.define("x[0:1e309]"), flaps::Error);
  EXPECT_NO_THROW(Equation::parse("1.7e308*x"));
}

// mid{p=v} derivation: only what the names need is computed.
TEST(Table, EvaluateForComputesOnlyWhatIsNeeded) {
  ParameterTable t;
  t.setFixed("alt", 35000.0);
  t.setFixed("vtas", 500.0);
  t.define("ot = \"gc[3]\"");  // would fail outside a solver
  std::set<std::string> read;
  ASSERT_NO_THROW(read = t.evaluateFor({"mach", "dpress"}));
  EXPECT_TRUE(read.count("alt") && read.count("vtas") && read.count("vsound") && read.count("rho"));
  EXPECT_FALSE(read.count("ot"));
  EXPECT_TRUE(t.get("mach").determined);
  EXPECT_FALSE(t.get("ot").determined);
  EXPECT_THROW(t.evaluate(), flaps::Error);
}
