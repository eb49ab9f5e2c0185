// The parameter equation language (manual 5.4).
//
//   equation := sum
//   sum      := product { (+|-) product }
//   product  := unary { (*|/) unary }
//   unary    := - unary | + unary | primary
//   primary  := number | complex | ( sum ) | constant | name
//             | function ( sum [, sum] )          abs acos ... tanh (5.4.4)
//             | ax::name ( sum , sum )            gap gapdf ffnasdf ffwpdf (5.4.5, app. G)
//             | d ( name ) / d ( name )           derivative reference (5.4.3)
//             | "mid" [ i , j ]  |  mid [ i , j ] matrix element (5.4.6)
//             | gc [ i ] | gcdot [ i ] | gcdotdot [ i ]   generalized coordinates (5.7)
//             | name * gc (or gcdot, gcdotdot)    a one-row matrix times the gc vector (5.7)
//             | [ ]                               the matrix element being defined (6.3.3)
//
// Numbers follow manual 2.4: 314, .314E+3, 31400.00D-2; complex literals are
// (u+iv), (u+vi), with i or j, e.g. (0.0314e+2 + i.628d+1). Names are case
// sensitive; the constants of 2.5 (HZPRS RSRPM KPIPS DPR RPD G PI) are reserved.
// The ax:: prefix may be left off (gap(fp,gc33), manual 6.3.3) when no parameter
// of that name is being called (a parameter is never called with parentheses).
//
// Parameter values in an equation are in internal units and so is the result
// (5.2: "all computations are done in internal units"; the examples of 5.8
// dpress = rho*pow(vtas,2)/2 and 6.3.1 freq77*freq77*AEMHH[7,7] hold only so).
// Values written as numbers (p = 3, mid{p=3}) are external and converted first. Values are Ad numbers, so every equation is
// differentiated exactly with respect to the actives as it is evaluated.
#pragma once

#include <complex>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "flaps/core/error.h"
#include "flaps/parameters/ad.h"

namespace flaps::parameters {

enum class GcKind { Gc, GcDot, GcDotDot };
const char* gcName(GcKind k);

// Values an equation reads from the rest of the program. Each default throws a
// flaps::Error saying the quantity is not available in this context, so an
// equation with, say, gc[3] evaluated outside a solver gives a clear message.
class EquationContext {
 public:
  virtual ~EquationContext() = default;
  // Parameter value in internal units, with gradient w.r.t. the actives.
  virtual Ad parameter(const std::string& name) = 0;
  // d(p)/d(q) (5.4.3).
  virtual Ad derivative(const std::string& p, const std::string& q);
  // Element (row, col), 1-based, of matrix `mid` at the current parameter values.
  virtual Ad matrixElement(const std::string& mid, int row, int col);
  // Element `index` (1-based) of gc, gcdot or gcdotdot.
  virtual Ad gc(GcKind kind, int index);
  // The one-row matrix `mid` times the gc (gcdot, gcdotdot) vector.
  virtual Ad matrixTimesGc(const std::string& mid, GcKind kind);
  // "[]": the nominal value of the matrix element an element equation defines.
  virtual Ad currentElement();
};

// What an equation refers to, for the dependency solve.
struct EquationRefs {
  std::vector<std::string> parameters;   // parameter names (not constants)
  std::vector<std::string> derivatives;  // p and q of each d(p)/d(q), as "p/q"
  bool matrices = false;                 // has "mid"[i,j] or mid*gc
  bool gc = false;                       // has gc, gcdot, gcdotdot
  bool currentElement = false;           // has []
};

class Expression;  // the parsed tree (opaque)

// A parsed equation. Cheap to copy (the tree is shared and immutable).
class Equation {
 public:
  Equation() = default;
  // Parses `text` (surrounding double or single quotes are removed). Errors are
  // flaps::Error at where.column + offset of the fault, and name the column
  // within the equation. `where` may be empty.
  static Equation parse(std::string_view text, const SourceLoc& where = {});

  bool empty() const { return !root_; }
  const std::string& text() const { return text_; }
  const EquationRefs& refs() const { return refs_; }
  // True when the equation is a single (possibly negated) real or complex literal.
  bool isLiteral() const;
  Ad evaluate(EquationContext& ctx) const;

 private:
  std::shared_ptr<const Expression> root_;
  std::string text_;
  EquationRefs refs_;
};

// Numbers in the forms of manual 2.4. parseNumber reads a real number at `pos`
// (advancing it) and returns false when there is none; parseScalar reads a whole
// string as one real or complex number.
bool parseNumber(std::string_view s, std::size_t& pos, double& out);
bool parseScalar(std::string_view s, std::complex<double>& out);

// The special functions of appendix G (all real: complex arguments use the real part).
//  gap(d, x):     exact freeplay factor, (x-d)/x for x > d, (x+d)/x for x < -d, else 0.
//  gapdf(d, x0):  describing function of a gap, G.6, 1 - (2/pi)(asin r + r sqrt(1-r^2)),
//                 r = d/|x0|, and 0 when |x0| <= d.
//  ffwpdf(h, x0): failed mechanism against the stop with preload, G.8,
//                 1/2 + (1/pi)(asin r + r sqrt(1-r^2)), r = h/|x0| clipped to [-1, 1].
//  ffnasdf(h, x0): failed mechanism not against the stop, G.9,
//                 1/2 - (1/pi)(asin r + r sqrt(1-r^2)), r clipped likewise.
Ad axGap(const Ad& d, const Ad& x);
Ad axGapdf(const Ad& d, const Ad& x0);
Ad axFfwpdf(const Ad& h, const Ad& x0);
Ad axFfnasdf(const Ad& h, const Ad& x0);

}  // namespace flaps::parameters
