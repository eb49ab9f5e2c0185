// NASTRAN DMIG bulk data (manual 1.1.1 and 10.12 "dmig"; algorithms.md "NASTRAN DMIG").
//
// A matrix is a header entry `DMIG NAME 0 IFO TIN TOUT POLAR _ NCOL` and column entries
// `DMIG NAME GJ CJ _ G1 C1 A1 B1` whose continuations carry further (Gi, Ci, Ai, Bi) groups,
// two per continuation line (one per line in large field). Fields are small (8 columns),
// large (`DMIG*`, 16 columns, with `*` continuation lines) or free (comma separated). IFO is
// 1 square, 2 rectangular, 6 symmetric (one triangle given; mirrored here), 9 rectangular with
// columns numbered 1..NCOL in GJ. TIN/TOUT 1-4 as in OUTPUT4 (real/complex, single/double);
// TOUT 0 means TIN. POLAR = 1 gives complex values as amplitude and phase in degrees.
//
// Rows and columns are labelled by (grid, component): the distinct labels sorted ascending
// (NASTRAN's internal order without a model); square and symmetric matrices use one set of
// labels for both. A column or term given twice keeps the last value. Other bulk data entries,
// comments ($) and executive/case control lines are ignored.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "flaps/formats/matrix.h"

namespace flaps::formats {

std::vector<NamedMatrix> readDmig(const std::string& path, const ReadLimits& limits = {});
std::vector<NamedMatrix> readDmigText(std::string_view text, const std::string& fileName,
                                      const ReadLimits& limits = {});
bool looksLikeDmig(std::string_view text);

struct DmigWriteOptions {
  // Free: comma-separated, 17 significant digits, bit-exact. Large: DMIG* 16-column fields,
  // 10 significant digits (what every NASTRAN accepts).
  enum class Style { Free, Large };
  Style style = Style::Free;
};

// Labels: a matrix without labels is written with scalar-point labels (grid = index, component
// 0). IFO is 6 when `form` is symmetric (lower triangle written), 1 when square with equal row
// and column labels, else 2. NCOL is written for IFO 2.
std::string writeDmigText(const std::vector<NamedMatrix>& matrices, const DmigWriteOptions& opt = {});
void writeDmig(const std::string& path, const std::vector<NamedMatrix>& matrices,
               const DmigWriteOptions& opt = {});

}  // namespace flaps::formats
