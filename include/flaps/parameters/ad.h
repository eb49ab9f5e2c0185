// Forward-mode automatic differentiation number (manual appendix K).
//
// An Ad carries a complex value v and its gradient dv/da_j with respect to the
// active parameters a_1..a_n of the current analysis (manual 5.3). The actives
// are real, so each gradient entry is the (complex) partial derivative of v with
// respect to one real variable and the chain rule is the ordinary one: for a
// holomorphic f, d f(v) = f'(v) dv. Non-holomorphic functions (abs, max, min,
// sign) are differentiated as functions of the real variables a_j (see ad.cpp).
//
// A constant has an empty gradient; arithmetic treats missing entries as zero,
// so literals and fixed parameters cost nothing. The gradient is stored inline
// for up to kInline actives (stab uses three, optimisation a few more), so the
// usual case never touches the heap.
#pragma once

#include <array>
#include <complex>
#include <cstddef>
#include <vector>

namespace flaps::parameters {

using cplx = std::complex<double>;

// A small vector of complex numbers: inline storage, heap only beyond kInline.
class Gradient {
 public:
  static constexpr std::size_t kInline = 6;
  Gradient() = default;
  explicit Gradient(std::size_t n) { resize(n); }
  std::size_t size() const { return n_; }
  bool empty() const { return n_ == 0; }
  void resize(std::size_t n);  // new entries are zero
  cplx& operator[](std::size_t i) { return n_ <= kInline ? inl_[i] : heap_[i]; }
  const cplx& operator[](std::size_t i) const { return n_ <= kInline ? inl_[i] : heap_[i]; }
  // Entry i, zero beyond the end (a constant's gradient is empty).
  cplx at(std::size_t i) const { return i < n_ ? (*this)[i] : cplx(0.0); }
  bool allZero() const;

 private:
  std::size_t n_ = 0;
  std::array<cplx, kInline> inl_{};
  std::vector<cplx> heap_;
};

class Ad {
 public:
  Ad() = default;
  Ad(double v) : v_(v) {}  // NOLINT: constants convert implicitly
  Ad(cplx v) : v_(v) {}    // NOLINT
  Ad(cplx v, Gradient g) : v_(v), g_(std::move(g)) {}
  // The active variable number `index` of `n`, with value v.
  static Ad variable(cplx v, std::size_t index, std::size_t n);

  const cplx& value() const { return v_; }
  double real() const { return v_.real(); }
  double imag() const { return v_.imag(); }
  const Gradient& gradient() const { return g_; }
  Gradient& gradient() { return g_; }
  cplx d(std::size_t i) const { return g_.at(i); }
  bool isConstant() const { return g_.allZero(); }
  bool isReal() const { return v_.imag() == 0.0; }

  Ad& operator+=(const Ad& b);
  Ad& operator-=(const Ad& b);
  Ad& operator*=(const Ad& b);
  Ad& operator/=(const Ad& b);

 private:
  cplx v_{0.0, 0.0};
  Gradient g_;
};

Ad operator+(Ad a, const Ad& b);
Ad operator-(Ad a, const Ad& b);
Ad operator*(Ad a, const Ad& b);
Ad operator/(Ad a, const Ad& b);
Ad operator-(const Ad& a);

// f(a) with value fa and derivative dfa: the chain rule shared by all functions.
Ad chain(const Ad& a, cplx fa, cplx dfa);

// The functions of manual 5.4.4.
Ad abs(const Ad& a);
Ad acos(const Ad& a);
Ad asin(const Ad& a);
Ad atan(const Ad& a);
Ad cos(const Ad& a);
Ad exp(const Ad& a);
Ad log(const Ad& a);
Ad log10(const Ad& a);
Ad max(const Ad& a, const Ad& b);  // compares real parts (5.4.4: real arguments)
Ad min(const Ad& a, const Ad& b);
Ad pow(const Ad& a, const Ad& b);
Ad sign(const Ad& a);  // +1 for x >= 0, -1 otherwise (real part); zero gradient
Ad sin(const Ad& a);
Ad sqrt(const Ad& a);
Ad tan(const Ad& a);
Ad tanh(const Ad& a);
// Real and imaginary parts (used by the built-in equations sigma = Re(s), ...).
Ad realPart(const Ad& a);
Ad imagPart(const Ad& a);

}  // namespace flaps::parameters
