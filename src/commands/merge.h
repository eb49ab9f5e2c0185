// merge (manual 4.3, 10.13): stack matrices as block rows or block columns.
#pragma once

#include "flaps/commands/command.h"

namespace flaps::commands {

class MergeCommand : public Command {
 public:
  std::string name() const override { return "merge"; }
  std::string summary() const override {
    return "stack matrices as block rows or columns (nodes, freedoms and subsets as rows)";
  }
  void run(const lang::CommandCall& call, Context& ctx) override;
};

}  // namespace flaps::commands
