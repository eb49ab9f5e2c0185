#include "flaps/parameters/atmosphere.h"

#include <array>
#include <cmath>
#include <sstream>

#include "flaps/core/error.h"

namespace flaps::parameters::atmos {

namespace {

constexpr double kR0 = 6356.766;      // km, effective earth radius of the 1976 model
// g0 M0 / R* in K/km from the standard's primary constants (34.163195 rounded).
constexpr double kK = 9.80665 * 28.9644 / 8.31432;
constexpr double kKmPerFt = 0.0003048;
constexpr double kTopH = 84.852;      // km geopotential, top of the last layer

struct Table {
  std::array<Layer, kLayers> l;
  std::array<double, kLayers> rhob;
  Table() {
    const double hb[kLayers] = {0, 11, 20, 32, 47, 51, 71};
    const double lapse[kLayers] = {-6.5, 0, 1.0, 2.8, 0, -2.8, -2.0};
    double tb = kT0, pb = kP0;
    for (int i = 0; i < kLayers; ++i) {
      l[i] = {hb[i], lapse[i], tb, pb};
      rhob[i] = pb / (kGasR * tb);
      if (i + 1 < kLayers) {
        const double dh = hb[i + 1] - hb[i];
        const double t1 = tb + lapse[i] * dh;
        pb = lapse[i] == 0.0 ? pb * std::exp(-kK * dh / tb) : pb * std::pow(tb / t1, kK / lapse[i]);
        tb = t1;
      }
    }
  }
};

const Table& table() {
  static const Table t;
  return t;
}

std::string fmt(double v) {
  std::ostringstream o;
  o.precision(8);
  o << v;
  return o.str();
}

double realArg(const Ad& a, const char* what) {
  if (a.imag() != 0.0 || !std::isfinite(a.real()))
    throw Error(std::string("standard atmosphere: ") + what + " must be a finite real number, not (" +
                fmt(a.real()) + "," + fmt(a.imag()) + ")");
  return a.real();
}

// Geopotential altitude (km) from geometric altitude (ft).
Ad geopotential(const Ad& altFt) {
  const Ad z = altFt * kKmPerFt;
  return kR0 * z / (kR0 + z);
}

// A layer starts at its base; 1e-9 km of slack keeps an altitude given at a base
// (which may round to just below it) in the layer above, whose slope is used there.
int layerOfH(double h) {
  int i = 0;
  while (i + 1 < kLayers && h >= table().l[i + 1].hb - 1e-9) ++i;
  return i;
}

void checkAlt(double ft) {
  if (ft < kMinAltFt || ft > kMaxAltFt)
    throw Error("standard atmosphere: altitude " + fmt(ft) + " ft is outside the model (" +
                fmt(kMinAltFt) + " to " + fmt(kMaxAltFt) + " ft)");
}

Ad layerTemperature(const Layer& b, const Ad& h) { return b.tb + b.lapse * (h - b.hb); }

Ad layerPressure(const Layer& b, const Ad& h, const Ad& t) {
  if (b.lapse == 0.0) return b.pb * exp(-kK * (h - b.hb) / b.tb);
  return b.pb * pow(b.tb / t, kK / b.lapse);
}

// Geometric altitude (ft) from geopotential altitude (km).
Ad geometricFt(const Ad& h) { return kR0 * h / (kR0 - h) / kKmPerFt; }

}  // namespace

const Layer* layers() { return table().l.data(); }

double seaLevelSonic() { return std::sqrt(kGamma * kGasR * kT0); }

State at(const Ad& altFt) {
  checkAlt(realArg(altFt, "altitude"));
  const Ad h = geopotential(altFt);
  const Layer& b = table().l[layerOfH(h.real())];
  State s;
  s.temperature = layerTemperature(b, h);
  s.pressure = layerPressure(b, h, s.temperature);
  s.density = s.pressure / (kGasR * s.temperature);
  s.sonic = sqrt(kGamma * kGasR * s.temperature);
  return s;
}

Ad temperature(const Ad& altFt) { return at(altFt).temperature; }
Ad pressure(const Ad& altFt) { return at(altFt).pressure; }
Ad density(const Ad& altFt) { return at(altFt).density; }
Ad sonic(const Ad& altFt) { return at(altFt).sonic; }

namespace {
// Top-of-model values, the lower limits of the inverse look-ups.
double minPressure() {
  const Layer& b = table().l[kLayers - 1];
  return layerPressure(b, kTopH, layerTemperature(b, kTopH)).real();
}
double maxPressure() { return pressure(kMinAltFt).real(); }
double minDensity() {
  const Layer& b = table().l[kLayers - 1];
  const Ad t = layerTemperature(b, kTopH);
  return (layerPressure(b, kTopH, t) / (kGasR * t)).real();
}
double maxDensity() { return density(kMinAltFt).real(); }
}  // namespace

Ad altitudeFromPressure(const Ad& p) {
  const double pv = realArg(p, "static pressure");
  if (!(pv >= minPressure() && pv <= maxPressure()))
    throw Error("standard atmosphere: static pressure " + fmt(pv) +
                " lbf/in^2 is outside the model (" + fmt(minPressure()) + " to " +
                fmt(maxPressure()) + ")");
  int i = 0;
  while (i + 1 < kLayers && pv <= table().l[i + 1].pb) ++i;
  const Layer& b = table().l[i];
  Ad h;
  if (b.lapse == 0.0) {
    h = b.hb - (b.tb / kK) * log(p / b.pb);
  } else {
    // T/Tb = (p/pb)^(-L/k), then H from the linear temperature profile.
    const Ad t = b.tb * pow(p / b.pb, -b.lapse / kK);
    h = b.hb + (t - b.tb) / b.lapse;
  }
  return geometricFt(h);
}

Ad altitudeFromDensity(const Ad& rho) {
  const double rv = realArg(rho, "density");
  if (!(rv >= minDensity() && rv <= maxDensity()))
    throw Error("standard atmosphere: density " + fmt(rv) +
                " lbf sec^2/in^4 is outside the model (" + fmt(minDensity()) + " to " +
                fmt(maxDensity()) + ")");
  const Table& tb = table();
  int i = 0;
  while (i + 1 < kLayers && rv <= tb.rhob[i + 1]) ++i;
  const Layer& b = tb.l[i];
  Ad h;
  if (b.lapse == 0.0) {
    h = b.hb - (b.tb / kK) * log(rho / tb.rhob[i]);
  } else {
    // rho/rhob = (T/Tb)^(-(k/L + 1)), so T/Tb = (rho/rhob)^(-L/(k + L)).
    const Ad t = b.tb * pow(rho / tb.rhob[i], -b.lapse / (kK + b.lapse));
    h = b.hb + (t - b.tb) / b.lapse;
  }
  return geometricFt(h);
}

}  // namespace flaps::parameters::atmos
