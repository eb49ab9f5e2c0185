// The 1976 standard atmosphere against algorithms.md and the published 1976
// tables, its derivatives against finite differences (also at the layer
// bases, one-sided), and the inverse look-ups.
#include <gtest/gtest.h>

#include <cmath>

#include "flaps/core/error.h"
#include "flaps/parameters/atmosphere.h"

using namespace flaps::parameters;

namespace {
constexpr double kR0 = 6356.766;
// Geometric altitude (ft) of geopotential altitude H (km).
double ftOfH(double h) { return kR0 * h / (kR0 - h) * 1000.0 / 0.3048; }
constexpr double kPsiPerPa = 1.0 / 6894.757293168361;
constexpr double kKgm3PerInternal = 515.3788183931961 * 20736.0;  // (kg/m^3) per (lbf s^2/in^4)
double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }
}  // namespace

TEST(Atmosphere, SeaLevelInInternalUnits) {
  const auto s = atmos::at(0.0);
  // algorithms.md: p0 = 14.695949 psi, rho0 = 1.146264e-7, a0 = 13397.40 in/s, T0 = 288.15 K.
  EXPECT_NEAR(s.temperature.real(), 288.15, 1e-12);
  EXPECT_LT(rel(s.pressure.real(), 14.695949), 5e-8);
  // algorithms.md's 1.146264e-7 is 1.225 kg/m^3 rounded; its own p0/(R T0) gives
  // 1.1462628e-7, so the two agree to 1.1e-6.
  EXPECT_LT(rel(s.density.real(), 1.146264e-7), 1.2e-6);
  EXPECT_LT(rel(s.density.real(), 1.1462628e-7), 1e-7);
  EXPECT_LT(rel(s.sonic.real(), 13397.40), 5e-7);
  // SI: 1.225 kg/m^3, 340.294 m/s.
  EXPECT_LT(rel(s.density.real() * kKgm3PerInternal, 1.225), 1e-4);
  EXPECT_LT(rel(s.sonic.real() * 0.0254, 340.294), 2e-6);
}

TEST(Atmosphere, CheckValueAt250000ft) {
  const auto s = atmos::at(250000.0);
  EXPECT_LT(rel(s.temperature.real(), 206.055), 3e-6);
  EXPECT_LT(rel(s.pressure.real(), 2.8552e-4), 5e-5);
  EXPECT_LT(rel(s.density.real(), 3.1142e-12), 5e-5);
  EXPECT_LT(rel(s.sonic.real(), 11329.3), 5e-6);
}

TEST(Atmosphere, LayerBasesMatch1976Tables) {
  // Geopotential base (km), T (K), p/p0 from algorithms.md, p (Pa) and rho (kg/m^3)
  // from the 1976 standard's tables (density to the 5 digits published).
  struct Row {
    double h, t, ratio, pa, rho;
  };
  const Row rows[] = {
      {0, 288.15, 1.0, 101325.0, 1.2250},
      {11, 216.65, 2.233611e-1, 22632.06, 0.36392},
      {20, 216.65, 5.403295e-2, 5474.889, 0.088035},
      {32, 228.65, 8.566678e-3, 868.0187, 0.013225},
      {47, 270.65, 1.094560e-3, 110.9063, 0.0014275},
      {51, 270.65, 6.606353e-4, 66.93887, 8.6160e-4},
      {71, 214.65, 3.904683e-5, 3.956420, 6.4211e-5},
  };
  for (const auto& r : rows) {
    const auto s = atmos::at(ftOfH(r.h));
    EXPECT_NEAR(s.temperature.real(), r.t, 1e-9) << r.h;
    EXPECT_LT(rel(s.pressure.real() / atmos::kP0, r.ratio), 3e-6) << r.h;
    EXPECT_LT(rel(s.pressure.real() / kPsiPerPa, r.pa), 3e-6) << r.h;
    EXPECT_LT(rel(s.density.real() * kKgm3PerInternal, r.rho), 5e-5) << r.h;  // 5 digits published
  }
}

TEST(Atmosphere, DerivativesAgreeWithValues) {
  const double alts[] = {-10000, 0.5, 5000, 20000, 35000, 36089.24, 50000, 65616.8, 80000, 104987,
                         150000, 167323, 200000, 232940, 250000, 280000};
  for (double z : alts) {
    const auto s = atmos::at(Ad::variable(z, 0, 1));
    const double h = 0.5;
    const auto up = atmos::at(z + h), dn = atmos::at(z - h), c = atmos::at(z);
    const auto check = [&](const Ad& ad, double vu, double vd, double vc, const char* what) {
      // Central difference; at a layer base (kink) compare with the one-sided
      // difference on the side whose formula is used (the layer above).
      const double central = (vu - vd) / (2 * h);
      const double forward = (vu - vc) / h;
      const double d = ad.d(0).real();
      const bool ok = std::abs(d - central) <= 1e-5 * std::abs(central) + 1e-14 ||
                      std::abs(d - forward) <= 1e-4 * std::abs(forward) + 1e-14;
      EXPECT_TRUE(ok) << what << " at " << z << " ft: ad " << d << " central " << central << " forward "
                      << forward;
    };
    check(s.temperature, up.temperature.real(), dn.temperature.real(), c.temperature.real(), "T");
    check(s.pressure, up.pressure.real(), dn.pressure.real(), c.pressure.real(), "p");
    check(s.density, up.density.real(), dn.density.real(), c.density.real(), "rho");
    check(s.sonic, up.sonic.real(), dn.sonic.real(), c.sonic.real(), "a");
  }
}

TEST(Atmosphere, OneSidedDerivativeAtEachLayerBase) {
  for (int i = 1; i < atmos::kLayers; ++i) {
    const double z = ftOfH(atmos::layers()[i].hb);
    const Ad t = atmos::temperature(Ad::variable(z, 0, 1));
    // The temperature slope above the base is the new lapse rate, dT/dz = L dH/dz.
    const double dHdz = kR0 * kR0 / std::pow(kR0 + z * 0.0003048, 2) * 0.0003048;
    EXPECT_NEAR(t.d(0).real(), atmos::layers()[i].lapse * dHdz, 1e-12) << i;
  }
}

TEST(Atmosphere, InverseLookUps) {
  for (double z : {-12000.0, 0.0, 10000.0, 36089.24, 45000.0, 70000.0, 120000.0, 160000.0, 200000.0, 250000.0}) {
    const double rho = atmos::density(z).real(), p = atmos::pressure(z).real();
    const Ad zr = atmos::altitudeFromDensity(Ad::variable(rho, 0, 1));
    const Ad zp = atmos::altitudeFromPressure(Ad::variable(p, 0, 1));
    EXPECT_NEAR(zr.real(), z, 1e-7 * std::max(1.0, std::abs(z))) << z;
    EXPECT_NEAR(zp.real(), z, 1e-7 * std::max(1.0, std::abs(z))) << z;
    // Derivative of the inverse is the reciprocal of the forward derivative.
    const Ad fr = atmos::density(Ad::variable(z, 0, 1));
    const Ad fp = atmos::pressure(Ad::variable(z, 0, 1));
    EXPECT_LT(rel(zr.d(0).real(), 1.0 / fr.d(0).real()), 1e-9) << z;
    EXPECT_LT(rel(zp.d(0).real(), 1.0 / fp.d(0).real()), 1e-9) << z;
  }
}

TEST(Atmosphere, OutOfRangeIsAnError) {
  EXPECT_THROW(atmos::at(300000.0), flaps::Error);
  EXPECT_THROW(atmos::at(-20000.0), flaps::Error);
  EXPECT_THROW(atmos::at(std::nan("")), flaps::Error);
  EXPECT_THROW(atmos::at(Ad(cplx(1000.0, 1.0))), flaps::Error);
  EXPECT_THROW(atmos::altitudeFromDensity(1.0), flaps::Error);
  EXPECT_THROW(atmos::altitudeFromDensity(-1e-8), flaps::Error);
  EXPECT_THROW(atmos::altitudeFromPressure(0.0), flaps::Error);
}
