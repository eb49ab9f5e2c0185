// Parameter definitions (manual 5.1, 5.2, 5.4, 5.8):
//
//   name(description)[min:max]<conversion> = right-hand side
//
// Everything but the name is optional. The description may hold nested
// parentheses ("sigma(Real(Char. Exp))"); either limit may be left out
// ("[:100]"). The conversion is one of
//   <factor external/internal>    e.g. <144 psf/psi>, <0.159154943 Hz/(rad/sec)>
//   <CONSTANT>                    a constant of 2.5 with its default units, <HZPRS>
//   <CONSTANT external/internal>  a constant with other unit strings
//   <units>                       no factor: only to restate the units a parameter
//                                 has outside and in (alt<ft>, spin<rad/sec> of 5.5);
//                                 anything else is an error of ParameterTable::define
//   <factor,external,internal>    comma form, <0.0254,in,m>
// Unit strings holding a slash are wrapped in parentheses; the single slash
// outside parentheses separates external from internal. The factor multiplies
// an internal value to give the external one.
//
// The right-hand side is a value (state fixed), values in parentheses
// "(2,3,4.1)" or a range "(0 to 50000 by 5000)" (multiple-valued fixed), or an
// equation (derived), optionally in quotes.
#pragma once

#include <complex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "flaps/core/error.h"
#include "flaps/parameters/equation.h"

namespace flaps::parameters {

struct Conversion {
  enum class Form { Factor, Constant, UnitsOnly };
  Form form = Form::Factor;
  double factor = 1.0;
  std::string external;
  std::string internal;
  std::string constant;  // the constant's name for Form::Constant
  bool operator==(const Conversion&) const = default;
  // The text between < and >, as the standard presentation prints it.
  std::string presentation() const;
};

struct ParameterDefinition {
  enum class Rhs { None, Value, Values, Equation };
  std::string name;
  std::optional<std::string> description;
  bool hasLimits = false;
  std::optional<double> min, max;  // external units; absent: keep the previous / default
  std::optional<Conversion> conversion;
  Rhs rhs = Rhs::None;
  std::vector<std::complex<double>> values;  // external units, for Value and Values
  Equation equation;                          // for Equation
  SourceLoc where;
  SourceLoc conversionWhere;  // the '<' of the conversion, for errors found when it is applied
};

// Parses one definition. `text` is the option as written (key, '=' and value);
// `where` is the location of its first character. Errors are flaps::Error at
// the offending column.
ParameterDefinition parseParameterDefinition(std::string_view text, const SourceLoc& where);

// Formats a number the shortest way that reads back to the same double.
std::string formatNumber(double v);
std::string formatNumber(std::complex<double> v);  // real, or (u+iv)

}  // namespace flaps::parameters
