// force: force vectors for fresp and tresp (manual 4.5; docs/force.md).
//
//   force { o=f1, order=2, gc=1, mag=1, phase=0 }        generalized forces
//   force { o=f2, modes=phi, dof=(12, 40), mag=(1, 2) }  Phi^T F, F on rows of phi
//   force { o=f3, modes=phi, nodal=F }                   Phi^T F for a nodal force matrix
//
// The result is a complex matrix, one column per force vector.
#pragma once

#include "flaps/commands/command.h"

namespace flaps::commands {

class ForceCommand : public Command {
 public:
  std::string name() const override { return "force"; }
  std::string summary() const override { return "force vectors for fresp and tresp (generalized or nodal)"; }
  std::vector<lang::OptionInfo> options() const override;
  void run(const lang::CommandCall& call, Context& ctx) override;
};

}  // namespace flaps::commands
