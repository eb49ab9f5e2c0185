// alge (manual 4.1, 10.5): matrix algebra on constant matrices.
#pragma once

#include "flaps/commands/command.h"
#include "flaps/database/matrix_id.h"

namespace flaps::commands {

class AlgeCommand : public Command {
 public:
  AlgeCommand();  // also registers the deck functions below
  std::string name() const override { return "alge"; }
  std::string summary() const override {
    return "matrix algebra: + - * /, (t) (*) (-1) (-t), pseudo-inverse, diag, real, imag, conj, MAC";
  }
  void run(const lang::CommandCall& call, Context& ctx) override;
};

// The id of a result: the output name (or id) the user wrote, plus the
// attributes of the selected matrix that the output does not already have.
// alge and extract use it when a partial id selects several matrices, so
// that "gf = 2*genforce" makes gf,rfr=..,rfi=..,mach=.. for each genforce.
db::MatrixId resultId(const std::string& output, const SourceLoc& where, const db::MatrixId& selected);

// The text and location of an option written as `name = expression`: the
// option as written (Option::rawText) when the parser kept it, otherwise
// rebuilt from its key and value.
std::string equationText(const lang::Option& o);

// Deck functions that read matrices into the statement language, so that a
// deck can check its own results (`if (matrixNorm("err") > 1e-10) exit(1);`):
//   element(id, i, j)      real part of element (i, j), 1-based
//   imagElement(id, i, j)  imaginary part (0 for a real matrix)
//   matrixNorm(id)         Frobenius norm sqrt(sum |a_ij|^2)
//   matrixRows(id), matrixCols(id)   dimensions (int)
// `id` must name exactly one real or complex matrix (sparse too).
void registerMatrixFunctions();

}  // namespace flaps::commands
