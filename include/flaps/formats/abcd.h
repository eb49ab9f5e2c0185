// ABCD control-law files (manual appendix D; their use is appendix C and section 6.2).
//
// A strict reader: ASCII, free-field (numbers need not sit in particular columns) but with
// exactly the number of items per line that appendix D gives; lines whose first non-blank
// character is '#' are comments and blank lines are skipped; a trailing carriage return (a file
// edited on Windows) is accepted. Any deviation is a flaps::Error naming the file, the line and
// the column, with the line quoted.
//
// Blocks, in order (ns states, ni inputs, no outputs, nb breakpoints, nix interpolated and nin
// constant elements of A):
//   ns ni no nb nix nin                      one line, six integers
//   name of the interpolation parameter      one line, one word (e.g. alt, vcas)
//   nb breakpoints                           one value per line, strictly increasing
//   nix lines "row col" of interpolated elements of A (1-based)
//   nin lines "row col" of constant elements of A
//   ni input time delays, no output time delays, ni exponents of s (0, 1 or 2: the S of C.9)
//   A (ns*ns), B (ns*ni), C (no*ns), D (no*ni), each by rows, one value per line
//   (nb-1)*4*nix spline coefficients, one per line, in the order
//       (((coef(i,j,k), j=1,4), i=1,nb-1), k=1,nix)
//     which, as Matlab's piecewise-polynomial form, give on interval i (x_i <= x <= x_i+1)
//       A_k(x) = c1 (x-x_i)^3 + c2 (x-x_i)^2 + c3 (x-x_i) + c4
//   ntd, the number of internal time delays   one line, one integer
//   then for each internal delay:  ntdi (one integer), ntdi lines "row col" of the elements of
//     A it multiplies, and one line with the delay itself.
// Decision (manual ambiguous): appendix D lists "ntd lines ... time delays" inside the
// repeated group; this reader takes one delay line per repetition, the only reading in which
// each delay is tied to its elements. A is then A_ij(x) exp(-s sum of the delays on ij) (C.7).
#pragma once

#include <istream>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "flaps/core/error.h"

namespace flaps::formats {

struct AbcdElement {
  int row = 0, col = 0;  // 0-based
  bool operator==(const AbcdElement&) const = default;
};

struct AbcdDelay {
  double delay = 0.0;
  std::vector<AbcdElement> elements;
};

struct AbcdData {
  std::string source;  // file the data came from (for messages)
  int ns = 0, ni = 0, no = 0;
  std::string parameter;                 // the interpolation parameter's name
  std::vector<double> breakpoints;       // nb values
  std::vector<AbcdElement> interpolated;  // nix elements of A
  std::vector<AbcdElement> constant;      // nin elements of A
  std::vector<double> inputDelay;        // ni
  std::vector<double> outputDelay;       // no
  std::vector<int> sExponent;            // ni, each 0, 1 or 2
  Eigen::MatrixXd A, B, C, D;
  // One (nb-1) x 4 matrix per interpolated element: row i holds c1..c4 of interval i.
  std::vector<Eigen::MatrixXd> coef;
  std::vector<AbcdDelay> internalDelays;
};

// Parse text already read; `name` is used in messages.
AbcdData parseAbcd(std::istream& in, const std::string& name);
AbcdData parseAbcdText(const std::string& text, const std::string& name);
// Read a file; a file that cannot be opened is an error naming it.
AbcdData readAbcd(const std::string& path);

}  // namespace flaps::formats
