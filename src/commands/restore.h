// restore (manual 10.19; docs/restore.md).
#pragma once

#include "flaps/commands/command.h"

namespace flaps::commands {

class RestoreCommand : public Command {
 public:
  std::string name() const override { return "restore"; }
  std::string summary() const override { return "read every matrix of a savefile into the database"; }
  std::vector<lang::OptionInfo> options() const override;
  void run(const lang::CommandCall& call, Context& ctx) override;
};

}  // namespace flaps::commands
