// A solution as a table for export (manual 10.8; issue 18 "Data out"): one row per point, or
// per target point, with named columns: mode, cut, point kind, the parameter a target hit,
// then every parameter in the external units the run printed (or the ones asked for).
#pragma once

#include <string>
#include <vector>

#include "flaps/formats/csv.h"
#include "flaps/solutions/solution.h"

namespace flaps::solutions {

struct TableOptions {
  std::vector<std::string> params;  // parameters in this order; all of the solution's when empty
  bool targetsOnly = false;         // only the target points
};

// Columns: "mode", "cut" (1-based; 0 when the run had no cuts), "point" (start, regular,
// target, limit, bound), "target" (the parameter that reached its target value; empty on
// other points), then the parameters. Rows follow the curves in order (mode, then along the
// curve). An unknown parameter name is an error naming the solution's parameters.
std::vector<formats::CsvColumn> solutionTable(const Solution& s, const TableOptions& opt = {});

const char* pointKindName(PointKind k);

}  // namespace flaps::solutions
