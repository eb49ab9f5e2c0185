// modes: rigid-body modes of a nodal model from its geometry, and modes matrices
// moved into the nodes' local coordinate systems (manual 3.2.1; demos modes1,
// modes2 of 9.1; docs/modes.md).
#pragma once

#include "flaps/commands/command.h"

namespace flaps::commands {

class ModesCommand : public Command {
 public:
  std::string name() const override { return "modes"; }
  std::string summary() const override { return "rigid-body modes from node coordinates; modes in local coordinate systems"; }
  std::vector<lang::OptionInfo> options() const override;
  void run(const lang::CommandCall& call, Context& ctx) override;
};

}  // namespace flaps::commands
