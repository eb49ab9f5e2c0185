// Axis ticks: 1-2-5 steps for linear axes, decades for log axes.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "flaps/visualization/plot.h"

namespace flaps::visualization {

std::string tickLabel(double v, double step) {
  if (!std::isfinite(v)) return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
  step = std::fabs(step);
  // Values that are tiny compared with the step are zero (avoids "-0" and 1e-17).
  if (step > 0 && std::fabs(v) < step * 1e-9) v = 0;
  char buf[64];
  const double mag = std::max(std::fabs(v), step);
  if (v != 0 && (mag >= 1e6 || mag < 1e-4)) {
    // Scientific: as many digits as the step needs relative to the value.
    int digits = 0;
    if (step > 0) digits = std::clamp(static_cast<int>(std::floor(std::log10(mag))) -
                                          static_cast<int>(std::floor(std::log10(step) + 1e-9)), 0, 15);
    std::snprintf(buf, sizeof buf, "%.*e", digits, v);
    // "1.5e+06" -> "1.5e6", "2e-05" -> "2e-5"
    std::string s = buf;
    auto e = s.find('e');
    std::string mant = s.substr(0, e), ex = s.substr(e + 1);
    int exv = std::atoi(ex.c_str());
    return mant + "e" + std::to_string(exv);
  }
  int decimals = 0;
  if (step > 0) decimals = std::clamp(-static_cast<int>(std::floor(std::log10(step) + 1e-9)), 0, 15);
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

Ticks linearTicks(double lo, double hi, bool expand, int count) {
  Ticks t;
  if (!std::isfinite(lo) || !std::isfinite(hi)) { lo = 0; hi = 1; }
  if (lo > hi) std::swap(lo, hi);
  if (hi - lo <= std::fabs(hi) * 1e-12 || hi == lo) {
    // A constant: give it a range of its own size (or one) around it.
    const double d = lo == 0 ? 1 : std::fabs(lo) * 0.1;
    lo -= d;
    hi += d;
  }
  count = std::max(count, 2);
  const double raw = (hi - lo) / count;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  double step = 10 * p;
  for (double m : {1.0, 2.0, 5.0})
    if (m * p >= raw * (1 - 1e-9)) { step = m * p; break; }
  if (expand) {
    lo = std::floor(lo / step + 1e-9) * step;
    hi = std::ceil(hi / step - 1e-9) * step;
  }
  t.lo = lo;
  t.hi = hi;
  const double first = std::ceil(lo / step - 1e-9);
  for (double k = first;; k += 1) {
    double v = k * step;
    if (v > hi + step * 1e-9) break;
    if (t.at.size() > 1000) break;  // defensive; cannot happen with a sane step
    t.at.push_back(v);
    t.labels.push_back(tickLabel(v, step));
  }
  return t;
}

Ticks logTicks(double lo, double hi, bool expand) {
  Ticks t;
  if (!(lo > 0) || !std::isfinite(lo)) lo = hi > 0 && std::isfinite(hi) ? hi / 100 : 1;
  if (!(hi > 0) || !std::isfinite(hi)) hi = lo * 100;
  if (lo > hi) std::swap(lo, hi);
  if (hi / lo < 1 + 1e-12) { lo /= 10; hi *= 10; }
  double e0 = std::log10(lo), e1 = std::log10(hi);
  if (expand) {
    e0 = std::floor(e0 + 1e-9);
    e1 = std::ceil(e1 - 1e-9);
    lo = std::pow(10.0, e0);
    hi = std::pow(10.0, e1);
  }
  t.lo = lo;
  t.hi = hi;
  const bool subticks = e1 - e0 < 2.5;
  // Skip decades when there are very many, to keep labels readable.
  const int every = std::max(1, static_cast<int>(std::ceil((e1 - e0) / 10)));
  for (int k = static_cast<int>(std::floor(e0)); k <= static_cast<int>(std::ceil(e1)); ++k) {
    const double d = std::pow(10.0, k);
    for (double m : {1.0, 2.0, 5.0}) {
      if (m != 1 && !subticks) continue;
      if (m == 1 && k % every != 0) continue;
      const double v = m * d;
      if (v < lo * (1 - 1e-9) || v > hi * (1 + 1e-9)) continue;
      t.at.push_back(v);
      t.labels.push_back(tickLabel(v, v));
    }
  }
  return t;
}

}  // namespace flaps::visualization
