// vis: see vis.h and docs/vis.md.
#include "commands/vis.h"

#include <algorithm>
#include <cmath>
#include <regex>

#include "flaps/core/error.h"
#include "flaps/formats/esa.h"
#include "flaps/solutions/solution.h"
#include "flaps/visualization/plot.h"

namespace flaps::commands {

namespace {

// "(vtas, log)" -> names and whether "log" was among them (10.21.2).
std::vector<std::string> withoutLog(std::vector<std::string> names, bool& log) {
  log = false;
  auto it = std::remove(names.begin(), names.end(), "log");
  if (it != names.end()) log = true;
  names.erase(it, names.end());
  return names;
}

std::string axisLabel(const formats::EsaParameter& p) {
  std::string l = p.description.empty() ? p.name : p.description;
  if (!p.units.empty()) l += " (" + p.units + ")";
  return l;
}

}  // namespace

std::vector<lang::OptionInfo> VisCommand::options() const {
  return {{"id", "solution id(s) to plot"},       {"esa", "ESA plot file(s) to plot"},
          {"x", "x parameter (add log for a log axis)"}, {"y", "y parameter(s) (add log for a log axis)"},
          {"xmin", "x-axis minimum"},              {"xmax", "x-axis maximum"},
          {"ymin", "y-axis minimum"},              {"ymax", "y-axis maximum"},
          {"runid", "run ids to plot (regular expressions)"},
          {"o", "output file: .png .svg .pdf .html"}, {"title", "plot title"}};
}

void VisCommand::run(const lang::CommandCall& call, Context& ctx) {
  lang::OptionReader opts(call, options());
  const auto ids = opts.getStringList("id");
  const auto esaFiles = opts.getStringList("esa");
  bool xlog = false, ylog = false;
  const auto xs = withoutLog(opts.getStringList("x"), xlog);
  const auto ys = withoutLog(opts.getStringList("y"), ylog);
  if (xs.size() != 1) throw Error("vis: give one x parameter (x=vtas)", call.loc);
  if (ys.empty()) throw Error("vis: give one or more y parameters (y=growth)", call.loc);
  if (ids.empty() && esaFiles.empty()) throw Error("vis: give a solution id (id=pk) or an ESA file (esa=pk.esa)", call.loc);
  const auto runids = opts.getStringList("runid");
  std::string o = opts.getString("o", "");
  const std::string title = opts.getString("title", "");
  auto range = [&](const char* lo, const char* hi, visualization::Axis& axis) {
    const auto* a = opts.find(lo);
    const auto* b = opts.find(hi);
    if (!a && !b) return;
    if (!a || !b || !a->value || !b->value)
      lang::fail(a ? *a : *b, std::string("vis: ") + lo + " and " + hi + " go together");
    axis.min = lang::toReal(*a->value);
    axis.max = lang::toReal(*b->value);
  };

  struct Source {
    std::string name;
    std::vector<formats::EsaCurve> curves;
  };
  std::vector<Source> sources;
  for (const auto& id : ids) sources.push_back({id, solutions::esaCurves(*solutions::findSolution(ctx.database, id))});
  formats::EsaSelection sel;
  sel.runid = runids;
  for (const auto& f : esaFiles) sources.push_back({f, formats::readEsa(ctx.resolveFile(f), sel)});

  visualization::Plot plot;
  plot.title = title;
  plot.x.log = xlog;
  plot.y.log = ylog;
  range("xmin", "xmax", plot.x);
  range("ymin", "ymax", plot.y);
  opts.rejectUnused();
  std::vector<std::regex> runRes;
  for (const auto& r : runids) runRes.emplace_back(r, std::regex::extended);
  for (const auto& src : sources) {
    for (const auto& c : src.curves) {
      if (!runRes.empty() && std::none_of(runRes.begin(), runRes.end(),
                                          [&](const std::regex& re) { return std::regex_match(c.runid, re); }))
        continue;
      const int xc = c.column(xs[0]);
      if (xc < 0) throw Error("vis: " + src.name + " has no parameter '" + xs[0] + "'", call.loc);
      if (plot.x.label.empty()) plot.x.label = axisLabel(c.params[xc]);
      for (const auto& yname : ys) {
        const int yc = c.column(yname);
        if (yc < 0) throw Error("vis: " + src.name + " has no parameter '" + yname + "'", call.loc);
        if (plot.y.label.empty()) plot.y.label = ys.size() == 1 ? axisLabel(c.params[yc]) : yname;
        visualization::Series s;
        s.label = c.label();
        if (sources.size() > 1) s.label = src.name + ": " + s.label;
        if (ys.size() > 1) s.label += " " + yname;
        for (int i = 0; i < c.rows(); ++i) {
          s.x.push_back(c.values(i, xc));
          s.y.push_back(c.values(i, yc));
        }
        s.target = c.target;
        for (const auto& p : c.params) s.columns.push_back(p.units.empty() ? p.name : p.name + " (" + p.units + ")");
        s.values = c.values;
        plot.series.push_back(std::move(s));
      }
    }
  }
  if (plot.series.empty()) throw Error("vis: nothing to plot (no curves match)", call.loc);
  if (o.empty()) o = (ids.empty() ? std::string("vis") : ids.front()) + ".png";
  visualization::renderPlot(plot, o);
  *ctx.out << "vis: " << plot.series.size() << " curves of " << ys.front() << " against " << xs[0] << " written to "
           << o << '\n';
}

}  // namespace flaps::commands
