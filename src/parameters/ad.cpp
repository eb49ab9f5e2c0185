#include "flaps/parameters/ad.h"

#include <cmath>

namespace flaps::parameters {

void Gradient::resize(std::size_t n) {
  if (n == n_) return;
  if (n <= kInline) {
    if (n_ > kInline) {
      for (std::size_t i = 0; i < n; ++i) inl_[i] = heap_[i];
      heap_.clear();
    }
    for (std::size_t i = n_; i < n; ++i) inl_[i] = 0.0;
  } else {
    if (n_ <= kInline) {
      heap_.assign(n, cplx(0.0));
      for (std::size_t i = 0; i < n_; ++i) heap_[i] = inl_[i];
    } else {
      heap_.resize(n, cplx(0.0));
    }
  }
  n_ = n;
}

bool Gradient::allZero() const {
  for (std::size_t i = 0; i < n_; ++i)
    if ((*this)[i] != cplx(0.0)) return false;
  return true;
}

Ad Ad::variable(cplx v, std::size_t index, std::size_t n) {
  Gradient g(n);
  g[index] = 1.0;
  return Ad(v, std::move(g));
}

namespace {
// Makes g at least as long as h (missing entries are zero).
void widen(Gradient& g, const Gradient& h) {
  if (h.size() > g.size()) g.resize(h.size());
}
}  // namespace

Ad& Ad::operator+=(const Ad& b) {
  widen(g_, b.g_);
  for (std::size_t i = 0; i < b.g_.size(); ++i) g_[i] += b.g_[i];
  v_ += b.v_;
  return *this;
}

Ad& Ad::operator-=(const Ad& b) {
  widen(g_, b.g_);
  for (std::size_t i = 0; i < b.g_.size(); ++i) g_[i] -= b.g_[i];
  v_ -= b.v_;
  return *this;
}

Ad& Ad::operator*=(const Ad& b) {
  // d(ab) = b da + a db
  for (std::size_t i = 0; i < g_.size(); ++i) g_[i] *= b.v_;
  widen(g_, b.g_);
  for (std::size_t i = 0; i < b.g_.size(); ++i) g_[i] += v_ * b.g_[i];
  v_ *= b.v_;
  return *this;
}

Ad& Ad::operator/=(const Ad& b) {
  // d(a/b) = (da - (a/b) db) / b
  const cplx q = v_ / b.v_;
  widen(g_, b.g_);
  for (std::size_t i = 0; i < g_.size(); ++i) g_[i] = (g_[i] - q * b.g_.at(i)) / b.v_;
  v_ = q;
  return *this;
}

Ad operator+(Ad a, const Ad& b) { return a += b; }
Ad operator-(Ad a, const Ad& b) { return a -= b; }
Ad operator*(Ad a, const Ad& b) { return a *= b; }
Ad operator/(Ad a, const Ad& b) { return a /= b; }
Ad operator-(const Ad& a) {
  // -(x + 0i) is x - 0i in IEEE arithmetic; keep +0 so that sqrt(-4) is +2i, as
  // for the literal, and not the other side of the branch cut.
  const cplx v = a.value();
  Ad r(cplx(-v.real(), v.imag() == 0.0 ? 0.0 : -v.imag()), a.gradient());
  for (std::size_t i = 0; i < r.gradient().size(); ++i) r.gradient()[i] = -r.gradient()[i];
  return r;
}

Ad chain(const Ad& a, cplx fa, cplx dfa) {
  Gradient g(a.gradient().size());
  for (std::size_t i = 0; i < g.size(); ++i) g[i] = dfa * a.gradient()[i];
  return Ad(fa, std::move(g));
}

// For real arguments inside the real domain the real library functions are used:
// they are correctly rounded where the complex ones may leave a stray -0 imaginary
// part or lose a digit; outside the real domain the principal complex branch applies.

Ad abs(const Ad& a) {
  // |v| is not holomorphic: d|v|/da_j = Re(conj(v) dv/da_j) / |v| for real a_j.
  const double m = std::abs(a.value());
  Gradient g(a.gradient().size());
  for (std::size_t i = 0; i < g.size(); ++i)
    g[i] = m == 0.0 ? 0.0 : (std::conj(a.value()) * a.gradient()[i]).real() / m;
  return Ad(m, std::move(g));
}

Ad acos(const Ad& a) {
  const cplx v = a.value();
  if (a.isReal() && std::abs(v.real()) <= 1.0)
    return chain(a, std::acos(v.real()), -1.0 / std::sqrt(1.0 - v.real() * v.real()));
  return chain(a, std::acos(v), -1.0 / std::sqrt(1.0 - v * v));
}

Ad asin(const Ad& a) {
  const cplx v = a.value();
  if (a.isReal() && std::abs(v.real()) <= 1.0)
    return chain(a, std::asin(v.real()), 1.0 / std::sqrt(1.0 - v.real() * v.real()));
  return chain(a, std::asin(v), 1.0 / std::sqrt(1.0 - v * v));
}

Ad atan(const Ad& a) {
  const cplx v = a.value();
  if (a.isReal()) return chain(a, std::atan(v.real()), 1.0 / (1.0 + v.real() * v.real()));
  return chain(a, std::atan(v), 1.0 / (1.0 + v * v));
}

Ad cos(const Ad& a) {
  if (a.isReal()) return chain(a, std::cos(a.real()), -std::sin(a.real()));
  return chain(a, std::cos(a.value()), -std::sin(a.value()));
}

Ad sin(const Ad& a) {
  if (a.isReal()) return chain(a, std::sin(a.real()), std::cos(a.real()));
  return chain(a, std::sin(a.value()), std::cos(a.value()));
}

Ad tan(const Ad& a) {
  if (a.isReal()) {
    const double c = std::cos(a.real());
    return chain(a, std::tan(a.real()), 1.0 / (c * c));
  }
  const cplx c = std::cos(a.value());
  return chain(a, std::tan(a.value()), 1.0 / (c * c));
}

Ad tanh(const Ad& a) {
  const cplx t = a.isReal() ? cplx(std::tanh(a.real())) : std::tanh(a.value());
  return chain(a, t, 1.0 - t * t);
}

Ad exp(const Ad& a) {
  const cplx e = a.isReal() ? cplx(std::exp(a.real())) : std::exp(a.value());
  return chain(a, e, e);
}

Ad log(const Ad& a) {
  if (a.isReal() && a.real() > 0.0) return chain(a, std::log(a.real()), 1.0 / a.real());
  return chain(a, std::log(a.value()), 1.0 / a.value());
}

Ad log10(const Ad& a) {
  const double ln10 = std::log(10.0);
  if (a.isReal() && a.real() > 0.0)
    return chain(a, std::log10(a.real()), 1.0 / (a.real() * ln10));
  return chain(a, std::log10(a.value()), 1.0 / (a.value() * ln10));
}

Ad sqrt(const Ad& a) {
  const cplx r = (a.isReal() && a.real() >= 0.0) ? cplx(std::sqrt(a.real())) : std::sqrt(a.value());
  return chain(a, r, 0.5 / r);
}

Ad max(const Ad& a, const Ad& b) { return a.real() >= b.real() ? a : b; }
Ad min(const Ad& a, const Ad& b) { return a.real() <= b.real() ? a : b; }

Ad sign(const Ad& a) { return Ad(a.real() >= 0.0 ? 1.0 : -1.0); }

Ad pow(const Ad& a, const Ad& b) {
  const cplx x = a.value(), y = b.value();
  const bool realY = b.isReal();
  const bool integerY = realY && std::floor(y.real()) == y.real();
  cplx r;
  if (a.isReal() && realY && (x.real() > 0.0 || integerY)) {
    r = std::pow(x.real(), y.real());
  } else if (x == cplx(0.0)) {
    r = 0.0;
  } else {
    r = std::pow(x, y);
  }
  // d(x^y) = y x^(y-1) dx + x^y log(x) dy. At x = 0 only the dx term can survive
  // (and only for y >= 1), so it is formed without dividing by x.
  cplx dx;
  if (x == cplx(0.0)) {
    if (realY && y.real() == 1.0) dx = 1.0;
    else if (realY && y.real() > 1.0) dx = 0.0;
    else dx = y * std::pow(x, y - 1.0);  // infinite or undefined: let it show
  } else {
    dx = y * r / x;
  }
  const cplx dy = (b.isConstant() || x == cplx(0.0)) ? cplx(0.0) : r * std::log(x);
  const std::size_t n = std::max(a.gradient().size(), b.gradient().size());
  Gradient g(n);
  for (std::size_t i = 0; i < n; ++i) g[i] = dx * a.d(i) + dy * b.d(i);
  return Ad(r, std::move(g));
}

Ad realPart(const Ad& a) {
  Gradient g(a.gradient().size());
  for (std::size_t i = 0; i < g.size(); ++i) g[i] = a.gradient()[i].real();
  return Ad(a.value().real(), std::move(g));
}

Ad imagPart(const Ad& a) {
  Gradient g(a.gradient().size());
  for (std::size_t i = 0; i < g.size(); ++i) g[i] = a.gradient()[i].imag();
  return Ad(a.value().imag(), std::move(g));
}

}  // namespace flaps::parameters
