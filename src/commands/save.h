// save (manual 10.20; docs/save.md).
#pragma once

#include "flaps/commands/command.h"

namespace flaps::commands {

class SaveCommand : public Command {
 public:
  std::string name() const override { return "save"; }
  std::string summary() const override { return "write matrices to a portable savefile"; }
  std::vector<lang::OptionInfo> options() const override;
  void run(const lang::CommandCall& call, Context& ctx) override;
};

}  // namespace flaps::commands
