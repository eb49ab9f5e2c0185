#include "commands/catalog.h"

#include <algorithm>
#include <regex>

#include "commands/print.h"

namespace flaps::commands {

std::vector<lang::OptionInfo> CatalogCommand::options() const { return {}; }

void CatalogCommand::run(const lang::CommandCall& call, Context& ctx) {
  lang::OptionReader opts(call, options());
  IdRequest req = collectIds(opts, call);
  opts.rejectUnused();
  std::vector<db::Entry> shown;
  auto add = [&](const std::vector<db::Entry>& found) {
    for (const auto& e : found)
      if (std::none_of(shown.begin(), shown.end(),
                       [&](const db::Entry& x) { return x.object == e.object; }))
        shown.push_back(e);
  };
  if (req.names.empty()) {
    add(selectIds(req, ctx.database, true, false));
  } else {
    // Each item is a matrix id; when it is not a valid id or selects nothing
    // it is tried as a regular expression over the id text (appendix I).
    for (const auto& n : req.names) {
      IdRequest one;
      one.names = {n};
      one.attributes = req.attributes;
      std::vector<db::Entry> found;
      bool validId = true;
      try {
        found = selectIds(one, ctx.database, true, false);
      } catch (const Error&) {
        validId = false;
      }
      if (found.empty()) {
        try {
          found = ctx.database.selectRegex(std::regex(n.text));
        } catch (const std::regex_error& e) {
          if (!validId)
            throw Error("catalog: \"" + n.text + "\" is neither a matrix id nor a regular expression (" +
                        e.what() + ")", n.loc);
        }
      }
      add(found);
    }
  }
  size_t width = 0;
  for (const auto& e : shown) width = std::max(width, e.id.str().size());
  for (const auto& e : shown) {
    std::string id = e.id.str();
    *ctx.out << id << std::string(width - id.size() + 2, ' ') << e.object->describe() << '\n';
  }
  *ctx.out << shown.size() << (shown.size() == 1 ? " matrix" : " matrices") << " of "
           << ctx.database.entries().size() << " in the database\n";
}

}  // namespace flaps::commands
