// gyro: gyroscopic matrices of spinning rigid bodies at nodes, in nodal or modal
// coordinates (manual 4.4 eq. 4.5, 10.11; docs/gyro.md).
#pragma once

#include "flaps/commands/command.h"

namespace flaps::commands {

class GyroCommand : public Command {
 public:
  std::string name() const override { return "gyro"; }
  std::string summary() const override { return "gyroscopic matrix of spinning rigid bodies at nodes"; }
  std::vector<lang::OptionInfo> options() const override;
  void run(const lang::CommandCall& call, Context& ctx) override;
};

}  // namespace flaps::commands
