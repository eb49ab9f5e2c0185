// vis: 2D plots of solutions and ESA files (manual 8.3, 10.21; decisions.md
// "Visualization without a display": plots are written to files).
#pragma once

#include "flaps/commands/command.h"

namespace flaps::commands {

class VisCommand : public Command {
 public:
  std::string name() const override { return "vis"; }
  std::string summary() const override { return "plot solution curves to PNG, SVG, PDF or HTML files"; }
  std::vector<lang::OptionInfo> options() const override;
  void run(const lang::CommandCall& call, Context& ctx) override;
};

}  // namespace flaps::commands
