// Parameterized matrices in the matrix database (manual chapter 6, 10.15).
//
// A ParameterizedMatrix is kept as its recipe and evaluated on demand at the
// current parameter values, with exact derivatives with respect to the active
// parameters of the running analysis:
//
//   dM/da_j = sum_p (dM/dp) (dp/da_j)
//
// where p runs over the parameters the recipe depends on, dM/dp comes from the
// recipe (analytic spline derivatives, appendix F) and dp/da_j from the
// parameter engine's automatic differentiation (appendix K).
//
// The recipe is applied in the order of 10.15.2: first the base (a constant
// matrix or an interpolation), then matrix-element equations (6.3), each of
// which may use `[]`, the element's value after the base step.
//
// Interpolation coordinates are the parameters' external values, the numbers
// users write in matrix ids and in `{param=value}` option-options; for the
// usual interpolation parameters (rfi, rfr, mach) external and internal units
// are the same.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "flaps/database/object.h"
#include "flaps/parameterizations/spline.h"
#include "flaps/parameters/equation.h"

namespace flaps::parameters {
class ParameterTable;
}

namespace flaps::parameterizations {

struct ElementEquation {
  int row = 0, col = 0;  // 1-based, as written in [i,j]
  parameters::Equation equation;
};

// Value and derivatives with respect to the actives (in the table's active order).
struct ActiveDerivatives {
  Eigen::MatrixXcd value;
  std::vector<Eigen::MatrixXcd> dActive;
};

class ParameterizedMatrix : public db::Object {
 public:
  ParameterizedMatrix() = default;
  static ParameterizedMatrix constant(Eigen::MatrixXcd value, bool isComplex);
  static ParameterizedMatrix interpolation(TensorSpline spline);

  void addElementEquation(ElementEquation e) { elements_.push_back(std::move(e)); }
  void setComplex(bool c) { isComplex_ = c; }

  Eigen::Index rows() const;
  Eigen::Index cols() const;
  bool isComplex() const { return isComplex_; }
  bool interpolated() const { return spline_.has_value(); }
  const TensorSpline* spline() const { return spline_ ? &*spline_ : nullptr; }
  const std::vector<ElementEquation>& elementEquations() const { return elements_; }
  // Parameter names the matrix depends on (interpolation parameters and the
  // parameters named in element equations).
  std::vector<std::string> dependsOn() const;

  // At the table's current values (the table must have been evaluated), with
  // derivatives with respect to its actives.
  ActiveDerivatives evaluate(const parameters::ParameterTable& table) const;
  // At explicit external values for some parameters (mid{p=v}); the others
  // are taken from the table's current values. No derivatives.
  Eigen::MatrixXcd evaluateAt(const std::map<std::string, double>& values,
                              const parameters::ParameterTable& table) const;

  std::string kind() const override { return "parammatrix"; }
  std::unique_ptr<db::Object> clone() const override {
    return std::make_unique<ParameterizedMatrix>(*this);
  }
  void write(xdr::Writer& out) const override;
  static std::unique_ptr<db::Object> read(xdr::Reader& in);
  std::string describe() const override;
  bool print(std::ostream& out, const db::PrintSettings& settings) const override;

 private:
  // Shared by both evaluate forms: the base value and its derivatives with
  // respect to each named parameter (external units).
  ParamMatrix base(const std::vector<double>& coords) const;

  std::optional<TensorSpline> spline_;
  Eigen::MatrixXcd constant_;
  std::vector<ElementEquation> elements_;
  bool isComplex_ = false;
};

// Registers the "parammatrix" kind for restore.
void registerParameterizedKinds();

}  // namespace flaps::parameterizations
