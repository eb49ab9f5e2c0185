// The interface of C++ user-written subroutines (manual 6.4, appendix B, appendix K).
//
// A C++ subroutine parameterizing a matrix is written on the project's automatic
// differentiation type, so that apex gets exact derivatives with respect to the active
// parameters of the analysis (stab's continuation needs them):
//
//   #include <flaps/usersub.h>          // optional: apex includes it before your code
//   using namespace flaps::usersub;
//   void usrtf(int nr, int nc, Ad* a) {  // a(i,j) is a[(i-1) + nr*(j-1)], column-major
//     Ad s = parval("s");                // internal units, with derivatives
//     Ad g = getpar("g");                // external units
//     a[1 + nr*1] += g * 2.0 * s / denom3(1.0, 56.5, 8882.6, s);
//   }
//
// The matrix holds the nominal matrix (the input, or zeros) on entry. Every value read
// through parval/getpar/fetch/matvij carries its derivatives; arithmetic and the functions
// of ad.h (exp, sqrt, sin, ...) propagate them. Values computed from plain doubles are
// constants. The names follow appendix B: setpar(value, name), denom2/3/4(a1, ..., s).
//
// This header is compiled with the user's code at run time; apex reads the results back
// through the C interface of user_abi.h.
#pragma once

#include <complex>
#include <stdexcept>
#include <string>
#include <vector>

#include "flaps/parameterizations/user_abi.h"
#include "flaps/parameters/ad.h"

namespace flaps::usersub {

using Ad = flaps::parameters::Ad;
using cplx = std::complex<double>;
using flaps::parameters::abs;
using flaps::parameters::cos;
using flaps::parameters::exp;
using flaps::parameters::imagPart;
using flaps::parameters::log;
using flaps::parameters::pow;
using flaps::parameters::realPart;
using flaps::parameters::sin;
using flaps::parameters::sqrt;
using flaps::parameters::tan;
using flaps::parameters::tanh;

namespace detail {
inline const flaps_usersub_host* host = nullptr;

inline Ad readAd(const double* v, const double* g, int n) {
  flaps::parameters::Gradient grad(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) grad[static_cast<std::size_t>(j)] = cplx(g[2 * j], g[2 * j + 1]);
  return Ad(cplx(v[0], v[1]), grad);
}

// An error inside the interface ends the call; apex reports it with the subroutine's name.
struct CallFailed {};

inline Ad value(const std::string& name, int external) {
  const int n = host->nactive;
  double v[2];
  std::vector<double> g(2 * static_cast<std::size_t>(n) + 2);
  if (host->parval(host->call, name.data(), static_cast<long>(name.size()), external, v, g.data()))
    throw CallFailed{};
  return readAd(v, g.data(), n);
}

inline Ad polynomial(int order, const double* a, const Ad& s) {
  Ad t(a[0]);
  for (int k = 1; k <= order; ++k) t = t * s + Ad(a[k]);
  const double sv[2] = {s.real(), s.imag()};
  host->denom(host->call, order, a, sv);
  return t;
}
}  // namespace detail

// B.1.2: a parameter's value in internal units (complex parameters such as s keep their
// imaginary part).
inline Ad parval(const std::string& name) { return detail::value(name, 0); }
// B.1.3: the value in external units.
inline Ad getpar(const std::string& name) { return detail::value(name, 1); }
// B.1.4: sets a fixed parameter (external units), e.g. to plot a value computed here.
inline void setpar(double value, const std::string& name) {
  if (detail::host->setpar(detail::host->call, name.data(), static_cast<long>(name.size()), value))
    throw detail::CallFailed{};
}
inline void setpar(const Ad& value, const std::string& name) { setpar(value.real(), name); }

// B.1.5: a1 s + a2, a1 s^2 + a2 s + a3, a1 s^3 + a2 s^2 + a3 s + a4; their roots are written
// to poles.esa and a characteristic exponent close to one is reported (7.8.1).
inline Ad denom2(double a1, double a2, const Ad& s) {
  const double a[] = {a1, a2};
  return detail::polynomial(1, a, s);
}
inline Ad denom3(double a1, double a2, double a3, const Ad& s) {
  const double a[] = {a1, a2, a3};
  return detail::polynomial(2, a, s);
}
inline Ad denom4(double a1, double a2, double a3, double a4, const Ad& s) {
  const double a[] = {a1, a2, a3, a4};
  return detail::polynomial(3, a, s);
}

// B.1.1: a matrix of the database at the current parameters (with derivatives when it is
// parameterized). Elements are 1-based: m(i, j).
struct Matrix {
  int rows = 0, cols = 0;
  bool isComplex = false;
  std::vector<Ad> data;  // column-major
  const Ad& operator()(int i, int j) const { return data.at(static_cast<std::size_t>((i - 1) + rows * (j - 1))); }
};

// False when the matrix cannot be read; fetchError() tells why (feterr).
inline bool fetch(const std::string& name, Matrix& m) {
  const auto* h = detail::host;
  const double *data = nullptr, *grad = nullptr;
  int nr = 0, nc = 0, cx = 0;
  if (h->fetch(h->call, name.data(), static_cast<long>(name.size()), &nr, &nc, &cx, &data, &grad)) return false;
  m.rows = nr;
  m.cols = nc;
  m.isComplex = cx != 0;
  const std::size_t n = static_cast<std::size_t>(nr) * static_cast<std::size_t>(nc);
  const int na = h->nactive;
  m.data.assign(n, Ad());
  std::vector<double> g(2 * static_cast<std::size_t>(na) + 2);
  for (std::size_t k = 0; k < n; ++k) {
    for (int j = 0; j < na; ++j) {
      g[2 * j] = grad ? grad[2 * (n * j + k)] : 0.0;
      g[2 * j + 1] = grad ? grad[2 * (n * j + k) + 1] : 0.0;
    }
    m.data[k] = detail::readAd(data + 2 * k, g.data(), na);
  }
  return true;
}
inline std::string fetchError() { return detail::host->lastError(detail::host->call); }

// 6.4's matvij: one element (1-based) of a database matrix.
inline Ad matvij(const std::string& name, int i, int j) {
  Matrix m;
  if (!fetch(name, m)) {
    detail::host->error(detail::host->call, ("matvij: " + fetchError()).c_str());
    throw detail::CallFailed{};
  }
  if (i < 1 || j < 1 || i > m.rows || j > m.cols) {
    detail::host->error(detail::host->call, ("matvij: element (" + std::to_string(i) + "," + std::to_string(j) +
                                             ") is outside the " + std::to_string(m.rows) + " by " +
                                             std::to_string(m.cols) + " matrix " + name).c_str());
    throw detail::CallFailed{};
  }
  return m(i, j);
}

namespace detail {
// The entry apex calls: a holds nr*nc (re, im) pairs, then nactive derivative matrices.
inline bool runInner(int nr, int nc, double* a, void (*f)(int, int, Ad*)) {
  const int na = host->nactive;
  const std::size_t n = static_cast<std::size_t>(nr) * static_cast<std::size_t>(nc);
  std::vector<Ad> m(n);
  std::vector<double> g(2 * static_cast<std::size_t>(na) + 2);
  for (std::size_t k = 0; k < n; ++k) {
    for (int j = 0; j < na; ++j) {
      g[2 * j] = a[2 * (n * (j + 1) + k)];
      g[2 * j + 1] = a[2 * (n * (j + 1) + k) + 1];
    }
    m[k] = readAd(a + 2 * k, g.data(), na);
  }
  try {
    f(nr, nc, m.data());
  } catch (const CallFailed&) {
    return false;
  } catch (const std::exception& e) {
    host->error(host->call, (std::string("C++ exception: ") + e.what()).c_str());
    return false;
  } catch (...) {
    host->error(host->call, "C++ exception of unknown type");
    return false;
  }
  for (std::size_t k = 0; k < n; ++k) {
    a[2 * k] = m[k].value().real();
    a[2 * k + 1] = m[k].value().imag();
    for (int j = 0; j < na; ++j) {
      const cplx d = m[k].d(static_cast<std::size_t>(j));
      a[2 * (n * (j + 1) + k)] = d.real();
      a[2 * (n * (j + 1) + k) + 1] = d.imag();
    }
  }
  return true;
}
// The entry apex calls: a holds nr*nc (re, im) pairs, then nactive derivative matrices.
// fail() leaves by longjmp, so it is called only once every C++ object here is gone.
inline void run(int nr, int nc, double* a, void (*f)(int, int, Ad*)) {
  if (!runInner(nr, nc, a, f)) host->fail(host->call);
}
}  // namespace detail

}  // namespace flaps::usersub
