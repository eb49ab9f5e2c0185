// A matrix together with its exact first derivatives (forward mode).
//
// Every parameterization in this library returns its value at given parameter values and the
// derivative of that value with respect to each parameter it depends on, keyed by the
// parameter's name. The parameter engine later chains these through parameter equations
// (manual appendix K) to the active parameters of a solution; keeping names here means the
// library needs nothing but Eigen. Matrices are held complex; `isComplex` records whether the
// recipe's natural datatype is complex (manual 10.15.3, datatype option).
#pragma once

#include <complex>
#include <map>
#include <string>

#include <Eigen/Dense>

#include "flaps/core/xdr.h"

namespace flaps::parameterizations {

using cplx = std::complex<double>;

struct ParamMatrix {
  Eigen::MatrixXcd value;
  std::map<std::string, Eigen::MatrixXcd> deriv;  // d value / d parameter
  bool isComplex = false;

  // The derivative with respect to `name`, a zero matrix when value does not depend on it.
  Eigen::MatrixXcd derivative(const std::string& name) const;
};

// Portable encodings of Eigen matrices: rows, columns, then the elements column by column.
void putMatrix(xdr::Writer& w, const Eigen::MatrixXd& m);
void putMatrix(xdr::Writer& w, const Eigen::MatrixXcd& m);
Eigen::MatrixXd getMatrixReal(xdr::Reader& r);
Eigen::MatrixXcd getMatrixComplex(xdr::Reader& r);
// A record tag and format version, checked on reading so a wrong record is a clear error.
void putTag(xdr::Writer& w, const std::string& tag, int version);
int getTag(xdr::Reader& r, const std::string& tag, int maxVersion);

}  // namespace flaps::parameterizations
