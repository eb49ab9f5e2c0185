// Inputs shared by the nodal-model commands (eigen, modes, gyro, reduce): real
// matrices stored dense or sparse, and a nodal data set (nodes, freedoms,
// coordinate systems) named by set=N or by explicit options.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Sparse>

#include "flaps/commands/context.h"
#include "flaps/language/options.h"

namespace flaps::commands {

// A real matrix from the database: `sparse` keeps a sparse one sparse.
struct RealInput {
  std::string id;  // as stored
  bool sparse = false;
  Eigen::MatrixXd dense;
  Eigen::SparseMatrix<double> sp;
  Eigen::Index rows() const { return sparse ? sp.rows() : dense.rows(); }
  Eigen::Index cols() const { return sparse ? sp.cols() : dense.cols(); }
  Eigen::SparseMatrix<double> asSparse() const;
  Eigen::MatrixXd asDense() const;
};

// The option `key` names a real matrix (required unless `required` is false).
// Errors point at the option's value.
std::optional<RealInput> realInput(lang::OptionReader& opts, const std::string& command, const std::string& key,
                                   const std::string& what, Context& ctx, bool required);

struct NodalSet {
  std::shared_ptr<const db::Nodes> nodes;
  std::shared_ptr<const db::Freedoms> freedoms;
  std::vector<db::CoordSystem> systems;
  db::MatrixId nodesId, freedomsId;
};

// nodes=/freedoms=/coordsys= or nodes,set=N / freedoms,set=N / coordsys,set=N.
// `needNodes`: whether nodes are required (freedoms always are).
NodalSet nodalSet(lang::OptionReader& opts, const std::string& command, Context& ctx, bool needNodes);

// "name" or "name,set=N" when set= was given.
std::string withSet(const std::string& name, const std::optional<std::string>& set);

}  // namespace flaps::commands
