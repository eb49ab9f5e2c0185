// stab: aeroelastic stability (flutter) curves traced by continuation (manual 7, 10.10).
//
// Solves D(s, ...) q = 0 with (eq. 10.1)
//   D = s^2 M + s (G + V) + (1 + i sdamp) K - dpress Q(p, mach) + T
// for the three active parameters and the generalized coordinates q, tracing
// one curve per aeroelastic mode from start points at the lower limit of the
// velocity-like active (7.3), over every combination of multiple-valued fixed
// parameters (cuts, 7.3.1). Targets are located by the corrector; results are
// printed, written to ESA plot files and stored as "solution,id=<id>".
#pragma once

#include "flaps/commands/command.h"

namespace flaps::commands {

class StabCommand : public Command {
 public:
  std::string name() const override { return "stab"; }
  std::string summary() const override { return "flutter (aeroelastic stability) curves by continuation"; }
  std::vector<lang::OptionInfo> options() const override;
  void run(const lang::CommandCall& call, Context& ctx) override;
};

// Registers the deck functions checkTarget and targetValues (decisions.md).
void registerStabFunctions();

}  // namespace flaps::commands
