// purge (manual 10.17; docs/purge.md).
#pragma once

#include "flaps/commands/command.h"

namespace flaps::commands {

class PurgeCommand : public Command {
 public:
  std::string name() const override { return "purge"; }
  std::string summary() const override { return "remove matrices from the database"; }
  std::vector<lang::OptionInfo> options() const override;
  void run(const lang::CommandCall& call, Context& ctx) override;
};

}  // namespace flaps::commands
