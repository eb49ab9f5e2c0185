// reduce: Guyan (static condensation) and Craig-Bampton reduction of nodal
// models (manual 3.1.1 eqs. 3.2-3.7, appendix H.2.1; docs/reduce.md).
#pragma once

#include "flaps/commands/command.h"

namespace flaps::commands {

class ReduceCommand : public Command {
 public:
  std::string name() const override { return "reduce"; }
  std::string summary() const override { return "Guyan and Craig-Bampton reduction of mass and stiffness"; }
  std::vector<lang::OptionInfo> options() const override;
  void run(const lang::CommandCall& call, Context& ctx) override;
};

}  // namespace flaps::commands
