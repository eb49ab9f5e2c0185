// Reading a matrix where a command needs its value: `mid{p1=v1, ...}` (manual 6, 10.15.4).
//
// A parameterized matrix followed by braces is evaluated at the values given there, external
// units, every other parameter at the job table's current value; empty braces `mid{}` force the
// evaluation of a parameterized matrix that needs no values (10.15.4, stab2's `psip{ }`). A name
// in the braces that the matrix does not depend on, a value that is not a number, and values
// given to a matrix that is not parameterized are flaps::Error at the deck location. alge,
// extract, print and param's i= all read matrices through these functions.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "flaps/commands/context.h"
#include "flaps/language/ast.h"
#include "flaps/parameterizations/parameterized.h"
#include "flaps/parameters/table.h"

namespace flaps::commands {

// One `name = value` item of the braces, as written.
struct ValueItem {
  std::string name, text;
  SourceLoc loc;
};

// Items of option-options (`Mass{cg=8, fuel=(0.5)}`); a bare keyword or a non-keyword form is
// an error at its location.
std::vector<ValueItem> valueItems(const std::vector<lang::Option>& options);

// The values at which `m` is evaluated for `items` (real or complex literals, 2.4, external
// units): the items themselves, and every other parameter `m` reads (ParameterizedMatrix::
// valueNames) derived from them by the equations of 5.5 where the job's parameter states
// allow (P{alt=35000, vtas=500} gives mach, rho, dpress ..., as stab would), otherwise at
// the table's current value. `table` is the table to evaluate `m` with: the job's when nothing
// is derived, else `scratch`, the copy that derivation ran in (the job's is unchanged). An item `m`
// neither depends on nor derives anything from, a value outside the parameter's limits or
// complex for a real parameter is an error at the item. `id` names the matrix in messages.
struct BraceValues {
  parameterizations::ParameterValues values;
  const parameters::ParameterTable* table = nullptr;
  std::shared_ptr<parameters::ParameterTable> scratch;
};
BraceValues parameterValues(const parameterizations::ParameterizedMatrix& m, const std::string& id,
                            const std::vector<ValueItem>& items, const parameters::ParameterTable& table);

// The object of `entry` as a plain matrix: a parameterized one evaluated at `items` (its other
// parameters at the table's current values), a database matrix as it is. `items` given to a
// matrix that is not parameterized is an error at `where`.
db::ObjectPtr evaluatedMatrix(const db::Entry& entry, const std::vector<ValueItem>& items, const Context& ctx,
                              const SourceLoc& where);

// "Mass{cg=8, fuel=2}" written as one string (the deck functions element(), matrixNorm() ...):
// the id before the braces and the items inside; `braces` tells whether there were any.
void splitEvaluation(const std::string& text, const SourceLoc& loc, std::string& id, std::vector<ValueItem>& items,
                     bool& braces);

// The value of the matrix a string names, evaluated as splitEvaluation() reads it; a
// parameterized matrix without braces at the table's current values.
Eigen::MatrixXcd matrixByText(const std::string& text, const Context& ctx, const SourceLoc& loc);

// True when `object` is a parameterized matrix.
bool isParameterized(const db::ObjectPtr& object);

}  // namespace flaps::commands
