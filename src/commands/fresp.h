// fresp: steady-state frequency response (manual 1.1.4, 3.3; decisions.md "fresp";
// docs/fresp.md).
//
// Solves D(i omega) q = f over a frequency sweep at fixed flight conditions
// (every combination of multiple-valued parameters is a cut), with
//   D = -omega^2 M + i omega (G + V) + (1 + i sdamp) K - dpress Q(i omega/vtas) + T(i omega)
// for force vectors made by `force` and for unit displacements of
// constrained coordinates. The sweep refines itself where the outputs
// curve, locates every peak of the chosen outputs exactly (targets of
// <output>mag) and is stored as "solution,id=<id>" with ESA plot files.
#pragma once

#include "flaps/commands/command.h"

namespace flaps::commands {

class FrespCommand : public Command {
 public:
  std::string name() const override { return "fresp"; }
  std::string summary() const override { return "frequency response D(i omega) q = f over a frequency sweep"; }
  std::vector<lang::OptionInfo> options() const override;
  void run(const lang::CommandCall& call, Context& ctx) override;
};

}  // namespace flaps::commands
