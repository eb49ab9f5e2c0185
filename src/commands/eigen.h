// eigen: vibration, buckling and quadratic eigenproblems of nodal or generalized
// models (manual 1.1.4, 3.2.1 eq. 3.14; decisions.md "eigen"; docs/eigen.md).
#pragma once

#include "flaps/commands/command.h"

namespace flaps::commands {

class EigenCommand : public Command {
 public:
  std::string name() const override { return "eigen"; }
  std::string summary() const override { return "vibration modes, buckling loads and quadratic eigenproblems"; }
  std::vector<lang::OptionInfo> options() const override;
  void run(const lang::CommandCall& call, Context& ctx) override;
};

}  // namespace flaps::commands
