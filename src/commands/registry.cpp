// The one table of apex commands. Each command adds exactly one line here
// (and one #include): keep the list alphabetical.
#include "flaps/commands/command.h"

#include "commands/alge.h"
#include "commands/extract.h"
#include "commands/merge.h"
#include "commands/output.h"

namespace flaps::commands {

void registerAllCommands(Registry& registry) {
  registry.add(std::make_unique<AlgeCommand>());
  registry.add(std::make_unique<ExtractCommand>());
  registry.add(std::make_unique<MergeCommand>());
  registry.add(std::make_unique<OutputCommand>());
}

}  // namespace flaps::commands
