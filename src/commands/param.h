// param: matrices that are functions of parameters (manual chapter 6, 10.15).
//
// This release builds interpolated matrices (tensor-product splines in any
// number of parameters, taken from matrix-id attributes or from {param=value}
// option-options, 6.1 and appendix F) and matrix-element equations ([i,j] =
// equation, 6.3). The result is stored as a ParameterizedMatrix recipe and
// evaluated wherever the matrix is used, with exact derivatives.
#pragma once

#include "flaps/commands/command.h"

namespace flaps::commands {

class ParamCommand : public Command {
 public:
  std::string name() const override { return "param"; }
  std::string summary() const override { return "parameterize matrices: interpolation and element equations"; }
  std::vector<lang::OptionInfo> options() const override;
  void run(const lang::CommandCall& call, Context& ctx) override;
};

}  // namespace flaps::commands
