// The command interface and the single command registry.
//
// Each command of chapter 10 is one class in src/commands/<name>.{h,cpp},
// derived from Command, and listed once in src/commands/registry.cpp. The
// interpreter looks commands up by name (case sensitive, 10.1) and calls run();
// a command reports failure by throwing flaps::Error.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "flaps/commands/context.h"
#include "flaps/language/ast.h"
#include "flaps/language/options.h"

namespace flaps::commands {

class Command {
 public:
  virtual ~Command() = default;
  virtual std::string name() const = 0;
  virtual std::string summary() const = 0;  // one line, for `apex -h` and docs
  // Options the command knows by keyword, for spelling checks and help.
  virtual std::vector<lang::OptionInfo> options() const { return {}; }
  virtual void run(const lang::CommandCall& call, Context& ctx) = 0;
};

class Registry {
 public:
  static Registry& instance();  // filled by registerAllCommands() on first use
  void add(std::unique_ptr<Command> command);
  Command* find(const std::string& name) const;
  std::vector<std::string> names() const;

 private:
  std::vector<std::unique_ptr<Command>> commands_;
};

// The one table of commands (src/commands/registry.cpp).
void registerAllCommands(Registry& registry);

// Runs a command with the manual's header and footer lines (10.16.4 example):
//   ------------ Apex Command print
//   print {
//   <options as written>
//   ...
//   } ------------------ Apex command "print" finished: 0.01 sec
// Throws whatever the command throws.
void runWithBanner(Command& command, const lang::CommandCall& call, Context& ctx);

}  // namespace flaps::commands
