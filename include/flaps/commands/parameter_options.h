// Command options that name or define parameters (manual 5.1, 5.6, 7.6).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "flaps/database/database.h"
#include "flaps/language/ast.h"
#include "flaps/parameters/table.h"

namespace flaps::commands {

// The items of a list of parameters, each a parameter definition without a value
// (7.6: active=(gc33[0.02:2], freq, vtas) gives limits inside the list). The limits,
// description or conversion of each item are applied to `table`; the names are
// returned in order. An item with a value or an equation is an error at the list.
std::vector<std::string> defineParameterList(const lang::Value& list, parameters::ParameterTable& table);

// Parameters a command created (names absent from `before`) that are not derived and
// that nothing uses: no equation of the table reads them, no parameterized matrix of
// the database depends on them, and the command names them nowhere but in their own
// definition. Such a definition is most often a misspelling (vtass[0:500], altt=20000,
// 5.6 lets it create a parameter), so each gets a warning with the close known names.
std::vector<std::string> unusedNewParameters(const lang::CommandCall& call, const parameters::ParameterTable& table,
                                             const db::Database& database, const std::vector<std::string>& before);
// The warning for one of them, located at its definition in `call`.
std::string unusedParameterWarning(const lang::CommandCall& call, const parameters::ParameterTable& table,
                                   const std::string& name, const std::vector<std::string>& before);

// Equations are in internal units (5.2), but the manual's 5.8 writes
// rfi = "(freq/HZPRS)*2/(vtas/KPIPS)", converting by hand. For each equation that is new
// or changed since `before` (name -> equation text) and that divides a parameter by the
// constant of its own conversion, a warning at the command that the value is converted
// twice (multiplying gives the external value, which may be meant).
std::vector<std::string> conversionByHandWarnings(const lang::CommandCall& call, const parameters::ParameterTable& table,
                                                  const std::map<std::string, std::string>& before);
// name -> equation text of every parameter with an equation, for the above.
std::map<std::string, std::string> equationTexts(const parameters::ParameterTable& table);

}  // namespace flaps::commands
