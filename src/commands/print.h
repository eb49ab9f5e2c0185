// print (manual 10.16), and the option handling every data-management command
// shares: matrix ids written as options, attribute=value options that narrow
// them (or select by themselves), and the conversions to and from the
// formats library's plain matrices (Matrix Market for print{o=x.mm}, import, export).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "flaps/commands/command.h"
#include "flaps/commands/matrix_value.h"
#include "flaps/formats/matrix.h"

namespace flaps::commands {

// The ids and attributes written in a command's options. Keyword options
// without a value are matrix ids (lists allowed: ("a" to "c")); keyword=value
// options whose keyword is not one of the command's own are attributes, added
// to every id (print{set=1, nodes, freedoms} -> "nodes,set=1", "freedoms,set=1")
// or, with no id, selecting on their own (print{set=10}, save{id=pk}).
struct IdRequest {
  struct Name {
    std::string text;
    SourceLoc loc;
    // mid{p=v, ...} (10.15.4): evaluate a parameterized matrix (only where allowed).
    bool braces = false;
    std::vector<ValueItem> values;
  };
  std::vector<Name> names;
  std::vector<db::Attribute> attributes;
  SourceLoc attributesLoc;
  bool empty() const { return names.empty() && attributes.empty(); }
};
// Takes every option not yet used by `opts` that is an id or an attribute and marks it used.
// Ids with braces (evaluation values) are accepted only when `allowValues`.
IdRequest collectIds(lang::OptionReader& opts, const lang::CommandCall& call, bool allowValues = false);
// The entries the request selects, in catalog order, each once. An empty
// request selects everything. Names use the automatic trailing ellipsis when
// `autoEllipsis`; a name that selects nothing is an error when `required`.
std::vector<db::Entry> selectIds(const IdRequest& req, const db::Database& database,
                                 bool autoEllipsis, bool required);

// Database object <-> formats::NamedMatrix (name = canonical id text).
// Returns false when the object is not a numeric matrix.
bool toNamedMatrix(const db::Entry& e, formats::NamedMatrix& out);
// Dense when rows*cols <= kDenseLimit, else sparse (nodal models).
constexpr int64_t kDenseLimit = int64_t(1) << 20;
db::ObjectPtr fromNamedMatrix(const formats::NamedMatrix& m);

// A file name made from a matrix id for print's automatic .mm output (and vis's .png): a
// spelling safe in shells, "target,id=pk" -> "target_id_pk" + extension.
std::string fileNameForId(const db::MatrixId& id, const std::string& extension);

// print{..., matview}: drawn by the visualization library, which installs the
// handler at start-up; (entry, o= file or "" for the default name, context).
using MatviewHandler = std::function<void(const db::Entry&, const std::string&, Context&)>;
void setMatviewHandler(MatviewHandler handler);

class PrintCommand : public Command {
 public:
  std::string name() const override { return "print"; }
  std::string summary() const override {
    return "print matrices, nodes, freedoms (human-readable, or Matrix Market when too wide)";
  }
  std::vector<lang::OptionInfo> options() const override;
  void run(const lang::CommandCall& call, Context& ctx) override;
};

}  // namespace flaps::commands
