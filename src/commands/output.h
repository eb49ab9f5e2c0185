// output (manual 10.14): redirect standard output/error of later commands,
// set environment variables, page width and timer level.
#pragma once

#include "flaps/commands/command.h"

namespace flaps::commands {

class OutputCommand : public Command {
 public:
  std::string name() const override { return "output"; }
  std::string summary() const override {
    return "redirect output, set environment variables, page width and timing level";
  }
  std::vector<lang::OptionInfo> options() const override;
  void run(const lang::CommandCall& call, Context& ctx) override;
};

// Sets NAME=value from the text of an env option at the moment it is used:
// references left in the text are expanded now, and a reference to NAME that
// is empty drops its adjacent ':' (docs/output.md). Returns NAME.
std::string applyEnvironmentAssignment(const lang::Value& v);

}  // namespace flaps::commands
