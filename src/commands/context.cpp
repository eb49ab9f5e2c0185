#include "flaps/commands/context.h"

#include <filesystem>

namespace flaps::commands {

std::string Context::resolveFile(const std::string& name) const {
  // Data blocks are flat names; anything with a directory part is a real path.
  if (tmpDir.empty() || name.empty() || name.find('/') != std::string::npos) return name;
  std::error_code ec;
  std::filesystem::path p = std::filesystem::path(tmpDir) / name;
  if (std::filesystem::is_regular_file(p, ec)) return p.string();
  return name;
}

}  // namespace flaps::commands
