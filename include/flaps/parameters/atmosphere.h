// The U.S. Standard Atmosphere 1976 up to 86 km geometric (282,152 ft), which
// covers the manual's 250,000 ft limit (manual 5.5.1 eqs 5.1, 5.11, 5.15, 5.20;
// 7.4.1; algorithms.md "Standard atmosphere").
//
// Altitude z is geometric, in feet (the internal and external unit of alt in
// manual table 5.1). The model works in geopotential altitude
//   H = r0 z / (r0 + z),  r0 = 6356.766 km,
// with seven layers of constant lapse rate L (K/km) from base Hb, Tb, pb:
//   T = Tb + L (H - Hb)
//   p = pb (Tb / T)^(k / L)          (L != 0),  k = g0 M0 / R* = 34.163195 K/km (computed from g0, M0, R*)
//   p = pb exp(-k (H - Hb) / Tb)     (L == 0)
//   rho = p / (R T),  a = sqrt(gamma R T),  R = R*/M0 = 287.05287 J/(kg K), gamma = 1.4.
// Base pressures pb are obtained by integrating the layers from p0 = 101325 Pa,
// so p is continuous (the tabulated ratios of algorithms.md are a test check).
//
// Results are in internal units: K, lbf/in^2, lbf sec^2/in^4, in/sec.
// All functions take and return Ad numbers so that derivatives with respect to
// the active parameters flow through the atmosphere exactly. T, rho and a have
// a kink at each layer base (the lapse rate jumps); there the derivative of the
// layer above is used (one-sided, consistent with the value of that layer).
//
// Inverse look-ups (altitude from density or static pressure) invert the layer
// formulas in closed form, so they are exact inverses and differentiable.
// Arguments outside the model give a flaps::Error.
#pragma once

#include "flaps/parameters/ad.h"

namespace flaps::parameters::atmos {

inline constexpr double kGamma = 1.4;
inline constexpr double kFtPerM = 1.0 / 0.3048;
inline constexpr double kInPerM = 1.0 / 0.0254;
// Gas constant for air, R* / M0 = 8.31432 / 0.0289644 = 287.05287 J/(kg K) as the
// 1976 standard defines it (algorithms.md rounds it to 287.0531), in internal
// units in^2/(sec^2 K).
inline constexpr double kGasRSI = 8.31432 / 0.0289644;
inline constexpr double kGasR = kGasRSI * kInPerM * kInPerM;
// lbf per newton.
inline constexpr double kLbfPerN = 1.0 / 4.4482216152605;
// Sea-level values in internal units.
inline constexpr double kT0 = 288.15;
inline constexpr double kP0 = 101325.0 * kLbfPerN / (kInPerM * kInPerM);  // lbf/in^2
inline constexpr double kRho0 = kP0 / (kGasR * kT0);                      // lbf sec^2/in^4
// Altitude range of the model (ft): -5 km to 86 km geometric.
inline constexpr double kMinAltFt = -5000.0 * kFtPerM;
inline constexpr double kMaxAltFt = 86000.0 * kFtPerM;

double seaLevelSonic();  // sqrt(gamma R T0), in/sec

struct State {
  Ad temperature;  // K
  Ad pressure;     // lbf/in^2
  Ad density;      // lbf sec^2/in^4
  Ad sonic;        // in/sec
};

// Properties at geometric altitude altFt (ft).
State at(const Ad& altFt);
Ad temperature(const Ad& altFt);
Ad pressure(const Ad& altFt);
Ad density(const Ad& altFt);
Ad sonic(const Ad& altFt);

// Geometric altitude (ft) where the density / static pressure has the given value.
Ad altitudeFromDensity(const Ad& rho);
Ad altitudeFromPressure(const Ad& p);

// Layer table (geopotential base km, lapse K/km, base temperature K, base pressure psi).
struct Layer {
  double hb, lapse, tb, pb;
};
inline constexpr int kLayers = 7;  // bases 0, 11, 20, 32, 47, 51, 71 km; the last ends at 84.852 km
const Layer* layers();

}  // namespace flaps::parameters::atmos
