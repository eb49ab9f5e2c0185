// import (manual 10.12; docs/import.md).
#pragma once

#include "flaps/commands/command.h"

namespace flaps::commands {

class ImportCommand : public Command {
 public:
  std::string name() const override { return "import"; }
  std::string summary() const override { return "read matrices from files (Matrix Market, OUTPUT4, DMIG, MAT-files, ...)"; }
  std::vector<lang::OptionInfo> options() const override;
  void run(const lang::CommandCall& call, Context& ctx) override;
};

}  // namespace flaps::commands
