// MATLAB MAT-files through libmatio (manual 1.1.1, 10.8 ".mat", 10.12 "matlab").
//
// Reading takes every two-dimensional numeric variable (double, single and integer classes,
// real or complex, dense or sparse, logical sparse as 0/1) of a v4, v5 (compressed or not) or
// v7.3 (HDF5) file; cells, structs, strings and N-d arrays are skipped. Writing produces v5
// (optionally zlib-compressed) or v7.3 files that MATLAB and Octave load; a variable name that
// is not a MATLAB identifier is made one (see matlabName).
#pragma once

#include <string>
#include <vector>

#include "flaps/formats/matrix.h"

namespace flaps::formats {

std::vector<NamedMatrix> readMatFile(const std::string& path, const ReadLimits& limits = {});
bool looksLikeMatFile(std::string_view bytes);

struct MatWriteOptions {
  enum class Version { V5, V73 };
  Version version = Version::V5;
  bool compress = true;  // v5 only: zlib-compressed variables
};

// Dense single-precision matrices are written as class single, everything else as double.
void writeMatFile(const std::string& path, const std::vector<NamedMatrix>& matrices,
                  const MatWriteOptions& opt = {});

// A valid MATLAB identifier: letters, digits and '_', starting with a letter, at most 63
// characters; other characters become '_' ("genforce,rfr=0" -> "genforce_rfr_0").
std::string matlabName(const std::string& name);

}  // namespace flaps::formats

namespace flaps::formats {

// One field of a struct written by writeMatStruct: a numeric column vector, or (when `text` is
// not empty) a cell column of strings.
struct MatField {
  std::string name;
  std::vector<double> numbers;
  std::vector<std::string> text;
};

// A v5 MAT-file holding one 1x1 struct named `structName` (made a MATLAB identifier), whose
// fields are column vectors of equal length, e.g. a solution exported by export{id=pk, o=pk.mat}.
void writeMatStruct(const std::string& path, const std::string& structName, const std::vector<MatField>& fields);

}  // namespace flaps::formats
