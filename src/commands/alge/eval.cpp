// Evaluation of alge expressions (manual 4.1, 10.5, 5.4.4).
#include <algorithm>
#include <cmath>
#include <sstream>

#include "flaps/commands/alge_expression.h"

namespace flaps::commands::alge {

namespace {

using Index = Eigen::Index;
using K = Node::Kind;

std::string dims(const Dense& d) {
  return std::to_string(d.rows()) + " by " + std::to_string(d.cols());
}

Value scalarValue(Scalar s) {
  Value v;
  v.kind = Value::Kind::Scalar;
  v.scalar = s;
  return v;
}
Value matrixValue(Dense d) {
  Value v;
  v.kind = Value::Kind::Matrix;
  v.matrix = std::move(d);
  return v;
}
Scalar makeScalar(Complex c, bool complex) { return Scalar{c, complex || c.imag() != 0.0}; }

Dense identity(Index n, Scalar s) {
  if (s.complex) return Dense::cplx(Eigen::MatrixXcd::Identity(n, n) * s.v);
  return Dense::real(Eigen::MatrixXd::Identity(n, n) * s.v.real());
}

// s times the selected elements (all when no selection).
Dense scaleDense(const Dense& d, Scalar s, const std::vector<Index>& rows, const std::vector<Index>& cols) {
  bool all = rows.empty() && cols.empty();
  if (!s.complex && !d.complex) {
    if (all) return Dense::real(d.re * s.v.real());
    Dense r = d;
    for (Index i = 0; i < d.rows(); ++i) {
      if (!rows.empty() && std::find(rows.begin(), rows.end(), i) == rows.end()) continue;
      for (Index j = 0; j < d.cols(); ++j) {
        if (!cols.empty() && std::find(cols.begin(), cols.end(), j) == cols.end()) continue;
        r.re(i, j) *= s.v.real();
      }
    }
    return r;
  }
  Eigen::MatrixXcd c = d.asComplex();
  if (all) return Dense::cplx(c * s.v);
  for (Index i = 0; i < c.rows(); ++i) {
    if (!rows.empty() && std::find(rows.begin(), rows.end(), i) == rows.end()) continue;
    for (Index j = 0; j < c.cols(); ++j) {
      if (!cols.empty() && std::find(cols.begin(), cols.end(), j) == cols.end()) continue;
      c(i, j) *= s.v;
    }
  }
  return Dense::cplx(std::move(c));
}

Dense addDense(const Dense& a, const Dense& b, double sign) {
  if (!a.complex && !b.complex) return Dense::real(a.re + sign * b.re);
  return Dense::cplx(a.asComplex() + sign * b.asComplex());
}

Dense mulDense(const Dense& a, const Dense& b) {
  if (!a.complex && !b.complex) return Dense::real(a.re * b.re);
  if (a.complex && b.complex) return Dense::cplx(a.cx * b.cx);
  return Dense::cplx(a.asComplex() * b.asComplex());
}

Dense transposeDense(const Dense& a, bool conjugate) {
  if (!a.complex) return Dense::real(a.re.transpose());
  return Dense::cplx(conjugate ? Eigen::MatrixXcd(a.cx.adjoint()) : Eigen::MatrixXcd(a.cx.transpose()));
}

class Evaluator {
 public:
  Evaluator(const Equation& eq, const MatrixSource& src) : eq_(eq), src_(src) {}

  Value eval(const Node& n) {
    switch (n.kind) {
      case K::Number:
      case K::Constant:
        return scalarValue(n.value);
      case K::Name:
        eq_.fail(n.offset, "internal: unresolved name '" + n.name + "'");
      case K::Matrix:
        return reference(n);
      case K::Identity: {
        Value v;
        v.kind = Value::Kind::Identity;
        v.scalar = Scalar{1.0, false};
        if (n.size) v.identitySize = *n.size;
        return v;
      }
      case K::Negate: {
        Value a = eval(*n.children[0]);
        return scale(a, Scalar{-1.0, false}, n.offset);
      }
      case K::Add:
      case K::Sub:
        return add(eval(*n.children[0]), eval(*n.children[1]), n.kind == K::Add ? 1.0 : -1.0, n);
      case K::Mul:
        return multiply(eval(*n.children[0]), eval(*n.children[1]), n);
      case K::Div:
        return divide(eval(*n.children[0]), eval(*n.children[1]), n);
      case K::Transpose:
      case K::Adjoint:
      case K::Inverse:
      case K::InverseTranspose:
        return postfix(eval(*n.children[0]), n);
      case K::Element:
        return element(n);
      case K::Call:
        return call(n);
    }
    eq_.fail(n.offset, "internal: unknown node");
  }

 private:
  const Equation& eq_;
  const MatrixSource& src_;

  Value reference(const Node& n) {
    const MatrixRef& ref = eq_.refs.at(static_cast<size_t>(n.refIndex));
    Value v = matrixValue(src_(n.refIndex));
    const Dense& d = v.matrix;
    auto convert = [&](const std::vector<int64_t>& list, Index limit, const char* what) {
      std::vector<Index> out;
      for (int64_t k : list) {
        if (k < 1 || k > limit) {
          std::ostringstream msg;
          msg << what << ' ' << k << " is outside the " << dims(d) << " matrix '" << ref.idText << "'";
          eq_.fail(ref.offset, msg.str());
        }
        out.push_back(static_cast<Index>(k - 1));
      }
      return out;
    };
    if (!ref.rows.empty() || !ref.cols.empty()) {
      v.selected = true;
      v.selRows = convert(ref.rows, d.rows(), "row");
      v.selCols = convert(ref.cols, d.cols(), "column");
    }
    return v;
  }

  // Operands other than scalar scaling must not carry an unused selection.
  void plain(const Value& v, size_t offset, const char* op) {
    if (v.selected && !v.selectionScaled)
      eq_.fail(offset, std::string("a row/col selection applies only to scaling by a scalar or to MAC "
                                   "arguments, not to ") + op + " (use extract to pick rows or columns)");
  }

  Index identitySizeFor(const Value& id, Index n, size_t offset) {
    if (id.identitySize && *id.identitySize != n) {
      std::ostringstream msg;
      msg << "I{size=" << *id.identitySize << "} does not conform with a matrix of order " << n;
      eq_.fail(offset, msg.str());
    }
    return n;
  }

  Value materialize(const Value& id, Index n, size_t offset) {
    return matrixValue(identity(identitySizeFor(id, n, offset), id.scalar));
  }

  Value scale(Value a, Scalar s, size_t offset) {
    (void)offset;
    switch (a.kind) {
      case Value::Kind::Scalar:
        return scalarValue(makeScalar(a.scalar.v * s.v, a.scalar.complex || s.complex));
      case Value::Kind::Identity:
        a.scalar = makeScalar(a.scalar.v * s.v, a.scalar.complex || s.complex);
        return a;
      case Value::Kind::Matrix: {
        Value r = a;
        r.matrix = scaleDense(a.matrix, s, a.selRows, a.selCols);
        if (a.selected) r.selectionScaled = true;
        return r;
      }
    }
    return a;
  }

  Value add(Value a, Value b, double sign, const Node& n) {
    const char* op = sign > 0 ? "'+'" : "'-'";
    plain(a, n.offset, op);
    plain(b, n.offset, op);
    using VK = Value::Kind;
    if (a.kind == VK::Scalar && b.kind == VK::Scalar)
      return scalarValue(makeScalar(a.scalar.v + sign * b.scalar.v, a.scalar.complex || b.scalar.complex));
    if (a.kind == VK::Scalar || b.kind == VK::Scalar) {
      const Value& other = a.kind == VK::Scalar ? b : a;
      std::string what = other.kind == VK::Identity ? "the identity" : "a " + dims(other.matrix) + " matrix";
      eq_.fail(n.offset, std::string("cannot ") + (sign > 0 ? "add" : "subtract") + " a scalar and " + what +
                             " (write the scalar times I for a diagonal)");
    }
    if (a.kind == VK::Identity && b.kind == VK::Identity) {
      if (a.identitySize && b.identitySize && *a.identitySize != *b.identitySize)
        eq_.fail(n.offset, "identities of different sizes");
      Value r = a;
      if (!r.identitySize) r.identitySize = b.identitySize;
      r.scalar = makeScalar(a.scalar.v + sign * b.scalar.v, a.scalar.complex || b.scalar.complex);
      return r;
    }
    if (a.kind == VK::Identity || b.kind == VK::Identity) {
      const Value& m = a.kind == VK::Matrix ? a : b;
      if (m.matrix.rows() != m.matrix.cols())
        eq_.fail(n.offset, "cannot add the identity to the non-square " + dims(m.matrix) + " matrix");
      if (a.kind == VK::Identity) a = materialize(a, m.matrix.rows(), n.offset);
      else b = materialize(b, m.matrix.rows(), n.offset);
    }
    if (a.matrix.rows() != b.matrix.rows() || a.matrix.cols() != b.matrix.cols())
      eq_.fail(n.offset, std::string("dimension mismatch in ") + op + ": left is " + dims(a.matrix) +
                             ", right is " + dims(b.matrix));
    return matrixValue(addDense(a.matrix, b.matrix, sign));
  }

  Value multiply(Value a, Value b, const Node& n) {
    using VK = Value::Kind;
    if (a.kind == VK::Scalar) return scale(b, a.scalar, n.offset);
    if (b.kind == VK::Scalar) return scale(a, b.scalar, n.offset);
    plain(a, n.offset, "'*'");
    plain(b, n.offset, "'*'");
    if (a.kind == VK::Identity && b.kind == VK::Identity) {
      if (a.identitySize && b.identitySize && *a.identitySize != *b.identitySize)
        eq_.fail(n.offset, "identities of different sizes");
      Value r = a;
      if (!r.identitySize) r.identitySize = b.identitySize;
      r.scalar = makeScalar(a.scalar.v * b.scalar.v, a.scalar.complex || b.scalar.complex);
      return r;
    }
    if (a.kind == VK::Identity) {
      identitySizeFor(a, b.matrix.rows(), n.offset);
      Value r = scale(b, a.scalar, n.offset);
      return r;
    }
    if (b.kind == VK::Identity) {
      identitySizeFor(b, a.matrix.cols(), n.offset);
      return scale(a, b.scalar, n.offset);
    }
    if (a.matrix.cols() != b.matrix.rows())
      eq_.fail(n.offset, "dimension mismatch in '*': left is " + dims(a.matrix) + ", right is " +
                             dims(b.matrix) + " (columns of the left must equal rows of the right)");
    return matrixValue(mulDense(a.matrix, b.matrix));
  }

  Value divide(Value a, Value b, const Node& n) {
    using VK = Value::Kind;
    Scalar d;
    if (b.kind == VK::Scalar) {
      d = b.scalar;
    } else if (b.kind == VK::Matrix && b.matrix.rows() == 1 && b.matrix.cols() == 1 && !b.selected) {
      d = makeScalar(b.matrix.at(0, 0), b.matrix.complex);
    } else {
      eq_.fail(n.offset, "division by a matrix: a divisor must be a scalar (for a matrix use B(-1), e.g. A*B(-1))");
    }
    if (d.v == Complex(0.0, 0.0)) eq_.fail(n.offset, "division by zero");
    return scale(std::move(a), makeScalar(Complex(1.0, 0.0) / d.v, d.complex), n.offset);
  }

  Value postfix(Value a, const Node& n) {
    using VK = Value::Kind;
    const char* name = n.kind == K::Transpose ? "(t)" : n.kind == K::Adjoint ? "(*)"
                       : n.kind == K::Inverse ? "(-1)" : "(-t)";
    plain(a, n.offset, name);
    bool inv = n.kind == K::Inverse || n.kind == K::InverseTranspose;
    if (a.kind != VK::Matrix) {
      Value r = a;
      Complex v = a.scalar.v;
      if (n.kind == K::Adjoint) v = std::conj(v);
      if (inv) {
        if (v == Complex(0.0, 0.0)) eq_.fail(n.offset, std::string("inverse of zero in ") + name);
        v = Complex(1.0, 0.0) / v;
      }
      r.scalar = makeScalar(v, a.scalar.complex);
      return r;
    }
    if (n.kind == K::Transpose) return matrixValue(transposeDense(a.matrix, false));
    if (n.kind == K::Adjoint) return matrixValue(transposeDense(a.matrix, true));
    Dense r;
    try {
      r = a.matrix.rows() == a.matrix.cols() ? inverse(a.matrix) : pseudoInverse(a.matrix);
    } catch (Error& e) {
      eq_.fail(n.offset, std::string(e.what()) + " in " + name);
    }
    if (n.kind == K::InverseTranspose) r = transposeDense(r, false);
    return matrixValue(std::move(r));
  }

  Index indexArg(const Node& child, Index limit, const char* what) {
    Value v = eval(child);
    if (v.kind != Value::Kind::Scalar || v.scalar.v.imag() != 0.0 ||
        v.scalar.v.real() != std::floor(v.scalar.v.real()))
      eq_.fail(child.offset, std::string("the ") + what + " of an element must be an integer");
    double k = v.scalar.v.real();
    if (k < 1 || k > static_cast<double>(limit))
      eq_.fail(child.offset, std::string(what) + " " + std::to_string(static_cast<long long>(k)) +
                                 " is outside 1.." + std::to_string(limit));
    return static_cast<Index>(k) - 1;
  }

  Value element(const Node& n) {
    Value m = eval(*n.children[0]);
    plain(m, n.offset, "[i,j]");
    if (m.kind != Value::Kind::Matrix) eq_.fail(n.offset, "[i,j] needs a matrix");
    Index i = indexArg(*n.children[1], m.matrix.rows(), "row");
    Index j = indexArg(*n.children[2], m.matrix.cols(), "column");
    return scalarValue(Scalar{m.matrix.at(i, j), m.matrix.complex});
  }

  Value call(const Node& n);

  Scalar scalarArg(const Node& n, size_t k) {
    Value v = eval(*n.children[k]);
    if (v.kind != Value::Kind::Scalar)
      eq_.fail(n.children[k]->offset, n.name + "() takes scalars, not matrices");
    return v.scalar;
  }

  void arity(const Node& n, size_t want) {
    if (n.children.size() != want)
      eq_.fail(n.offset, n.name + "() takes " + std::to_string(want) + " argument" + (want == 1 ? "" : "s") +
                             ", not " + std::to_string(n.children.size()));
  }

  Value scalarFunction(const Node& n);
};

// Functions of 5.4.4. Real arguments inside the real domain give real
// results; otherwise the complex branch is used (sqrt(-4) = 2i).
Value Evaluator::scalarFunction(const Node& n) {
  const std::string& f = n.name;
  if (f == "pow" || f == "max" || f == "min") {
    arity(n, 2);
    Scalar x = scalarArg(n, 0), y = scalarArg(n, 1);
    if (f == "pow") {
      if (!x.complex && !y.complex && (x.v.real() >= 0 || y.v.real() == std::floor(y.v.real())))
        return scalarValue(Scalar{std::pow(x.v.real(), y.v.real()), false});
      return scalarValue(makeScalar(std::pow(x.v, y.v), true));
    }
    if (x.complex || y.complex || x.v.imag() != 0 || y.v.imag() != 0)
      eq_.fail(n.offset, f + "() takes real arguments only");
    double r = f == "max" ? std::max(x.v.real(), y.v.real()) : std::min(x.v.real(), y.v.real());
    return scalarValue(Scalar{r, false});
  }
  arity(n, 1);
  Scalar x = scalarArg(n, 0);
  double xr = x.v.real();
  bool real = !x.complex;
  auto R = [](double v) { return scalarValue(Scalar{v, false}); };
  auto C = [](Complex v) { return scalarValue(makeScalar(v, true)); };
  if (f == "abs") return R(std::abs(x.v));
  if (f == "sign") {
    if (real) return R(xr > 0 ? 1.0 : xr < 0 ? -1.0 : 0.0);
    return x.v == Complex(0, 0) ? R(0.0) : C(x.v / std::abs(x.v));
  }
  if (f == "sqrt") return real && xr >= 0 ? R(std::sqrt(xr)) : C(std::sqrt(x.v));
  if (f == "exp") return real ? R(std::exp(xr)) : C(std::exp(x.v));
  if (f == "log" || f == "log10") {
    if (x.v == Complex(0, 0)) eq_.fail(n.offset, f + "(0) is undefined");
    if (real && xr > 0) return R(f == "log" ? std::log(xr) : std::log10(xr));
    return C(f == "log" ? std::log(x.v) : std::log10(x.v));
  }
  if (f == "sin") return real ? R(std::sin(xr)) : C(std::sin(x.v));
  if (f == "cos") return real ? R(std::cos(xr)) : C(std::cos(x.v));
  if (f == "tan") return real ? R(std::tan(xr)) : C(std::tan(x.v));
  if (f == "sinh") return real ? R(std::sinh(xr)) : C(std::sinh(x.v));
  if (f == "cosh") return real ? R(std::cosh(xr)) : C(std::cosh(x.v));
  if (f == "tanh") return real ? R(std::tanh(xr)) : C(std::tanh(x.v));
  if (f == "atan" || f == "arctan") return real ? R(std::atan(xr)) : C(std::atan(x.v));
  if (f == "asin" || f == "arcsin") return real && std::abs(xr) <= 1 ? R(std::asin(xr)) : C(std::asin(x.v));
  if (f == "acos" || f == "arccos") return real && std::abs(xr) <= 1 ? R(std::acos(xr)) : C(std::acos(x.v));
  eq_.fail(n.offset, "unknown function '" + f + "'");
}

Value Evaluator::call(const Node& n) {
  const std::string& f = n.name;
  using VK = Value::Kind;
  if (f == "MAC") {
    arity(n, 2);
    Dense args[2];
    for (size_t k = 0; k < 2; ++k) {
      Value v = eval(*n.children[k]);
      if (v.kind != VK::Matrix) eq_.fail(n.children[k]->offset, "MAC() takes two matrices");
      if (v.selected && !v.selectionScaled) {
        // The selection picks the rows and columns compared.
        std::vector<Index> rows = v.selRows, cols = v.selCols;
        if (rows.empty()) for (Index i = 0; i < v.matrix.rows(); ++i) rows.push_back(i);
        if (cols.empty()) for (Index j = 0; j < v.matrix.cols(); ++j) cols.push_back(j);
        Eigen::MatrixXcd c = v.matrix.asComplex();
        Eigen::MatrixXcd s(static_cast<Index>(rows.size()), static_cast<Index>(cols.size()));
        for (size_t i = 0; i < rows.size(); ++i)
          for (size_t j = 0; j < cols.size(); ++j) s(static_cast<Index>(i), static_cast<Index>(j)) = c(rows[i], cols[j]);
        args[k] = Dense::cplx(std::move(s));
      } else {
        args[k] = std::move(v.matrix);
      }
    }
    try {
      return matrixValue(Dense::real(mac(args[0], args[1])));
    } catch (Error& e) {
      eq_.fail(n.offset, e.what());
    }
  }
  if (f == "diag" || f == "real" || f == "imag" || f == "conj") {
    arity(n, 1);
    Value v = eval(*n.children[0]);
    plain(v, n.offset, (f + "()").c_str());
    if (f == "diag") {
      if (v.kind != VK::Matrix) eq_.fail(n.children[0]->offset, "diag() needs a matrix (a vector or a square matrix)");
      const Dense& d = v.matrix;
      bool vector = d.rows() == 1 || d.cols() == 1;
      if (vector) {
        if (d.complex) return matrixValue(Dense::cplx(Eigen::MatrixXcd(d.cx.reshaped().asDiagonal())));
        return matrixValue(Dense::real(Eigen::MatrixXd(d.re.reshaped().asDiagonal())));
      }
      if (d.rows() != d.cols())
        eq_.fail(n.offset, "diag() of a " + dims(d) + " matrix: it must be a vector or square");
      if (d.complex) return matrixValue(Dense::cplx(Eigen::MatrixXcd(d.cx.diagonal())));
      return matrixValue(Dense::real(Eigen::MatrixXd(d.re.diagonal())));
    }
    if (v.kind != VK::Matrix) {
      Complex c = v.scalar.v;
      Value r = v;
      if (f == "real") r.scalar = Scalar{c.real(), false};
      else if (f == "imag") r.scalar = Scalar{c.imag(), false};
      else r.scalar = Scalar{std::conj(c), v.scalar.complex};
      return r;
    }
    const Dense& d = v.matrix;
    if (f == "real") return matrixValue(Dense::real(d.complex ? Eigen::MatrixXd(d.cx.real()) : d.re));
    if (f == "imag")
      return matrixValue(Dense::real(d.complex ? Eigen::MatrixXd(d.cx.imag())
                                               : Eigen::MatrixXd::Zero(d.rows(), d.cols()).eval()));
    return matrixValue(d.complex ? Dense::cplx(d.cx.conjugate()) : d);
  }
  return scalarFunction(n);
}

}  // namespace

Value evaluate(const Equation& eq, const MatrixSource& matrices) {
  Evaluator ev(eq, matrices);
  return ev.eval(*eq.rhs);
}

std::optional<Dense> finalMatrix(const Equation& eq, const Value& v) {
  switch (v.kind) {
    case Value::Kind::Scalar:
      return std::nullopt;
    case Value::Kind::Identity:
      if (!v.identitySize)
        eq.fail(eq.rhsOffset, "the size of I cannot be deduced from the expression: write I{size=n}");
      return identity(*v.identitySize, v.scalar);
    case Value::Kind::Matrix:
      if (v.selected && !v.selectionScaled)
        eq.fail(eq.rhsOffset, "a row/col selection applies only to scaling by a scalar or to MAC arguments "
                              "(use extract to pick rows or columns)");
      return v.matrix;
  }
  return std::nullopt;
}

}  // namespace flaps::commands::alge
