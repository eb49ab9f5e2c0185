// catalog (manual 10.7; docs/catalog.md).
#pragma once

#include "flaps/commands/command.h"

namespace flaps::commands {

class CatalogCommand : public Command {
 public:
  std::string name() const override { return "catalog"; }
  std::string summary() const override { return "list matrices in the database (ids or regular expressions)"; }
  std::vector<lang::OptionInfo> options() const override;
  void run(const lang::CommandCall& call, Context& ctx) override;
};

}  // namespace flaps::commands
