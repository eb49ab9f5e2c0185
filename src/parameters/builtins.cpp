// The standard parameters (manual 5.5, table 5.1) and their built-in equations
// (5.5.1 and appendix M), in internal units: in, lbf, sec, rad; alt in ft, temp in K.
//
// Where 5.5.1 is garbled or silent the physically consistent form is used and
// documented in docs/parameters.md:
//  * 5.21 reads Vt = M/a; the equation is Vt = M a.
//  * 5.8 (mach from vcas) omits the static pressure; the inverse of M.22 is used:
//      dP/Psl = (1 + Vc^2/(5 a0^2))^3.5 - 1,  M^2 = 5 [ (dP/P + 1)^(1/3.5) - 1 ],
//    with 5 a0^2 = (2/(gamma-1)) gamma Psl/rhosl (8.97e8 in^2/s^2 in the manual).
//  * vcas from mach and spress is M.22 (the definition M.19 with the impact
//    pressure of M.10); 5.17, which uses q for the impact pressure, is kept as
//    the last resort when only dpress is known.
//  * Equations added because a flutter engineer needs them to close common
//    cases (each is exact): rho = 2q/Vt^2, alt = z(P), vsound = sqrt(gamma R T),
//    rho = P/(R T), q = gamma P M^2/2 (M.24), freq = Im s, sigma = rfr Vt,
//    rfr = sigma/Vt (decisions.md), p = rfr + i rfi, rfi = Im p, rfr = Re p,
//    s = p Vt, cdpress = rhosl Vc^2/2 and vcas = sqrt(2 cdpress/rhosl).
#include <cmath>

#include "flaps/parameters/atmosphere.h"
#include "flaps/parameters/table.h"

namespace flaps::parameters {

namespace {

using V = const std::vector<Ad>&;
constexpr double g = atmos::kGamma;
const double kRho0 = atmos::kRho0;
const double kP0 = atmos::kP0;
// (2/(gamma-1)) gamma Psl/rhosl = 5 a0^2 for gamma = 1.4.
const double kCasScale = 2.0 / (g - 1.0) * g * atmos::kP0 / atmos::kRho0;
const double kExp = (g - 1.0) / g;  // 0.285714...

Ad casFromImpact(const Ad& dp) {  // M.19
  return sqrt(kCasScale * (pow(dp / kP0 + 1.0, kExp) - 1.0));
}
Ad impactFromMach(const Ad& m, const Ad& p) {  // P0 - P from M.10
  return p * (pow(1.0 + 0.5 * (g - 1.0) * m * m, 1.0 / kExp) - 1.0);
}

Ad j(const Ad& re, const Ad& im) { return re + cplx(0.0, 1.0) * im; }

}  // namespace

const std::vector<BuiltinEquation>& builtinEquations() {
  static const std::vector<BuiltinEquation> all = {
      {"alt", {"rho"}, "5.1: alt = z(rho)", [](V a) { return atmos::altitudeFromDensity(a[0]); }},
      {"alt", {"spress"}, "alt = z(spress)", [](V a) { return atmos::altitudeFromPressure(a[0]); }},
      {"dpress", {"rho", "vtas"}, "5.2: dpress = rho*vtas^2/2", [](V a) { return 0.5 * a[0] * a[1] * a[1]; }},
      {"dpress", {"veas"}, "5.3: dpress = rho(0)*veas^2/2", [](V a) { return 0.5 * kRho0 * a[0] * a[0]; }},
      {"dpress", {"spress", "mach"}, "M.24: dpress = gamma*spress*mach^2/2",
       [](V a) { return 0.5 * g * a[0] * a[1] * a[1]; }},
      {"cdpress", {"vcas"}, "cdpress = rho(0)*vcas^2/2", [](V a) { return 0.5 * kRho0 * a[0] * a[0]; }},
      {"freq", {"rfi", "vtas"}, "5.4: freq = rfi*vtas", [](V a) { return a[0] * a[1]; }},
      {"freq", {"sigma", "growth"}, "5.5: freq = 2*sigma/growth", [](V a) { return 2.0 * a[0] / a[1]; }},
      {"freq", {"s"}, "freq = Im(s)", [](V a) { return imagPart(a[0]); }},
      {"growth", {"sigma", "freq"}, "5.6: growth = 2*sigma/freq", [](V a) { return 2.0 * a[0] / a[1]; }},
      {"mach", {"vtas", "vsound"}, "5.7: mach = vtas/vsound", [](V a) { return a[0] / a[1]; }},
      {"mach", {"vcas", "spress"}, "5.8/M.22: mach from vcas and spress",
       [](V a) {
         const Ad dp = kP0 * (pow(1.0 + a[0] * a[0] / kCasScale, 1.0 / kExp) - 1.0);
         return sqrt(2.0 / (g - 1.0) * (pow(dp / a[1] + 1.0, kExp) - 1.0));
       }},
      {"p", {"s", "vtas"}, "5.9: p = s/vtas", [](V a) { return a[0] / a[1]; }},
      {"p", {"rfr", "rfi"}, "5.9: p = rfr + i*rfi", [](V a) { return j(a[0], a[1]); }},
      {"rfi", {"freq", "vtas"}, "5.10: rfi = freq/vtas", [](V a) { return a[0] / a[1]; }},
      {"rfi", {"p"}, "rfi = Im(p)", [](V a) { return imagPart(a[0]); }},
      {"rfr", {"sigma", "vtas"}, "rfr = sigma/vtas", [](V a) { return a[0] / a[1]; }},
      {"rfr", {"p"}, "rfr = Re(p)", [](V a) { return realPart(a[0]); }},
      {"rho", {"alt"}, "5.11: rho = rho(alt)", [](V a) { return atmos::density(a[0]); }},
      {"rho", {"dpress", "vtas"}, "rho = 2*dpress/vtas^2", [](V a) { return 2.0 * a[0] / (a[1] * a[1]); }},
      {"rho", {"spress", "temp"}, "rho = spress/(R*temp)", [](V a) { return a[0] / (atmos::kGasR * a[1]); }},
      {"s", {"sigma", "freq"}, "5.12: s = sigma + i*freq", [](V a) { return j(a[0], a[1]); }},
      {"s", {"p", "vtas"}, "s = p*vtas", [](V a) { return a[0] * a[1]; }},
      {"sigma", {"growth", "freq"}, "5.13: sigma = growth*freq/2", [](V a) { return 0.5 * a[0] * a[1]; }},
      {"sigma", {"s"}, "5.14: sigma = Re(s)", [](V a) { return realPart(a[0]); }},
      {"sigma", {"rfr", "vtas"}, "sigma = rfr*vtas", [](V a) { return a[0] * a[1]; }},
      {"spress", {"alt"}, "5.15: spress = P(alt)", [](V a) { return atmos::pressure(a[0]); }},
      {"temp", {"alt"}, "temp = T(alt)", [](V a) { return atmos::temperature(a[0]); }},
      {"tpress", {"spress", "dpress"}, "5.16: tpress = spress + dpress", [](V a) { return a[0] + a[1]; }},
      {"vcas", {"mach", "spress"}, "M.22: vcas from mach and spress",
       [](V a) { return casFromImpact(impactFromMach(a[0], a[1])); }},
      {"vcas", {"cdpress"}, "vcas = sqrt(2*cdpress/rho(0))", [](V a) { return sqrt(2.0 * a[0] / kRho0); }},
      {"vcas", {"dpress"}, "5.17: vcas from dpress (incompressible impact pressure)",
       [](V a) { return casFromImpact(a[0]); }},
      {"veas", {"vtas", "rho"}, "5.18: veas = vtas*sqrt(rho/rho(0))", [](V a) { return a[0] * sqrt(a[1] / kRho0); }},
      {"veas", {"dpress"}, "5.19: veas = sqrt(2*dpress/rho(0))", [](V a) { return sqrt(2.0 * a[0] / kRho0); }},
      {"vsound", {"alt"}, "5.20: vsound = a(alt)", [](V a) { return atmos::sonic(a[0]); }},
      {"vsound", {"temp"}, "vsound = sqrt(gamma*R*temp)", [](V a) { return sqrt(g * atmos::kGasR * a[0]); }},
      {"vtas", {"mach", "vsound"}, "5.21: vtas = mach*vsound", [](V a) { return a[0] * a[1]; }},
      {"vtas", {"freq", "rfi"}, "5.22: vtas = freq/rfi", [](V a) { return a[0] / a[1]; }},
      {"vtas", {"dpress", "rho"}, "5.23: vtas = sqrt(2*dpress/rho)", [](V a) { return sqrt(2.0 * a[0] / a[1]); }},
      {"vtas", {"veas", "rho"}, "5.24: vtas = veas*sqrt(rho(0)/rho)", [](V a) { return a[0] * sqrt(kRho0 / a[1]); }},
  };
  return all;
}

const std::vector<std::string>& standardDefinitions() {
  static const std::vector<std::string> defs = {
      "alt(Altitude)[-10000:250000]<ft> = 0",
      "cdpress(Calib Dyn Press)[0:13000]<144 psf/psi> = 0",
      "dpress(Dynamic Pressure)[0:13000]<144 psf/psi> = 0",
      "freq(Frequency)[.01:50]<HZPRS> = 0",
      "growth(Growth Rate) = 0",
      "mach(Mach Number)[0:1] = 0",
      "p(Complex Reduced Freq) = 0",
      "rfi(Reduced Frequency)[0:100] = 0",
      "rfr(Real Part of p) = 0",
      "rho(Std Atm Density)[0:1]<20736 (sl/ft^3)/(lbf-sec^2/in^4)> = 0",
      "s(Characteristic Exponent) = 0",
      "sdamp(Structural Damping) = 0",
      "sigma(Real(Char. Exp))<HZPRS> = 0",
      "spin(Rotation Rate)<rad/sec> = 0",
      "spress(Static Pressure)[0:13000]<144 psf/psi> = 0",
      "temp(Static Temperature)[0:660]<1 (deg K)/(deg K)> = 0",
      "tpress(Stagnation Pressure)[0:13000]<144 psf/psi> = 0",
      "vcas(Velocity (CAS))[0:1000]<KPIPS> = 0",
      "veas(Velocity (EAS))[0:1000]<KPIPS> = 0",
      "vsound(Sonic Velocity)[0:1000]<KPIPS> = 0",
      "vtas(Velocity (TAS))[0:1000]<KPIPS> = 0",
  };
  return defs;
}

}  // namespace flaps::parameters
