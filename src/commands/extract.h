// extract (manual 4.2, 10.9): rows, columns, diagonals or partitions of a matrix.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "flaps/commands/command.h"

namespace flaps::commands {

class ExtractCommand : public Command {
 public:
  std::string name() const override { return "extract"; }
  std::string summary() const override {
    return "extract rows, columns, diagonals, retained (rset) or eliminated (eset) partitions of a matrix";
  }
  std::vector<lang::OptionInfo> options() const override;
  void run(const lang::CommandCall& call, Context& ctx) override;
};

// What to take from one input matrix (10.9.2). Indices are 0-based; -1 stands
// for a row or column of zeros (a 0 in the user's list).
struct ExtractSpec {
  std::optional<std::vector<Eigen::Index>> rows, cols, diag;
  bool allDiagonals = false;  // bare `diag`
  std::optional<std::vector<Eigen::Index>> rset, eset;
};

// Applies a spec to a dense matrix (real or complex through the template in
// extract.cpp); throws flaps::Error(message) for an index outside the matrix
// or an rset/eset/diag on a non-square matrix.
Eigen::MatrixXd extractReal(const Eigen::MatrixXd& a, const ExtractSpec& spec);
Eigen::MatrixXcd extractComplex(const Eigen::MatrixXcd& a, const ExtractSpec& spec);

}  // namespace flaps::commands
