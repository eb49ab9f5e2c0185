// Matrices and nodal data as the file readers and writers see them (manual 1.1.1, 10.8, 10.12).
//
// This library knows nothing of the matrix database: the import and export commands convert
// these plain structures. A matrix read from a file keeps what the file says about it (its
// storage form, precision and the grid/component labels of its rows and columns) so that a
// file written back from it carries the same information.
#pragma once

#include <complex>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/SparseCore>

namespace flaps::formats {

using RealDense = Eigen::MatrixXd;
using ComplexDense = Eigen::MatrixXcd;
using RealSparse = Eigen::SparseMatrix<double>;
using ComplexSparse = Eigen::SparseMatrix<std::complex<double>>;
using MatrixData = std::variant<RealDense, ComplexDense, RealSparse, ComplexSparse>;

// A structural freedom: a grid (node) and a component 1-6 (0 for a scalar or extra point).
struct Freedom {
  int64_t node = 0;
  int dof = 0;
  bool operator==(const Freedom&) const = default;
  auto operator<=>(const Freedom&) const = default;
};

// OUTPUT4 form codes (NASTRAN DMAP); 0 means "not stated by the file".
enum Form : int {
  kFormUnknown = 0, kSquare = 1, kRectangular = 2, kDiagonal = 3, kLower = 4, kUpper = 5,
  kSymmetric = 6, kIdentity = 8, kPseudoIdentity = 9
};

enum class Precision { Single, Double };

struct NamedMatrix {
  std::string name;
  MatrixData data = RealDense();
  int form = kFormUnknown;
  Precision precision = Precision::Double;
  std::vector<Freedom> rowLabels;  // empty or one per row
  std::vector<Freedom> colLabels;  // empty or one per column

  int64_t rows() const;
  int64_t cols() const;
  bool isComplex() const { return data.index() == 1 || data.index() == 3; }
  bool isSparse() const { return data.index() >= 2; }
  int64_t nonZeros() const;  // stored entries (rows*cols for dense)
  ComplexDense toComplexDense() const;
  ComplexSparse toComplexSparse() const;
};

inline NamedMatrix namedMatrix(std::string name, MatrixData data) {
  NamedMatrix m;
  m.name = std::move(name);
  m.data = std::move(data);
  return m;
}

// A short description of one matrix in a file, for `apex catalog FILE`.
struct MatrixInfo {
  std::string name;
  int64_t rows = 0, cols = 0;
  bool complex = false, sparse = false;
  int form = kFormUnknown;
  std::string detail;  // e.g. "OUTPUT4 form 6, double", "DMIG IFO 6"
};
MatrixInfo describe(const NamedMatrix& m, std::string detail = {});

// Limits that keep a corrupt or hostile file from exhausting memory. Counts in a file are also
// checked against the bytes left, so these only matter for headers that announce huge
// dimensions with little data (e.g. an identity form or mostly empty columns).
struct ReadLimits {
  int64_t maxDimension = int64_t(1) << 24;      // rows or columns of one matrix
  int64_t maxDenseEntries = int64_t(1) << 27;   // larger results are returned sparse
};

}  // namespace flaps::formats
