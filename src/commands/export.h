// export (manual 10.8; docs/export.md).
#pragma once

#include "flaps/commands/command.h"

namespace flaps::commands {

class ExportCommand : public Command {
 public:
  std::string name() const override { return "export"; }
  std::string summary() const override { return "write matrices to files (.mm, .mat, .op4)"; }
  std::vector<lang::OptionInfo> options() const override;
  void run(const lang::CommandCall& call, Context& ctx) override;
};

}  // namespace flaps::commands
