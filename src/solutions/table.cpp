// Solutions as tables; see table.h.
#include "flaps/solutions/table.h"

#include "flaps/core/error.h"

namespace flaps::solutions {

const char* pointKindName(PointKind k) {
  switch (k) {
    case PointKind::Start: return "start";
    case PointKind::Regular: return "regular";
    case PointKind::Target: return "target";
    case PointKind::LimitPoint: return "limit";
    case PointKind::Bound: return "bound";
  }
  return "regular";
}

std::vector<formats::CsvColumn> solutionTable(const Solution& s, const TableOptions& opt) {
  std::vector<int> cols;
  std::vector<std::string> names;
  if (opt.params.empty()) {
    for (size_t k = 0; k < s.params.size(); ++k) cols.push_back(int(k));
  } else {
    for (const std::string& p : opt.params) {
      const int c = s.column(p);
      if (c < 0) {
        for (const auto& q : s.params) names.push_back(q.name);
        std::string msg = "solution '" + s.id + "' has no parameter '" + p + "'";
        const std::string near = nearestName(p, names);
        if (!near.empty()) msg += "; did you mean '" + near + "'?";
        throw Error(msg);
      }
      cols.push_back(c);
    }
  }
  std::vector<formats::CsvColumn> t(4 + cols.size());
  t[0].name = "mode";
  t[1].name = "cut";
  t[2].name = "point";
  t[3].name = "target";
  for (size_t k = 0; k < cols.size(); ++k) t[4 + k].name = s.params[size_t(cols[k])].name;
  for (const SolutionCurve& c : s.curves)
    for (const SolutionPoint& p : c.points) {
      if (opt.targetsOnly && p.kind != PointKind::Target) continue;
      t[0].numbers.push_back(c.mode);
      t[1].numbers.push_back(c.cut);
      t[2].text.push_back(pointKindName(p.kind));
      t[3].text.push_back(p.kind == PointKind::Target ? p.targetParam : "");
      for (size_t k = 0; k < cols.size(); ++k) t[4 + k].numbers.push_back(p.values(cols[k]));
    }
  return t;
}

}  // namespace flaps::solutions
