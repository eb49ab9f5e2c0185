// Small file readers for the command-line viewers (apex matview, apex amvis).
//
// These are deliberately local and minimal: the formats library (issue 7) is
// being written at the same time and will own the full readers; the viewers
// should switch to it when it lands. Both give flaps::Error with file and
// line on malformed input.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "flaps/visualization/animode.h"

namespace flaps::visualization {

// A Matrix Market file (coordinate or array; real, integer, complex or pattern;
// general, symmetric, skew-symmetric or Hermitian), expanded to a dense
// matrix. The matrix id comes from a "% mid: name" line after the banner
// (decisions.md), else the file's base name.
struct MatrixFile {
  std::string id;
  bool complex = false;
  Eigen::MatrixXcd values;  // real files have zero imaginary parts
};
MatrixFile readMatrixMarketLocal(const std::string& path);

// The nodal data of a Universal file: dataset 15 (nodes), 82 (trace lines:
// connectivity, 0 = pen up, lines joined with a 0 between them) and 55
// (modes: real or complex, 3 or 6 values per node; only translations kept).
// Dataset 2411 (nodes, double precision) is read too; others are skipped.
struct UniversalMode {
  int number = 0;                // mode number from the dataset
  double sigma = 0, omega = 0;   // rad/s: from the eigenvalue, or omega = 2 pi f for a real mode
  std::string title;             // the dataset's first ID line
  Eigen::MatrixX3cd shape;       // per node of the file (rows in node order), zero where absent
};
struct UniversalFile {
  std::vector<long> nodeIds;
  Eigen::MatrixX3d nodes;
  std::vector<long> connectivity;
  std::vector<UniversalMode> modes;
};
UniversalFile readUniversalLocal(const std::string& path);

// The model of mode k (0-based) of a Universal file, ready for animation.
ModeModel modeModel(const UniversalFile& uf, size_t k);

}  // namespace flaps::visualization
