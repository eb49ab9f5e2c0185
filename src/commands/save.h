// save (manual 10.20; docs/save.md).
#pragma once

#include "flaps/commands/command.h"
#include "flaps/database/object.h"
#include "flaps/parameters/table.h"

namespace flaps::commands {

class SaveCommand : public Command {
 public:
  std::string name() const override { return "save"; }
  std::string summary() const override { return "write matrices to a portable savefile"; }
  std::vector<lang::OptionInfo> options() const override;
  void run(const lang::CommandCall& call, Context& ctx) override;
};

// The job's parameter table as a savefile record (manual chapter 5: the table
// persists from command to command and travels with savefiles). It is written
// under the id "parameters" with every save and replaces the job's table on
// restore; it never enters the matrix database.
class SavedParameters : public db::Object {
 public:
  explicit SavedParameters(parameters::ParameterTable t) : table(std::move(t)) {}
  parameters::ParameterTable table;

  std::string kind() const override { return "parameters"; }
  std::unique_ptr<db::Object> clone() const override { return std::make_unique<SavedParameters>(*this); }
  void write(xdr::Writer& out) const override { table.write(out); }
  static std::unique_ptr<db::Object> read(xdr::Reader& in) {
    return std::make_unique<SavedParameters>(parameters::ParameterTable::read(in));
  }
  std::string describe() const override { return "parameter table"; }
  bool print(std::ostream& out, const db::PrintSettings&) const override {
    out << table.presentation();
    return true;
  }
};

inline const char* kSavedParametersId = "parameters";

}  // namespace flaps::commands
