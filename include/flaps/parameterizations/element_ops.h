// Stiffness-matrix parameterizations on given matrices (manual 6.3, 10.15.3), with derivatives.
//
// Order of application (10.15.2): when several parameterizations act on one matrix, param
// applies them in this order, and callers of these functions must do the same:
//   1. interpolation (TensorSpline) or RFA,
//   2. branch-mode frequencies (bmfgc), in the order defined,
//   3. structural damping of chosen coordinates (sdgc), in the order defined,
//   4. matrix-element equations ([i,j] = ..., setElement),
//   5. the user subroutine;
// and only when the matrix is used (stab, fresp) the whole matrix is multiplied by (1 + i sdamp)
// (uniformStructuralDamping).
//
// bmfgc (6.3.1): K_jj = omega^2 M_jj (eq. 6.2 solved for K_jj), omega in rad/s (internal
//   units; a parameter in Hz carries its conversion). Exact only when coordinate j has no
//   stiffness coupling to the others (the branch-mode property, appendix H.2.2); the function
//   does not forbid coupling (real models carry round-off there) but hasCoupling() reports it.
// sdgc (6.3.2): every element in the rows and columns of the listed coordinates is replaced by
//   Re(element) (1 + i d). Cautions, which follow from that definition:
//   - the element's imaginary part is discarded, so an sdgc after another sdgc on a coupled
//     coordinate gives the coupling terms the damping of the last one defined, not both;
//   - sdamp then multiplies everything again, so the sdgc elements are damped twice.
//   The result is complex (datatype complex).
//
// Every function carries the derivatives already in its input (chain rule) and adds the
// derivative with respect to its own parameter under the given name.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "flaps/parameterizations/param_matrix.h"

namespace flaps::parameterizations {

// gc is 1-based (as the user writes it); M is the generalized mass, possibly parameterized.
ParamMatrix branchModeFrequency(const ParamMatrix& K, const ParamMatrix& M, int gc, double omega,
                                const std::string& name);

// gcs 1-based; d the structural damping coefficient of those coordinates.
ParamMatrix structuralDampingGc(const ParamMatrix& K, const std::vector<int>& gcs, double d,
                                const std::string& name);

// K (1 + i d): the sdamp standard parameter.
ParamMatrix uniformStructuralDamping(const ParamMatrix& K, double d,
                                     const std::string& name = "sdamp");

// Element (row, col), 1-based, set to `value` whose derivatives are `dvalue` (from the
// parameter engine's evaluation of the element equation; the equation's own parameter
// MATRIX[i,j] is among them when the caller wants it).
ParamMatrix setElement(const ParamMatrix& A, int row, int col, cplx value,
                       const std::map<std::string, cplx>& dvalue);

// True when row or column gc (1-based) of K has an off-diagonal element larger than
// tol * |K_jj|: the case in which bmfgc is not a frequency of the coordinate.
bool hasCoupling(const Eigen::MatrixXcd& K, int gc, double tol = 1e-8);

}  // namespace flaps::parameterizations
