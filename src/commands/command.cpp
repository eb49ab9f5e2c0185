#include "flaps/commands/command.h"

#include <chrono>
#include <cstdio>
#include <stdexcept>

#include "flaps/commands/parameter_options.h"
#include "flaps/parameters/table.h"

namespace flaps::commands {

Registry& Registry::instance() {
  static Registry* registry = [] {
    auto* r = new Registry;
    registerAllCommands(*r);
    return r;
  }();
  return *registry;
}

void Registry::add(std::unique_ptr<Command> command) {
  if (!command) throw std::logic_error("Registry::add: null command");
  if (find(command->name())) throw std::logic_error("command registered twice: " + command->name());
  commands_.push_back(std::move(command));
}

Command* Registry::find(const std::string& name) const {
  for (const auto& c : commands_)
    if (c->name() == name) return c.get();
  return nullptr;
}

std::vector<std::string> Registry::names() const {
  std::vector<std::string> out;
  for (const auto& c : commands_) out.push_back(c->name());
  return out;
}

static std::string trimLines(const std::string& s) {
  size_t b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  size_t e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

void runWithBanner(Command& command, const lang::CommandCall& call, Context& ctx) {
  std::ostream& out = *ctx.out;
  out << "------------ Apex Command " << command.name() << '\n';
  out << call.name << " {\n";
  std::string opts = trimLines(call.optionsText);
  if (!opts.empty()) out << opts << '\n';
  out.flush();
  auto start = std::chrono::steady_clock::now();
  // Issue 17.6: a new parameter the command defines and nothing uses is most
  // often a misspelling; say so (after the command, and before its error if it fails).
  std::vector<std::string> before;
  std::map<std::string, std::string> equationsBefore;
  if (ctx.parameters) {
    before = ctx.parameters->names();
    equationsBefore = equationTexts(*ctx.parameters);
  }
  auto warnUnused = [&] {
    if (!ctx.parameters) return;
    for (const auto& n : unusedNewParameters(call, *ctx.parameters, ctx.database, before))
      *ctx.err << unusedParameterWarning(call, *ctx.parameters, n, before) << '\n';
    for (const auto& w : conversionByHandWarnings(call, *ctx.parameters, equationsBefore)) *ctx.err << w << '\n';
  };
  try {
    command.run(call, ctx);
  } catch (...) {
    warnUnused();
    throw;
  }
  warnUnused();
  double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f", sec);
  // ctx.out may have been redirected by the command itself (output{out=}).
  *ctx.out << "} ------------------ Apex command \"" << command.name() << "\" finished: " << buf
           << " sec\n";
  ctx.out->flush();
}

}  // namespace flaps::commands
