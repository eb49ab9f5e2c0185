// Matrix Market exchange format (manual 1.1.1, 10.6, 10.12 "matrix market"; decisions.md).
//
// Banner `%%MatrixMarket matrix <coordinate|array> <real|complex|integer|pattern>
// <general|symmetric|hermitian|skew-symmetric>`, comment lines starting with %, a size line
// (rows cols [entries]) and the data: 1-based "i j value" triples for coordinate, or values in
// column order for array. Symmetric, Hermitian and skew-symmetric files store the lower
// triangle (array: with the diagonal, except skew-symmetric); the upper part is rebuilt as
// A(j,i) = A(i,j), conj(A(i,j)) or -A(i,j). Pattern entries read as 1. Coordinate entries
// given twice are summed (the usual convention of Matrix Market readers).
//
// Flaps convention (decisions.md): the comment line right after the banner, `% mid: NAME`,
// carries the matrix id; without it the id is the file's base name without extension.
#pragma once

#include <string>
#include <string_view>

#include "flaps/formats/matrix.h"

namespace flaps::formats {

NamedMatrix readMatrixMarket(const std::string& path, const ReadLimits& limits = {});
NamedMatrix readMatrixMarketText(std::string_view text, const std::string& fileName,
                                 const ReadLimits& limits = {});
bool looksLikeMatrixMarket(std::string_view text);

struct MatrixMarketWriteOptions {
  enum class Layout { Auto, Coordinate, Array };       // Auto: coordinate for sparse matrices
  enum class Symmetry { General, Auto };                // Auto: detect exact (skew/Hermitian) symmetry
  Layout layout = Layout::Auto;
  Symmetry symmetry = Symmetry::Auto;
  bool integer = false;  // write the "integer" field (values must be integral and real)
  bool pattern = false;  // write the "pattern" field (coordinate only, values dropped)
};

// Values are written with 17 significant digits and read back bit-exactly.
std::string writeMatrixMarketText(const NamedMatrix& m, const MatrixMarketWriteOptions& opt = {});
void writeMatrixMarket(const std::string& path, const NamedMatrix& m,
                       const MatrixMarketWriteOptions& opt = {});

}  // namespace flaps::formats
